r"""Noisy data: a seeded noise realisation added to an injection, and the summary data with
which the fast likelihood evaluates the noise term <n|h(theta)> (``docs/physics.md``
section 11).

The noise is drawn in the frequency domain on the frequencies of the exact FFT inner product
(``inner_products.channel_spectra``: the waveform's cadence, zero-padded to a fast length, f >=
f_min) and added there to the spectrum of the windowed injection: the window acts on signals,
not on the noise, whose PSD grows as f^-6 below the band and would leak through any finite
window. For data d = s + n, with s the injection and n the noise,

    ln L(theta) = -<d - h|d - h> / 2 = ln L_s(theta) + <n|h(theta)> - <n|s> - <n|n> / 2,

where ln L_s is the noise-free ln L that ``likelihood._fast_terms`` computes by envelope
integration. The constants <n|s> and <n|n> are exact FFT products, computed once. The noise
term is a sum over every sample of the whitened noise, so it is evaluated by heterodyning
(relative binning) about a reference signal G_ref: the model's noise-free best fit in the
workflow, the injection itself in the coverage test (``noise_dataset``). Per channel, with the
Tukey window w and u = the whitened noise (n~ / (dt sqrt(S)), back to time: irfft),

    <n|h> = 2 dt sum_j u_j w_j Re[G(t_j)],   G = H e^{i Psi} / sqrt(S(f_gw)),

(the whitened template of a slowly chirping signal is its strain over sqrt(S) at its own
frequency), and the ratio G(t) / G_ref(t) varies slowly wherever the template is close to the
reference: it is interpolated quadratically on fixed time bins, so that

    <n|h> ~ Re sum_p C_p G(T_p),   C_p = [2 dt sum_j u_j w_j G_ref(t_j) L_p(t_j)] / G_ref(T_p),

with L_p the quadratic Lagrange basis of point T_p (the ends and middle of each bin). The
fast likelihood evaluates the template's G at the few hundred T_p only. For h = h_ref the
interpolation is exact and only the local whitening errs (by up to 0.86 in ln L in the noise
study, nearly the same for all templates near the reference): one exact FFT <n|h_ref> per
realisation gives the constant c = <n|h_ref>_exact - <n|h_ref>_heterodyne that the fast
likelihood adds.
"""

import math

import numpy as np
from numba import njit

from .injection import data_node
from .inner_products import channel_spectra, spectral_product, tukey
from .likelihood import FastLikelihood
from .noise import noise_spectrum, psd_value
from .waveform import observed_frequency, sky_frame


def bin_edges(data, n_bins, refine_to_s, ratio=2.0):
    """Bin edges [s] on [0, t_end] of the reference ``data`` (an ``InjectionData``): the union
    of n_bins / 2 equal bins in time (the yearly antenna modulation and slow drifts) and
    n_bins / 2 equal bins in the reference's f_gw (short where it chirps fast, where phase
    differences between templates grow fastest), and when the reference plunges, edges at
    t_end - t_end ratio^-j down to ``refine_to_s`` before its end."""
    t_end = data.t_end_s
    edges = list(np.linspace(0.0, t_end, n_bins // 2 + 1))
    f = data.f_gw  # increasing along the inspiral
    edges += list(np.interp(np.linspace(f[0], f[-1], n_bins - n_bins // 2 + 1), f, data.grid))
    if t_end < data.t_obs_s:
        gap = t_end / ratio
        while gap > refine_to_s:
            edges.append(t_end - gap)
            gap /= ratio
    out = [0.0]
    for e in np.unique(np.clip(edges, 0.0, t_end))[1:]:  # no slivers shorter than 1e-6 t_end
        if e - out[-1] > 1e-6 * t_end:
            out.append(e)
    out[-1] = t_end
    return np.array(out)


def points_of(edges):
    """The interpolation points: every edge and every bin's midpoint (2 n_bins + 1)."""
    pts = np.empty(2 * edges.size - 1)
    pts[0::2] = edges
    pts[1::2] = 0.5 * (edges[1:] + edges[:-1])
    return pts


def whitened_series(f, spec, dt_s, n_fft, noise):
    """u = irfft(n~ / (dt sqrt(S))) over n_fft samples, for a spectrum ``spec`` given at the
    rfft frequencies ``f`` >= f_min of that length (lower bins zero): by Parseval
    2 dt sum_j u_j v_j = <n|v> for v_j = (w h)_j / sqrt(S(f_gw(t_j)))."""
    full = np.zeros(n_fft // 2 + 1, np.complex128)
    full[full.size - f.size:] = spec / (dt_s * np.sqrt(noise.psd(f)))
    full[-1] = 0.0 if n_fft % 2 == 0 else full[-1]  # the real Nyquist bin: no signal there
    return np.fft.irfft(full, n_fft)


@njit(cache=True)
def _reference(t, data, sky, noise_code, t_obs_yr):
    """(G_ref per channel, d ln S^(-1/2) / df [s]) at time t: the data's envelope times
    e^{i Psi} over sqrt(S) at the Doppler-shifted frequency of e^{i Psi} (at S ~ f^-4 the
    shift of 1e-4 moves <n|h> of an SNR-200 signal by ~0.04)."""
    e1, e2, psi, f = data_node(t, data)
    fo = observed_frequency(t, f, sky)
    s = psd_value(fo, noise_code, t_obs_yr)
    g = complex(math.cos(psi), math.sin(psi)) / math.sqrt(s)
    eps = 1e-4
    kappa = -0.25 * math.log(psd_value(fo * (1 + eps), noise_code, t_obs_yr)
                             / psd_value(fo * (1 - eps), noise_code, t_obs_yr)) / (eps * fo)
    return e1 * g, e2 * g, kappa


@njit(cache=True)
def _summary(u1, u2, window, window_rate, dt_s, edges, data, sky, noise_code, t_obs_yr):
    """Z_p per channel (module docstring) from the whitened noise u1, u2, the window w and
    its rate dw/dt [1/s]. Whitening is local to first order: for x = w H e^{i Psi} it gives
    e^{i Psi} [K w H + K' (w H)' / (2 pi i)] with K = S^(-1/2) at the frequency of Psi; the
    H' part is negligible, the w' part is not in the window's ramps (1% of 12-h ramps at
    2.5 mHz, 0.04 in <n|h> at SNR 200), so each sample carries w - i w' K' / (2 pi K)."""
    n_bins = edges.size - 1
    z = np.zeros((2, 2 * n_bins + 1), np.complex128)
    b = 0
    for j in range(u1.size):
        t = j * dt_s
        if t >= edges[-1]:
            break
        while t >= edges[b + 1]:
            b += 1
        tau = (t - edges[b]) / (edges[b + 1] - edges[b])
        basis = (2.0 * (tau - 0.5) * (tau - 1.0), -4.0 * tau * (tau - 1.0), 2.0 * tau * (tau - 0.5))
        g1, g2, kappa = _reference(t, data, sky, noise_code, t_obs_yr)
        s = 2.0 * dt_s * complex(window[j], -window_rate[j] * kappa / (2.0 * math.pi))
        for m in range(3):
            z[0, 2 * b + m] += s * u1[j] * basis[m] * g1
            z[1, 2 * b + m] += s * u2[j] * basis[m] * g2
    return z


def summary_coefficients(u, dt_s, taper, edges, data, noise):
    """(T_p [s], C [2 x P] complex) for whitened noise u = (u_I, u_II) and an ``InjectionData``
    reference ``data`` (its envelopes and phase)."""
    window = tukey(u[0].size, taper)
    rate = np.gradient(window, dt_s)
    code, t_yr = noise.kernel_args
    c = data.case
    sky = sky_frame(c["theta_S"], c["phi_S"], c["theta_K"], c["phi_K"])
    z = _summary(u[0], u[1], window, rate, dt_s, edges, data.kernel_args, sky, code, t_yr)
    pts = points_of(edges)
    ref = np.array([_reference(t, data.kernel_args, sky, code, t_yr)[:2] for t in pts]).T
    # G_ref has no zero at a fixed time unless both patterns vanish there; guard regardless
    tiny = 1e-12 * np.max(np.abs(ref), axis=1, keepdims=True)
    coef = np.where(np.abs(ref) > tiny, z / np.where(np.abs(ref) > tiny, ref, 1.0), 0.0)
    return pts, coef


class NoiseRealisation:
    """Noise n~ = (n~_I, n~_II) of ``seed`` on the exact inner product's frequencies for a
    series of ``n_samples`` at ``dt_s`` (nothing large is stored: ``spectra`` regenerates it).
    ``constants(signal)`` gives <n|n>, <n|s> and n_dof; ``summary`` the heterodyne points and
    coefficients."""

    def __init__(self, seed, noise, dt_s, taper, n_samples, f_min=1e-5):
        import scipy.fft

        self.seed, self.noise, self.dt_s, self.taper = int(seed), noise, dt_s, taper
        self.n_samples, self.f_min = int(n_samples), f_min
        self.n_fft = scipy.fft.next_fast_len(self.n_samples, real=True)
        f = np.fft.rfftfreq(self.n_fft, d=dt_s)
        self.f = f[f >= f_min]

    def spectra(self):
        """(n~_I, n~_II) [1/Hz] at ``self.f``, as ``channel_spectra`` returns a signal's."""
        return [noise_spectrum(self.f, self.n_fft * self.dt_s, self.noise, (self.seed, ch))
                for ch in (0, 1)]

    def constants(self, spec, signal):
        """(<n|n>, <n|s>, n_dof = E<n|n> = 2 per bin and channel) by the exact product."""
        psd = self.noise.psd(self.f)
        return (spectral_product(self.f, spec, spec, psd), self.product(spec, signal),
                4 * self.f.size)

    def product(self, spec, signal):
        """<n|s> by the exact FFT product, for a signal s = (s_I, s_II) at the waveform's cadence."""
        f, ss = channel_spectra(signal, self.dt_s, self.taper, self.f_min)
        return spectral_product(f, spec, ss, self.noise.psd(f))

    def summary(self, spec, data, n_bins, refine_to_s):
        u = [whitened_series(self.f, c, self.dt_s, self.n_fft, self.noise)[:self.n_samples]
             for c in spec]
        edges = bin_edges(data, n_bins, refine_to_s)
        return summary_coefficients(u, self.dt_s, self.taper, edges, data, self.noise)


def periodogram_ratio(f, spec, t_s, noise, n_bands=8):
    """(band edges [Hz], band mean of |n~|^2 / (T S / 2) per channel, bins per band): 1 within
    1/sqrt(bins) for noise of PSD S on a grid of spacing 1/T."""
    edges = np.geomspace(f[0], f[-1], n_bands + 1)
    band = np.clip(np.searchsorted(edges, f, side="right") - 1, 0, n_bands - 1)
    ratio = np.array([[np.mean(np.abs(c[band == b]) ** 2 / (0.5 * t_s * noise.psd(f[band == b])))
                       for b in range(n_bands)] for c in spec])
    return edges, ratio, np.bincount(band, minlength=n_bands)


def noise_dataset(case_like, seed, n_bins, refine_to_s, attrs, reference_theta=None):
    """``results/{case}/noise{seed}/noise_{model}.nc``: the realisation of ``seed`` for a
    case's injection (``likelihood.CaseLikelihood``) on its exact inner product's frequencies
    (regenerated from the seed, not stored), its exact <n|n>, <n|s> and <n|n> / n_dof, its
    periodogram against the PSD, and the heterodyne points and coefficients with which the
    fast likelihood evaluates <n|h>. The reference signal is the power-law template at
    ``reference_theta`` (the model's noise-free best fit: within a posterior, templates of one
    family differ from it by a smooth phase), or the injection itself if None (a power-law
    injection analysed with its own template family)."""
    import xarray as xr

    from .injection import channels

    case, wf = case_like.case, case_like.wf_cfg
    noise, dt_s, taper = case_like.noise, wf["dt_s"], case_like.taper
    _, s1, s2 = channels(case, case_like.inspiral, case_like.d_l_gpc, dt_s)
    real = NoiseRealisation(seed, noise, dt_s, taper, s1.size)
    spec = real.spectra()
    nn, ns, n_dof = real.constants(spec, (s1, s2))
    if reference_theta is None:
        theta_ref, ref, nh_exact = case_like.theta_injection, case_like.fast.data, ns
    else:
        theta_ref = np.asarray(reference_theta, float)
        signal = case_like.reference_signal(theta_ref)
        ref = case_like.reference(theta_ref, signal).data
        nh_exact = real.product(spec, channels(*signal, theta_ref[5], dt_s)[1:])
    t_p, coef = real.summary(spec, ref, n_bins, refine_to_s)
    # The heterodyne is exact for the reference up to the local whitening (a slowly chirping
    # template over sqrt(S) at its own frequency); that error is nearly the same for every
    # template of the posterior, so the exact <n|h_ref> calibrates it once (a control variate).
    nh_het = FastLikelihood(case_like.fast.data, case_like.flux, case_like.stop_offset,
                            noise_terms=(t_p, coef, 0.0, 0.0, 0.0)).terms(theta_ref)[3]
    edges, ratio, counts = periodogram_ratio(real.f, spec, real.n_fft * dt_s, noise)
    if not (np.all(np.isfinite(coef)) and all(map(math.isfinite, (nn, ns, nh_exact, nh_het)))):
        raise RuntimeError(f"case {case.get('name', '')}: non-finite noise summary")
    one = {"units": "1"}
    ds = xr.Dataset(
        {"t_point": ("point", t_p, {"units": "s", "long_name": "heterodyne interpolation point"}),
         "coefficient_real": (("channel", "point"), coef.real, {"units": "1/strain", "long_name":
                              "Re C_p: <n|h> = Re sum_p C_p H(T_p) e^{i Psi(T_p)} / sqrt(S)"}),
         "coefficient_imag": (("channel", "point"), coef.imag, {"units": "1/strain"}),
         "periodogram_ratio": (("channel", "band"), ratio, {"units": "1", "long_name":
                               "band mean of |n~|^2 / (T S / 2); 1 for noise of PSD S"}),
         "band_bins": ("band", counts, {"units": "1"}),
         "band_lower": ("band", edges[:-1], {"units": "Hz"}),
         "band_upper": ("band", edges[1:], {"units": "Hz"})},
        coords={"channel": ("channel", ["I", "II"], one), "point": ("point", np.arange(t_p.size), one),
                "band": ("band", np.arange(ratio.shape[1]), one)},
        attrs=attrs)
    ds.attrs.update({"noise_seed": int(seed), "noise": noise.label, "nn": nn, "ns": ns,
                     "n_dof": n_dof, "nn_over_n_dof": nn / n_dof,
                     "nn_over_n_dof_sigma": math.sqrt(2.0 / n_dof),
                     "reference": ("the injection" if reference_theta is None else
                                   "the power-law template at reference_theta"),
                     "n_bins": int(n_bins), "refine_to_s": float(refine_to_s),
                     "nh_reference_exact": float(nh_exact),
                     "nh_reference_heterodyne": float(nh_het),
                     "nh_correction": float(nh_exact - nh_het)})
    if reference_theta is not None:
        ds.attrs["reference_theta"] = np.asarray(reference_theta, float)
    return ds


def noise_terms(ds):
    """The noise summary of a ``noise_dataset`` as ``CaseLikelihood`` takes it."""
    return {"noise_seed": int(ds.attrs["noise_seed"]), "t_points": ds["t_point"].values,
            "coefficients": ds["coefficient_real"].values + 1j * ds["coefficient_imag"].values,
            "nn": float(ds.attrs["nn"]), "ns": float(ds.attrs["ns"]),
            "nh_correction": float(ds.attrs["nh_correction"])}


def read_noise(path):
    """``noise_terms`` of a noise file."""
    import xarray as xr

    with xr.open_dataset(path) as ds:
        if "nh_correction" not in ds.attrs:
            raise ValueError(f"{path}: no nh_correction attribute (written before the noise term "
                             "was calibrated); rerun the rule that writes it")
        return noise_terms(ds)

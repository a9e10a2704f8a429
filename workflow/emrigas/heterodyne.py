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
frequency). The ratio of G to the reference's carrier c = e^{i Psi_ref} / sqrt(S) varies
slowly wherever the template is close to the reference: it is interpolated at order p on
bins, so that

    <n|h> ~ Re sum_p C_p G(T_p),   C_p = [2 dt sum_j u_j w_j c(t_j) L_p(t_j)] / c(T_p),

with L_p the Lagrange basis of point T_p (Chebyshev-Lobatto nodes of each bin). The bins are
refined where draws of the noise-free posterior interpolate worst (``refine_edges``, from the
exact variance of the interpolation residual's noise term), and a plunging reference's last
seconds are taken sample by sample with the exact strain weights 2 w_j q_j, q = irfft(n~ / S)
(``strain_weights``): there templates cut off at different times. The fast likelihood
evaluates the template at the few hundred T_p only. The local whitening errs by nearly the
same amount for every template near the reference: one exact FFT <n|h_ref> per realisation
gives the constant c = <n|h_ref>_exact - <n|h_ref>_heterodyne that the fast likelihood adds.
"""

import json
import math

import numpy as np
from numba import njit

from .injection import data_node
from .inner_products import channel_spectra, spectral_product, tukey
from .likelihood import FastLikelihood
from .noise import noise_spectrum, psd_value
from .waveform import observed_frequency, sky_frame


def bin_edges(data, n_bins, refine_to_s, ratio=2.0):
    """Starting bin edges [s] on [0, t_end] of the reference ``data`` (an ``InjectionData``):
    the union of n_bins / 2 equal bins in time (the yearly antenna modulation and slow drifts)
    and n_bins / 2 equal bins in the reference's f_gw (short where it chirps fast, where phase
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


def lobatto_nodes(order):
    """The interpolation nodes of a bin in units of its length: the order + 1 Chebyshev-Lobatto
    points (both ends included, so neighbouring bins share one; order 2: ends and middle)."""
    return 0.5 * (1.0 - np.cos(np.pi * np.arange(order + 1) / order))


def points_of(edges, order):
    """The interpolation points T_p [s] of bins ``edges``: order per bin plus the last edge."""
    lo, length = edges[:-1, None], np.diff(edges)[:, None]
    return np.append((lo + length * lobatto_nodes(order)[:-1]).ravel(), edges[-1])


def whitened_series(f, spec, dt_s, n_fft, noise):
    """u = irfft(n~ / (dt sqrt(S))) over n_fft samples, for a spectrum ``spec`` given at the
    rfft frequencies ``f`` >= f_min of that length (lower bins zero): by Parseval
    2 dt sum_j u_j v_j = <n|v> for v_j = (w h)_j / sqrt(S(f_gw(t_j)))."""
    full = np.zeros(n_fft // 2 + 1, np.complex128)
    full[full.size - f.size:] = spec / (dt_s * np.sqrt(noise.psd(f)))
    full[-1] = 0.0 if n_fft % 2 == 0 else full[-1]  # the real Nyquist bin: no signal there
    return np.fft.irfft(full, n_fft)


@njit(cache=True)
def _carrier(t, data, sky, noise_code, t_obs_yr):
    """(e^{i Psi} / sqrt(S), d ln S^(-1/2) / df [s]) of the data at time t [s], S at the
    Doppler-shifted frequency of e^{i Psi} (at S ~ f^-4 the shift of 1e-4 moves <n|h> of an
    SNR-200 signal by ~0.04). The carrier has no antenna envelope: a channel's envelope comes
    close to zero where its pattern does, and a ratio to it would have a pole there."""
    _, _, psi, f = data_node(t, data)
    fo = observed_frequency(t, f, sky)
    g = complex(math.cos(psi), math.sin(psi)) / math.sqrt(psd_value(fo, noise_code, t_obs_yr))
    eps = 1e-4
    kappa = -0.25 * math.log(psd_value(fo * (1 + eps), noise_code, t_obs_yr)
                             / psd_value(fo * (1 - eps), noise_code, t_obs_yr)) / (eps * fo)
    return g, kappa


@njit(cache=True)
def _lagrange(nodes, tau, out):
    """The Lagrange basis of ``nodes`` at tau, into ``out``."""
    for m in range(nodes.size):
        v = 1.0
        for k in range(nodes.size):
            if k != m:
                v *= (tau - nodes[k]) / (nodes[m] - nodes[k])
        out[m] = v


@njit(cache=True)
def _summary(u1, u2, window, window_rate, dt_s, edges, nodes, data, sky, noise_code, t_obs_yr):
    """Z_p per channel (module docstring) from the whitened noise u1, u2 of the samples before
    the last edge, the window w and its rate dw/dt [1/s]. Whitening is local to first order:
    for x = w H e^{i Psi} it gives e^{i Psi} [K w H + K' (w H)' / (2 pi i)] with K = S^(-1/2)
    at the frequency of Psi; the H' part is negligible, the w' part is not in the window's
    ramps (1% of 12-h ramps at 2.5 mHz, 0.04 in <n|h> at SNR 200), so each sample carries
    w - i w' K' / (2 pi K)."""
    n_bins, order = edges.size - 1, nodes.size - 1
    z = np.zeros((2, order * n_bins + 1), np.complex128)
    basis = np.empty(nodes.size)
    b = 0
    for j in range(u1.size):
        t = j * dt_s
        if t >= edges[-1]:
            break
        while t >= edges[b + 1]:
            b += 1
        _lagrange(nodes, (t - edges[b]) / (edges[b + 1] - edges[b]), basis)
        g, kappa = _carrier(t, data, sky, noise_code, t_obs_yr)
        s = 2.0 * dt_s * complex(window[j], -window_rate[j] * kappa / (2.0 * math.pi)) * g
        for m in range(nodes.size):
            z[0, order * b + m] += s * u1[j] * basis[m]
            z[1, order * b + m] += s * u2[j] * basis[m]
    return z


def strain_weights(f, spec, n_fft, noise):
    """q = irfft(n~ / S) over n_fft samples (``spec`` at the rfft frequencies ``f`` >= f_min):
    by Parseval <n|h> = 2 sum_j q_j (w h)_j exactly, for any windowed strain w h."""
    full = np.zeros(n_fft // 2 + 1, np.complex128)
    full[full.size - f.size:] = spec / noise.psd(f)
    full[-1] = 0.0 if n_fft % 2 == 0 else full[-1]
    return np.fft.irfft(full, n_fft)


@njit(cache=True)
def _whitened(ts, data, sky, noise_code, t_obs_yr, carrier_only):
    """G = H e^{i Psi} / sqrt(S) per channel (or the carrier) of ``data`` at times ts [s]; zero
    past the data's end."""
    out = np.zeros((2, ts.size), np.complex128)
    for i in range(ts.size):
        if ts[i] > data[1]:
            continue
        e1, e2, _, _ = data_node(ts[i], data)
        g = _carrier(ts[i], data, sky, noise_code, t_obs_yr)[0]
        out[0, i] = g if carrier_only else e1 * g
        out[1, i] = g if carrier_only else e2 * g
    return out


def _sky(data):
    c = data.case
    return sky_frame(c["theta_S"], c["phi_S"], c["theta_K"], c["phi_K"])


def interpolation_variance(edges, order, reference, templates, noise, nq=48):
    """V[k, b] = E[(error of the heterodyned <n|h_k> in bin b, relative to the reference's)^2]
    for ``InjectionData`` templates h_k: the noise term of the interpolation residual x_k has
    variance <x_k|x_k> = sum over channels of the integral of |G_k - P[G_k / c] c|^2 dt (c the
    reference's carrier, P the bin's Lagrange interpolant), by Gauss-Legendre on nq nodes per
    bin. The reference's own residual is subtracted: the constant correction absorbs it."""
    code, t_yr = noise.kernel_args
    x, w = np.polynomial.legendre.leggauss(nq)
    lo, length = edges[:-1, None], np.diff(edges)[:, None]
    t_q = lo + 0.5 * length * (x + 1.0)
    t_p = lo + length * lobatto_nodes(order)
    basis = np.empty((order + 1, nq))
    for i, tau in enumerate(0.5 * (x + 1.0)):
        _lagrange(lobatto_nodes(order), tau, basis[:, i])
    sky = _sky(reference)
    c_q = _whitened(t_q.ravel(), reference.kernel_args, sky, code, t_yr, True)[0]
    c_p = _whitened(t_p.ravel(), reference.kernel_args, sky, code, t_yr, True)[0]
    c_q, c_p = c_q.reshape(t_q.shape), c_p.reshape(t_p.shape)
    out = np.zeros((len(templates), lo.size))
    resid_ref = None
    for k, d in enumerate([reference] + list(templates)):
        sky = _sky(d)
        g_q = _whitened(t_q.ravel(), d.kernel_args, sky, code, t_yr, False).reshape(2, *t_q.shape)
        g_p = _whitened(t_p.ravel(), d.kernel_args, sky, code, t_yr, False).reshape(2, *t_p.shape)
        resid = g_q - np.einsum("cbm,mj->cbj", g_p / c_p, basis) * c_q
        if resid_ref is None:
            resid_ref = resid
            continue
        out[k - 1] = np.sum(np.abs(resid - resid_ref) ** 2 * w * 0.5 * length, axis=(0, 2))
    return out


def refine_edges(edges, order, reference, templates, noise, target_sd, max_points):
    """Bisect the bin of largest ``interpolation_variance`` (over ``templates``) until every
    template's total is below target_sd^2 or another bin would exceed max_points points.
    Returns (edges, the largest total sd reached)."""
    edges = np.asarray(edges, float)
    while True:
        v = interpolation_variance(edges, order, reference, templates, noise)
        worst_sd = math.sqrt(v.sum(axis=1).max())
        if worst_sd <= target_sd or order * edges.size + 1 > max_points:
            return edges, worst_sd
        b = int(np.argmax(v.max(axis=0)))
        edges = np.insert(edges, b + 1, 0.5 * (edges[b] + edges[b + 1]))


def summary_coefficients(u, dt_s, taper, edges, order, data, noise, direct=None):
    """(T_p [s], C [2 x P] complex, index of the first direct sample) for whitened noise u =
    (u_I, u_II) and an ``InjectionData`` reference ``data`` (its phase): ``order``
    interpolation on ``edges``; then, if ``direct`` = (j_lo, j_hi, (q_I, q_II)) with q the
    ``strain_weights`` of samples j_lo..j_hi-1 (``edges`` must end at j_lo dt), those samples
    one by one with C_j = 2 w_j q_j, which multiply the template's strain H e^{i Psi}: exact
    for any template, whatever its whitened form (a plunge's cut-off rings over tens of
    seconds in it)."""
    window = tukey(u[0].size, taper)
    rate = np.gradient(window, dt_s)
    code, t_yr = noise.kernel_args
    sky = _sky(data)
    z = _summary(u[0], u[1], window, rate, dt_s, edges, lobatto_nodes(order), data.kernel_args,
                 sky, code, t_yr)
    pts = points_of(edges, order)
    carrier = np.array([_carrier(t, data.kernel_args, sky, code, t_yr)[0] for t in pts])
    coef = z / carrier  # |carrier| = S^(-1/2) > 0
    if direct is None:
        return pts, coef, pts.size
    j_lo, j_hi, q = direct
    # the interpolated part ends with a step at t_a = j_lo dt: like a window ramp (``_summary``)
    # its local whitening carries -i w' K' / (2 pi K) with w' = -delta(t - t_a)
    kappa = _carrier(pts[-1], data.kernel_args, sky, code, t_yr)[1]
    coef[:, -1] += 2j * kappa / (2.0 * math.pi) * window[j_lo] * np.array([c[j_lo] for c in u])
    j = np.arange(j_lo, j_hi)
    coef_d = np.array([2.0 * window[j] * c for c in q], np.complex128)
    return np.concatenate([pts, j * dt_s]), np.concatenate([coef, coef_d], axis=1), pts.size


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

    def layout(self, data, het, templates=()):
        """The heterodyne layout about the reference ``data`` for the ``noise`` config section
        ``het``: a dict with the bin ``edges``, the interpolation ``order``, the ``direct``
        sample range (j_lo, j_hi) or None, and with ``templates`` (``InjectionData`` across
        the posterior), ``predicted_sd``, the largest predicted noise-term error over them,
        and ``unseen_sd``, the largest sd of a template's signal past the summary's end.

        Bins start from ``bin_edges`` and, with templates, are bisected where their
        interpolation errs most (``refine_edges``). Around a plunging reference's end,
        from ``direct_s`` before twice the earliest template's plunge offset to ``direct_s``
        after twice the latest's, samples are taken one by one: there the templates'
        plunges (tens of seconds apart) cut their signals off at different times, which no
        interpolation follows."""
        order, dt = int(het["order"]), self.dt_s
        t_last, direct = data.t_end_s, None
        if data.t_end_s < data.t_obs_s and het["direct_s"] > 0:
            # a noisy posterior is displaced by about the noise-free one's width: its plunges
            # spread twice as far as the draws' (case 1, seed 1: to 73 s before the
            # reference's, the draws to 30 s)
            shift = [2.0 * (d.t_end_s - data.t_end_s) for d in templates] + [0.0]
            j_lo = max(1, math.ceil((data.t_end_s + min(shift) - het["direct_s"]) / dt))
            j_hi = min(math.floor((data.t_end_s + max(shift) + het["direct_s"]) / dt) + 1,
                       self.n_samples)
            t_last, direct = j_lo * dt, (j_lo, j_hi)
        # sampled one by one, the plunge needs no bins halving towards it
        start = bin_edges(data, int(het["n_bins"]),
                          math.inf if direct else float(het["refine_to_s"]))
        edges = np.append(start[start < t_last * (1 - 1e-9)], t_last)
        out = {"edges": edges, "order": order, "direct": direct}
        if len(templates):
            out["edges"], out["predicted_sd"] = refine_edges(
                edges, order, data, templates, self.noise, float(het["target_sd"]),
                int(het["max_points"]) - (0 if direct is None else direct[1] - direct[0]))
            t_stop = (direct[1] - 1) * dt if direct else data.t_end_s
            code, t_yr = self.noise.kernel_args
            unseen = [0.0]
            for d in templates:
                if d.t_end_s > t_stop:
                    t = np.arange(t_stop + dt, d.t_end_s, dt)
                    unseen.append(dt * float(np.sum(np.abs(_whitened(
                        t, d.kernel_args, _sky(d), code, t_yr, False)) ** 2)))
            out["unseen_sd"] = math.sqrt(max(unseen))
        return out

    def summary(self, spec, data, layout):
        """(T_p, C_p, index of the first direct sample) of the noise ``spec`` about the
        reference ``data`` on ``layout`` (``summary_coefficients``)."""
        u = [whitened_series(self.f, c, self.dt_s, self.n_fft, self.noise)[:self.n_samples]
             for c in spec]
        direct = layout["direct"]
        if direct is not None:
            q = [strain_weights(self.f, c, self.n_fft, self.noise)[direct[0]:direct[1]]
                 for c in spec]
            direct = (direct[0], direct[1], q)
        return summary_coefficients(u, self.dt_s, self.taper, layout["edges"], layout["order"],
                                    data, self.noise, direct)


def posterior_templates(case_like, samples, center, n, scale, seed):
    """Up to n ``InjectionData`` templates for ``NoiseRealisation.layout``: posterior samples
    (equal weight, rows of ``samples``) drawn with ``seed`` and moved ``scale`` times as far
    from ``center`` (a noisy posterior is the noise-free one displaced by about its own
    width), those outside the template domain left out."""
    from .parameters import in_domain

    rng = np.random.default_rng(seed)
    out = []
    for row in np.asarray(samples)[rng.permutation(len(samples))]:
        theta = center + scale * (row - center)
        if in_domain(theta, case_like.flux.spin_range, case_like.stop_offset):
            try:
                out.append(case_like.reference(theta).data)
            except RuntimeError:  # the template's orbit does not shrink
                continue
        if len(out) == n:
            break
    return out


def periodogram_ratio(f, spec, t_s, noise, n_bands=8):
    """(band edges [Hz], band mean of |n~|^2 / (T S / 2) per channel, bins per band): 1 within
    1/sqrt(bins) for noise of PSD S on a grid of spacing 1/T."""
    edges = np.geomspace(f[0], f[-1], n_bands + 1)
    band = np.clip(np.searchsorted(edges, f, side="right") - 1, 0, n_bands - 1)
    ratio = np.array([[np.mean(np.abs(c[band == b]) ** 2 / (0.5 * t_s * noise.psd(f[band == b])))
                       for b in range(n_bands)] for c in spec])
    return edges, ratio, np.bincount(band, minlength=n_bands)


def noise_dataset(case_like, seed, het, attrs, reference_theta=None, templates=()):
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
    layout = real.layout(ref, het, templates)
    t_p, coef, first_direct = real.summary(spec, ref, layout)
    # The heterodyne is exact for the reference up to the local whitening (a slowly chirping
    # template over sqrt(S) at its own frequency); that error is nearly the same for every
    # template of the posterior, so the exact <n|h_ref> calibrates it once (a control variate).
    nh_het = FastLikelihood(case_like.fast.data, case_like.flux, case_like.stop_offset,
                            noise_terms=(t_p, coef, first_direct, 0.0, 0.0, 0.0)
                            ).terms(theta_ref)[3]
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
                     "heterodyne_json": json.dumps({k: het[k] for k in sorted(het)}),
                     "n_bins": int(layout["edges"].size - 1), "order": layout["order"],
                     "direct_samples": 0 if layout["direct"] is None
                     else int(layout["direct"][1] - layout["direct"][0]),
                     "n_templates": len(templates), "first_direct_point": int(first_direct),
                     "nh_reference_exact": float(nh_exact),
                     "nh_reference_heterodyne": float(nh_het),
                     "nh_correction": float(nh_exact - nh_het)})
    for key in ("predicted_sd", "unseen_sd"):
        if key in layout:
            ds.attrs[key] = float(layout[key])
    if reference_theta is not None:
        ds.attrs["reference_theta"] = np.asarray(reference_theta, float)
    return ds


def noise_terms(ds):
    """The noise summary of a ``noise_dataset`` as ``CaseLikelihood`` takes it."""
    return {"noise_seed": int(ds.attrs["noise_seed"]), "t_points": ds["t_point"].values,
            "first_direct": int(ds.attrs["first_direct_point"]),
            "coefficients": ds["coefficient_real"].values + 1j * ds["coefficient_imag"].values,
            "nn": float(ds.attrs["nn"]), "ns": float(ds.attrs["ns"]),
            "nh_correction": float(ds.attrs["nh_correction"])}


def read_noise(path):
    """``noise_terms`` of a noise file."""
    import xarray as xr

    with xr.open_dataset(path) as ds:
        for key in ("nh_correction", "first_direct_point"):
            if key not in ds.attrs:
                raise ValueError(f"{path}: no {key} attribute (written by an older heterodyne); "
                                 "rerun the rule that writes it")
        return noise_terms(ds)

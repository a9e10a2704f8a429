r"""The injection: its LISA channels, its SNR-calibrated distance, and its noise-free data
in the interpolable form the fast likelihood integrates against.

Everything starts from the stored inspiral (``trajectory.DenseInspiral``, the integrator's
own dense output), so the waveform, the distance and the likelihood's data are made from one
and the same r(t), Phi_phi(t). Time series live on the grid t_k = k dt_s, 0 <= t_k < T_obs,
with zeros after a plunge: the exact likelihood's grid (``likelihood.ExactLikelihood``).
"""

import math

import numpy as np
from numba import njit

from .constants import GPC_S, MTSUN_SI, YRSID_SI
from .inner_products import (channel_spectra, gauss_legendre, snr_envelope, spectral_product,
                             tukey, tukey_weight)
from .noise import CURVES, NoiseModel, psd_value
from .waveform import aak_waveform, envelope_node, envelope_power, sky_frame


def time_grid(case, dt_s):
    """The full-rate grid [s] of a case: 0, dt_s, ... below T_obs."""
    return np.arange(0.0, case["T_obs"] * YRSID_SI, dt_s)


def channels(case, inspiral, d_l_gpc, dt_s):
    """(t [s], h_I, h_II) of a case's inspiral at distance d_l_gpc on ``time_grid`` (zero
    after the end of the inspiral)."""
    t = time_grid(case, dt_s)
    return (t, *strain_at(case, inspiral, d_l_gpc, t))


def strain_at(case, inspiral, d_l_gpc, t):
    """(h_I, h_II) of a case's inspiral at distance d_l_gpc at times t [s] (zero after its
    end)."""
    r, phi = inspiral(t)
    ok = np.isfinite(r)
    h = np.zeros((2, t.size))
    h[0, ok], h[1, ok] = aak_waveform(t[ok], r[ok], phi[ok], case["a"], case["M1"],
                                      case["M1"] * case["q"], d_l_gpc, case["theta_S"],
                                      case["phi_S"], case["theta_K"], case["phi_K"])
    if not np.all(np.isfinite(h)):
        raise RuntimeError("the waveform has non-finite samples")
    return h[0], h[1]


NOISE_OPTIONS = tuple((c, conf) for c in CURVES for conf in (False, True))


def calibrate_distance(case, inspiral, dt_s, noise, taper=0.0, n_envelope=20001):
    """The distance that gives a case its target SNR (paper Sec. III A), with what it rests on.

    The waveform is computed at 1 Gpc; SNR scales as 1/D, so D_L = SNR_exact(1 Gpc) / target
    with the exact FFT inner product and ``noise``. Returns a dict: ``D_L_Gpc``; at that
    distance ``snr_exact`` (= the target), ``snr_exact_no_taper`` and ``snr_envelope`` (the
    envelope integral on ``n_envelope`` nodes); and ``D_L_by_noise``, the distance each noise
    option (curve, with or without the Galactic confusion) would give, from the same spectra.
    """
    t, h1, h2 = channels(case, inspiral, 1.0, dt_s)
    ramp_start = (1.0 - 0.5 * taper) * t[-1]
    if inspiral.t_end_s < t[-1] and inspiral.t_end_s > ramp_start:
        raise ValueError(f"config key waveform.taper: the window's closing ramp starts at "
                         f"{ramp_start:.6g} s, before the plunge at {inspiral.t_end_s:.6g} s: "
                         f"it would taper the loudest cycles (allowed: taper < "
                         f"{2 * (t[-1] - inspiral.t_end_s) / t[-1]:.6g})")
    f, spec = channel_spectra((h1, h2), dt_s, taper)
    snr_1 = np.sqrt(spectral_product(f, spec, spec, noise.psd(f)))
    d_l = snr_1 / case["snr"]
    f0, spec0 = channel_spectra((h1, h2), dt_s, 0.0)
    no_taper = np.sqrt(spectral_product(f0, spec0, spec0, noise.psd(f0))) / d_l
    by_noise = {}
    for curve, confusion in NOISE_OPTIONS:
        other = NoiseModel(curve, confusion, noise.t_obs_s)
        by_noise[other.label] = float(np.sqrt(spectral_product(f, spec, spec, other.psd(f)))
                                      / case["snr"])
    coarse = np.linspace(0.0, t[-1], n_envelope)
    r_c, _ = inspiral(coarse)
    ok = np.isfinite(r_c)
    env, f_gw = envelope_power(coarse[ok], r_c[ok], case["a"], case["M1"],
                               case["M1"] * case["q"], d_l, case["theta_S"], case["phi_S"],
                               case["theta_K"], case["phi_K"])
    return {"D_L_Gpc": float(d_l), "snr_exact": float(snr_1 / d_l),
            "snr_exact_no_taper": float(no_taper),
            "snr_envelope": snr_envelope(coarse[ok], env, f_gw, noise),
            "D_L_by_noise": by_noise}


def panel_times(t_end_s, m1_s, panel_s, n_refine_m=20.0, ratio=2.0):
    """Panel edges in time [s]: uniform steps of at most ``panel_s`` (resolving the yearly
    antenna modulation) plus edges at t_end - t_end ratio^-j down to n_refine_m M1 before the
    end, where the frequency and the SNR per unit time grow fastest."""
    n_uni = max(1, int(np.ceil(t_end_s / panel_s)))
    edges = list(np.linspace(0.0, t_end_s, n_uni + 1))
    gap = t_end_s / ratio
    while gap > n_refine_m * m1_s:
        edges.append(t_end_s - gap)
        gap /= ratio
    return np.unique(np.clip(edges, 0.0, t_end_s))


@njit(cache=True, error_model="numpy")
def locate(grid_t, t, t_end):
    """(j, s, h): t lies in [t_j, t_j+1] of the grid t_j = t_end (1 - (1 - j/N)^2), at the
    fraction s of its length h."""
    n = grid_t.size - 1
    j = int(n * (1.0 - math.sqrt(max(0.0, 1.0 - t / t_end))))
    j = min(max(j, 0), n - 1)
    while j > 0 and grid_t[j] > t:
        j -= 1
    while j < n - 1 and grid_t[j + 1] < t:
        j += 1
    h = grid_t[j + 1] - grid_t[j]
    return j, (t - grid_t[j]) / h, h


@njit(cache=True, error_model="numpy")
def hermite(y, dy, j, s, h):
    """Cubic Hermite interpolation of y (slopes dy) at fraction s of grid interval j."""
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1) * y[j] + (s3 - 2 * s2 + s) * h * dy[j]
            + (3 * s2 - 2 * s3) * y[j + 1] + (s3 - s2) * h * dy[j + 1])


# columns of ``InjectionData.table``: one row per grid time, so that a node's interpolation
# reads two adjacent rows (a few cache lines) instead of two entries of each of seven arrays
T, PHI, OMEGA, E1_RE, E1_IM, E2_RE, E2_IM, DOPPLER, F_GW = range(9)


@njit(cache=True, error_model="numpy")
def data_node(t, data):
    """Envelopes, phase 2 Phi + Phi_D and f_gw [Hz] of the data at time t [s]: Phi_phi by
    cubic Hermite (slope Omega), the slowly varying rest linearly. ``data`` =
    ``InjectionData.kernel_args``: (table, t_end [s]) on the grid t_j = t_end (1 - (1 - j/N)^2)."""
    table, t_end = data
    j, s, h = locate(table[:, T], t, t_end)
    phi = hermite(table[:, PHI], table[:, OMEGA], j, s, h)
    lo, hi = table[j], table[j + 1]
    e1 = complex(lo[E1_RE] + s * (hi[E1_RE] - lo[E1_RE]), lo[E1_IM] + s * (hi[E1_IM] - lo[E1_IM]))
    e2 = complex(lo[E2_RE] + s * (hi[E2_RE] - lo[E2_RE]), lo[E2_IM] + s * (hi[E2_IM] - lo[E2_IM]))
    dop = lo[DOPPLER] + s * (hi[DOPPLER] - lo[DOPPLER])
    return e1, e2, 2.0 * phi + dop, lo[F_GW] + s * (hi[F_GW] - lo[F_GW])


@njit(cache=True)
def envelope_grid(t, r, a, m1_s, m2_over_d, ang):
    """Envelopes H_I, H_II, Doppler phase and f_gw of an inspiral r(t) on its time grid."""
    sky = sky_frame(ang[0], ang[1], ang[2], ang[3])
    e1 = np.empty(t.size, np.complex128)
    e2 = np.empty(t.size, np.complex128)
    dop, freq = np.empty(t.size), np.empty(t.size)
    for i in range(t.size):
        om = 1.0 / (r[i] * math.sqrt(r[i]) + a)
        e1[i], e2[i], dop[i], freq[i] = envelope_node(t[i], om, m1_s, m2_over_d, sky)
    return e1, e2, dop, freq


@njit(cache=True)
def data_power(t_nodes, w_nodes, t_w, taper, edges, data, noise_code, t_obs_yr):
    """The envelope part of <d|d> (the window's squared weight times 1 - chi^2 of the plunge
    window with ``edges``) from quadrature nodes and weights in time [s]."""
    total = 0.0
    for i in range(t_nodes.size):
        d1, d2, _, fd = data_node(t_nodes[i], data)
        total += (w_nodes[i] * tukey_weight(t_nodes[i], t_w, taper) ** 2
                  * (1.0 - plunge_chi(t_nodes[i], edges) ** 2)
                  * (abs(d1) ** 2 + abs(d2) ** 2) / psd_value(fd, noise_code, t_obs_yr))
    return total


@njit(cache=True, error_model="numpy")
def plunge_chi(t, edges):
    """The plunge window chi(t) [0..1] at time t [s]: 0 before edges[0] and after edges[3],
    sin^2 ramps up to edges[1] and down from edges[2], 1 between (no window: edges inf)."""
    if not edges[0] < t < edges[3]:
        return 0.0
    if t < edges[1]:
        return math.sin(0.5 * math.pi * (t - edges[0]) / (edges[1] - edges[0])) ** 2
    if t <= edges[2]:
        return 1.0
    return math.cos(0.5 * math.pi * (t - edges[2]) / (edges[3] - edges[2])) ** 2


_LAG_KERNELS = {}


def lag_kernel(noise, dt_s, n_samples, n_lags, f_min=1e-5):
    """K(m) = 4 df dt^2 sum_{f >= f_min} cos(2 pi f m dt) / S(f) for lags m < n_lags, on the
    frequencies of ``channel_spectra`` for n_samples samples: <a|b> = sum_jk a_j K(|j - k|) b_k
    is the FFT inner product exactly, for series a, b that vanish outside n_lags consecutive
    samples (the zero padding keeps the circular wrap out). Cached per noise model and grid."""
    import scipy.fft

    key = (noise.label, noise.t_obs_s, float(dt_s), int(n_samples), f_min)
    if key not in _LAG_KERNELS or _LAG_KERNELS[key].size < n_lags:
        n_fft = scipy.fft.next_fast_len(n_samples, real=True)
        f = np.fft.rfftfreq(n_fft, d=dt_s)
        weight = np.zeros(f.size)
        keep = f >= f_min
        weight[keep] = 4.0 * (f[1] - f[0]) * dt_s**2 / noise.psd(f[keep])
        # irfft halves what it doubles: the zero and (n_fft even) Nyquist terms appear once
        weight[0] *= 2.0
        if n_fft % 2 == 0:
            weight[-1] *= 2.0
        _LAG_KERNELS[key] = 0.5 * n_fft * scipy.fft.irfft(weight, n_fft)[:max(n_lags, 1024)]
    return _LAG_KERNELS[key][:n_lags]


class InjectionData:
    """Noise-free data: a case's injected inspiral, Hermite-interpolable at any time.

    r(t) and Phi_phi(t) are sampled from the stored inspiral on t_j = t_end (1 - (1 - j/N)^2),
    j = 0..N, uniform in sqrt(t_end - t) (near the ISCO r - r_isco ~ sqrt(t_plunge - t)), with
    the inspiral's own dr/dt and Omega as slopes, so the interpolation is C^1 cubic Hermite.
    The envelopes H_I, H_II, the Doppler phase and f_gw are linear between grid points.

    When the data plunge before the end of the window, the inner products are split by the
    plunge window chi (1 within ``plunge_window_s`` of the plunge, sin^2 ramps of
    ``plunge_ramp_s``; ``docs/physics.md`` section 7): the envelope integrals carry 1 - chi^2
    and the chi-weighted samples are summed exactly with the FFT's lag kernel
    (``plunge_args``), because an abrupt cut-off rings for cycles once whitened and the
    envelope misses that by ~0.1 in ln L when template and data plunge seconds apart.
    """

    def __init__(self, case, inspiral, d_l_gpc, noise, dt_s=10.0, taper=0.0, n_grid=2**17,
                 panel_yr=1.0, refine_m=100.0, refine_ratio=4.0, plunge_window_s=None,
                 plunge_ramp_s=None):
        self.case, self.d_l_gpc, self.noise = case, float(d_l_gpc), noise
        m1, q, a = case["M1"], case["q"], case["a"]
        self.t_obs_s = case["T_obs"] * YRSID_SI
        m1_s = m1 * MTSUN_SI
        self.t_end_s = min(inspiral.t_end_s, self.t_obs_s)
        j = np.arange(n_grid + 1) / n_grid
        grid = self.t_end_s * (1.0 - (1.0 - j) ** 2)
        grid[-1] = self.t_end_s
        r, phi = inspiral(grid)
        rdot, omega = inspiral.rates(grid)
        if not (np.all(np.isfinite(r)) and np.all(np.isfinite(rdot))):
            raise RuntimeError("the stored inspiral does not cover the data grid")
        self.r, self.rdot = r, rdot
        angles = np.array([case["theta_S"], case["phi_S"], case["theta_K"], case["phi_K"]])
        env1, env2, doppler, f_gw = envelope_grid(
            grid, r, float(a), m1_s, m1 * q * MTSUN_SI / (self.d_l_gpc * GPC_S), angles)
        self.table = np.column_stack([grid, phi, omega, env1.real, env1.imag, env2.real,
                                      env2.imag, doppler, f_gw])
        # the Tukey window of the FFT reference spans its samples 0, dt, ..., (n - 1) dt
        self.taper = float(taper)
        n_samples = time_grid(case, dt_s).size
        self.t_w = (n_samples - 1) * dt_s
        cuts = [self.t_end_s, self.t_w, self.t_obs_s]
        if taper > 0:
            cuts += [0.5 * taper * self.t_w, (1.0 - 0.5 * taper) * self.t_w]
        self.plunge_edges = np.full(4, np.inf)
        if plunge_window_s is not None and self.t_end_s < self.t_w:
            half_width, ramp = float(plunge_window_s), float(plunge_ramp_s)
            self.plunge_edges = self.t_end_s + np.array([-half_width - ramp, -half_width,
                                                         half_width, half_width + ramp])
            cuts += list(self.plunge_edges)
        self.cuts = np.unique([c for c in cuts if 0.0 < c <= self.t_obs_s])
        edges_t = panel_times(self.t_end_s, m1_s, panel_yr * YRSID_SI, refine_m, refine_ratio)
        if np.isfinite(self.plunge_edges[0]):
            # the window's cuts end the panels there: no refinement edges within four
            # window lengths of the end (each panel costs a call 5-10 us)
            lo = self.t_end_s - 4.0 * (self.t_end_s - self.plunge_edges[0])
            edges_t = edges_t[(edges_t < lo) | (edges_t == 0.0) | (edges_t >= self.t_end_s)]
        self.bounds = np.array([hermite(r, rdot, *locate(grid, float(t), self.t_end_s))
                                for t in edges_t])  # decreasing radii
        edges_t = np.unique(np.concatenate([edges_t, self.cuts[self.cuts < self.t_end_s]]))
        # <d|d> by Gauss-Legendre in t on sub-divided panels (the interpolant <d|h> uses)
        x, w, _, _ = gauss_legendre(16)
        fine = np.unique(np.concatenate([np.linspace(lo, hi, 9)
                                         for lo, hi in zip(edges_t[:-1], edges_t[1:])]))
        half = 0.5 * np.diff(fine)[:, None]
        nodes = (0.5 * (fine[1:] + fine[:-1])[:, None] + half * x).ravel()
        self.dd = data_power(nodes, (half * w).ravel(), self.t_w, self.taper, self.plunge_edges,
                             self.kernel_args, *noise.kernel_args)
        self._plunge_samples(case, inspiral, noise, dt_s, n_samples)

    def _plunge_samples(self, case, inspiral, noise, dt_s, n_samples):
        """The exact part of the split inner products: sample weights c_j = chi_j w_j (w the
        Tukey window) and the data's lag-kernel sums q_j = sum_k K(|j - k|) c_k d_k per
        channel; dd gains the data's own exact term sum_j c_j d_j q_j."""
        from scipy.linalg import toeplitz

        lo, hi = self.plunge_edges[0], self.plunge_edges[3]
        j = np.zeros(0, int)
        if np.isfinite(lo):  # the samples strictly inside the window, where chi > 0
            j = np.arange(max(0, int(np.floor(lo / dt_s)) + 1),
                          min(n_samples - 1, int(np.ceil(hi / dt_s)) - 1) + 1)
        t = j * dt_s
        self.dt_s, self.sample_t0 = float(dt_s), float(t[0]) if j.size else 0.0
        self.sample_weight, self.sample_q = np.zeros(0), np.zeros((2, 0))
        self.lag_kernel = np.zeros(1)
        if j.size:
            window = tukey(n_samples, self.taper)[j]
            self.sample_weight = np.array([plunge_chi(x, self.plunge_edges) for x in t]) * window
            self.lag_kernel = lag_kernel(noise, dt_s, n_samples, j.size)
            cd = self.sample_weight * np.array(strain_at(case, inspiral, self.d_l_gpc, t))
            self.sample_q = cd @ toeplitz(self.lag_kernel)
            self.dd += float(np.sum(cd * self.sample_q))

    # the table's columns by name (views; assign to ``table`` to change the data)
    grid = property(lambda self: self.table[:, T], doc="grid times [s]")
    phi = property(lambda self: self.table[:, PHI], doc="Phi_phi [rad] on the grid")
    omega = property(lambda self: self.table[:, OMEGA], doc="dPhi_phi/dt [rad/s] on the grid")
    env1 = property(lambda self: self.table[:, E1_RE] + 1j * self.table[:, E1_IM],
                    doc="complex envelope H_I on the grid")
    env2 = property(lambda self: self.table[:, E2_RE] + 1j * self.table[:, E2_IM],
                    doc="complex envelope H_II on the grid")
    doppler = property(lambda self: self.table[:, DOPPLER], doc="Doppler phase [rad]")
    f_gw = property(lambda self: self.table[:, F_GW], doc="f_gw [Hz] on the grid")

    @property
    def plunge_args(self):
        """The plunge window as ``likelihood._fast_terms`` takes it: (edges [s], first sample
        time [s], dt [s], c_j, q_j per channel, K)."""
        return (self.plunge_edges, self.sample_t0, self.dt_s, self.sample_weight,
                self.sample_q, self.lag_kernel)

    @property
    def kernel_args(self):
        """The data as the numba kernels take them: (``table`` [columns ``T`` .. ``F_GW``],
        t_end [s]), as ``data_node`` reads them."""
        return self.table, self.t_end_s


def injection_from_config(config, name, root="."):
    """A configured case's injection computed in memory, as the workflow's rules compute it
    (for the command line, benchmarks and tests, which have no results/): returns a dict
    with ``case``, ``flux``, ``torque``, ``table`` (the preprocessed torque table or None),
    ``inspiral`` (its ``DenseInspiral``), ``noise`` and ``distance`` (``calibrate_distance``)."""
    from pathlib import Path

    from .fluxes import flux_from_config
    from .noise import noise_from_config
    from .torque_tables import preprocess, read_table, surrogate_dataset
    from .torques import torque_from_case, torque_table_case
    from .trajectory import run_case

    case = config["cases"][name]
    flux = flux_from_config(config["flux"], root)
    table = None
    other = torque_table_case(config["cases"], name)
    if other is not None:
        source = config["cases"][other]
        tname = source["torque"]["table"]
        entry = config["torque_tables"][tname]
        raw = (read_table(Path(root) / entry["file"]) if "file" in entry else
               surrogate_dataset(tname, entry["surrogate"], entry["simulation"]))
        table = preprocess(raw, entry.get("file", f"surrogate {tname}"), source, flux,
                           margin=config["trajectory"].get("torque_margin", 1.0))
    torque = torque_from_case(case, table)
    inspiral = run_case(case, flux, torque, config["trajectory"]).dense
    wf = config["waveform"]
    noise = noise_from_config(wf, case["T_obs"] * YRSID_SI)
    distance = calibrate_distance(case, inspiral, wf["dt_s"], noise, wf.get("taper", 0.0))
    return {"case": case, "flux": flux, "torque": torque, "table": table,
            "inspiral": inspiral, "noise": noise, "distance": distance}

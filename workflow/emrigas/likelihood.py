r"""Noise-weighted inner products and SNRs of the two LISA channels (``physics.md`` section 7).

``inner_product_fft`` is the exact reference: <a|b> = 4 Re sum_f a~*(f) b~(f) / S_n(f) df over
the FFT of full-rate time series, summed over channels I and II, with an optional Tukey taper.
``snr_envelope`` is the fast path for a slowly chirping signal h = Re[H e^{i Psi}]:
<h|h> ~ int sum_alpha |H_alpha(t)|^2 / S_n(f_gw(t)) dt on a coarse time grid.
"""

import math

import numpy as np
from numba import njit

from .constants import GPC_S, MTSUN_SI, YRSID_SI
from .fluxes import flux_at_spin
from .noise import noise_from_config, psd_value
from .orbits import r_isco
from .torques import POWER_LAW, TorqueModel
from .trajectory import drdt, integrate_inspiral, rhs, tolerances
from .waveform import aak_waveform, envelope_node, envelope_power, inclination


def tukey(n, alpha):
    """Tukey window of n samples with taper fraction alpha (0 = no taper)."""
    if alpha <= 0:
        return np.ones(n)
    from scipy.signal.windows import tukey as _tukey

    return _tukey(n, alpha)


def inner_product_fft(a_channels, b_channels, dt_s, noise, taper=0.0, f_min=1e-5):
    """Exact <a|b> summed over channels; each argument is a tuple (h_I, h_II) sampled at dt_s;
    ``noise`` is a ``noise.NoiseModel``; ``b_channels=None`` means b = a. The windowed series are zero-padded to a fast FFT
    length (which samples the same continuous spectrum more finely)."""
    import scipy.fft

    n = len(a_channels[0])
    window = tukey(n, taper)
    n_fft = scipy.fft.next_fast_len(n, real=True)
    f = np.fft.rfftfreq(n_fft, d=dt_s)
    keep = f >= f_min
    weight = 4.0 * (f[1] - f[0]) / noise.psd(f[keep])
    total = 0.0
    for i, a in enumerate(a_channels):
        a_f = scipy.fft.rfft(a * window, n_fft)[keep] * dt_s
        b_f = a_f if b_channels is None else scipy.fft.rfft(b_channels[i] * window, n_fft)[
            keep] * dt_s
        total += float(np.sum(weight * (a_f.conj() * b_f).real))
    return total


def snr_fft(channels, dt_s, noise, taper=0.0):
    """Exact SNR sqrt(<h|h>) of a two-channel time series."""
    return np.sqrt(inner_product_fft(channels, None, dt_s, noise, taper))


def snr_envelope(t_s, envelope_sq, f_gw, noise):
    """Fast SNR from the envelope: sqrt(int sum_alpha |H_alpha|^2 / S_n(f_gw) dt) (trapezoid)."""
    return float(np.sqrt(np.trapezoid(envelope_sq / noise.psd(f_gw), t_s)))


def calibrated_injection(case, inspiral_fn, dt_s, noise, taper=0.0, n_envelope=20001):
    """A case's injection at the distance that gives its target SNR (paper Sec. III A).

    ``inspiral_fn(t_out_s)`` returns the injected inspiral sampled at t_out_s. The waveform is
    computed at D = 1 Gpc on a ``dt_s`` grid; SNR scales as 1/D, so D_L = SNR_exact(1 Gpc) /
    target, with the exact FFT SNR as the reference. Returns a dict with ``t_s``, ``h_I``,
    ``h_II`` (at D_L), ``D_L_Gpc``, and the SNRs at D_L: ``snr_exact`` (= the target) and
    ``snr`` (the envelope SNR on ``n_envelope`` nodes), and ``snr_exact_no_taper``.
    """
    t_obs = case["T_obs"] * YRSID_SI
    angles = (case["theta_S"], case["phi_S"], case["theta_K"], case["phi_K"])
    m2 = case["M1"] * case["q"]
    grid = np.arange(0.0, t_obs, dt_s)
    ins = inspiral_fn(grid)
    ok = np.isfinite(ins.r)
    h = aak_waveform(grid[ok], ins.r[ok], ins.phi_phi[ok], case["a"], case["M1"], m2, 1.0, *angles)
    snr_exact_1 = snr_fft(h, dt_s, noise, taper)
    coarse = np.linspace(0.0, t_obs, n_envelope)
    ins_c = inspiral_fn(coarse)
    ok_c = np.isfinite(ins_c.r)
    env, f = envelope_power(coarse[ok_c], ins_c.r[ok_c], case["a"], case["M1"], m2, 1.0, *angles)
    snr_env_1 = snr_envelope(coarse[ok_c], env, f, noise)
    d_l = snr_exact_1 / case["snr"]
    return {"t_s": grid[ok], "h_I": h[0] / d_l, "h_II": h[1] / d_l, "D_L_Gpc": d_l,
            "snr_exact": snr_exact_1 / d_l, "snr": snr_env_1 / d_l,
            "snr_exact_no_taper": snr_fft(h, dt_s, noise, 0.0) / d_l}


# --- the 12-parameter likelihood ----------------------------------------------------------

PARAMETERS = ("lnM1", "lnM2", "a", "r0", "Phi0", "D_L", "cos_theta_S", "phi_S",
              "cos_theta_K", "phi_K", "A", "n")
UNITS = ("ln(Msun)", "ln(Msun)", "M1", "M1", "rad", "Gpc", "1", "rad", "1", "rad", "1", "1")
PERIODIC = ("Phi0", "phi_S", "phi_K")
# masses outside these ranges give ln L = -inf (the schema's M1 range; q of an E/IMRI)
M1_RANGE_MSUN = (1.0e4, 1.0e9)
Q_RANGE = (1.0e-7, 0.1)


def case_parameters(case, d_l_gpc, amp=0.0, n=0.0):
    """The 12-vector (``PARAMETERS``) of a case config at distance d_l_gpc and torque (A, n)."""
    m1 = case["M1"]
    return np.array([np.log(m1), np.log(m1 * case["q"]), case["a"], case["r0"], case["Phi0"],
                     d_l_gpc, np.cos(case["theta_S"]), case["phi_S"], np.cos(case["theta_K"]),
                     case["phi_K"], amp, n])


def physical(theta):
    """(M1 [Msun], q, a, r0, Phi0, D_L [Gpc], theta_S, phi_S, theta_K, phi_K, A, n)."""
    m1, m2 = np.exp(theta[0]), np.exp(theta[1])
    return (m1, m2 / m1, theta[2], theta[3], theta[4], theta[5], np.arccos(theta[6]), theta[7],
            np.arccos(theta[8]), theta[9], theta[10], theta[11])


def in_domain(theta, flux, stop_offset):
    """False where the template is undefined: a outside [0, 1) or the flux table, r0 at or
    inside r_isco(a) + stop_offset, masses outside ``M1_RANGE_MSUN`` / ``Q_RANGE``, D_L <= 0,
    |cos theta| > 1, or non-finite values."""
    theta = np.asarray(theta, float)
    if theta.shape != (12,) or not np.all(np.isfinite(theta)):
        return False
    m1, q = np.exp(theta[0]), np.exp(theta[1] - theta[0])
    a_lo, a_hi = flux.spin_range
    return bool(M1_RANGE_MSUN[0] <= m1 <= M1_RANGE_MSUN[1] and Q_RANGE[0] <= q <= Q_RANGE[1]
                and a_lo <= theta[2] <= a_hi and theta[2] < 1.0
                and theta[3] > r_isco(theta[2]) + stop_offset and theta[5] > 0.0
                and abs(theta[6]) <= 1.0 and abs(theta[8]) <= 1.0)


def _gauss_legendre(nq):
    """Nodes x, weights w on [-1, 1] and the matrix J[j, k] = int_{x_j}^1 l_k(x) dx of the
    Lagrange basis l_k (cumulative quadrature from the top of a panel)."""
    from numpy.polynomial import legendre

    x, w = legendre.leggauss(nq)
    vander = legendre.legvander(x, nq - 1)  # P_m(x_j)
    tail = np.empty((nq, nq))  # int_{x_j}^1 P_m = (P_{m-1} - P_{m+1}) / (2m + 1), m >= 1
    tail[:, 0] = 1.0 - x
    full = legendre.legvander(x, nq)
    for m in range(1, nq):
        tail[:, m] = (full[:, m - 1] - full[:, m + 1]) / (2 * m + 1)
    coef = np.linalg.inv(vander)  # Legendre coefficients of the interpolant from node values
    return x, w, tail @ coef, coef


@njit(cache=True)
def _locate(grid_t, t, t_end):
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


@njit(cache=True)
def _hermite(y, dy, j, s, h):
    """Cubic Hermite interpolation of y (slopes dy) at fraction s of grid interval j."""
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1) * y[j] + (s3 - 2 * s2 + s) * h * dy[j]
            + (3 * s2 - 2 * s3) * y[j + 1] + (s3 - s2) * h * dy[j + 1])


@njit(cache=True)
def _data_node(t, dgrid, dphi, domega, denv1, denv2, ddop, dfreq, d_end):
    """Envelopes, phase 2 Phi + Phi_D and f_gw [Hz] of the data at time t [s]: Phi_phi by
    cubic Hermite (slope Omega), the slowly varying rest linearly."""
    j, s, h = _locate(dgrid, t, d_end)
    phi = _hermite(dphi, domega, j, s, h)
    e1 = denv1[j] + s * (denv1[j + 1] - denv1[j])
    e2 = denv2[j] + s * (denv2[j + 1] - denv2[j])
    dop = ddop[j] + s * (ddop[j + 1] - ddop[j])
    return e1, e2, 2.0 * phi + dop, dfreq[j] + s * (dfreq[j + 1] - dfreq[j])


@njit(cache=True)
def _envelope_grid(t, r, a, m1_s, m2_over_d, ang):
    """Envelopes H_I, H_II, Doppler phase and f_gw of an inspiral r(t) on its time grid."""
    ln = inclination(ang[0], ang[1], ang[2], ang[3])
    e1 = np.empty(t.size, np.complex128)
    e2 = np.empty(t.size, np.complex128)
    dop, freq = np.empty(t.size), np.empty(t.size)
    for i in range(t.size):
        om = 1.0 / (r[i] * math.sqrt(r[i]) + a)
        e1[i], e2[i], dop[i], freq[i] = envelope_node(t[i], om, m1_s, m2_over_d, ln, ang[0],
                                                      ang[1], ang[2], ang[3])
    return e1, e2, dop, freq


@njit(cache=True)
def _panel_nodes(r_top, r_bot, x, a, q, fk, ty, cx, k, r_max, pre, work, tp, tb, tc, g1, om):
    """Fill g1 with -dt/dr [M1/M1] and om with Omega [1/M1] at the panel's Gauss nodes in r;
    False if dr/dt >= 0 anywhere (a torque pushing the orbit outward: no inspiral)."""
    half, mid = 0.5 * (r_top - r_bot), 0.5 * (r_top + r_bot)
    for j in range(x.size):
        drdt_j, om[j] = rhs(mid + half * x[j], a, q, fk, ty, cx, k, r_max, pre, work,
                            POWER_LAW, tp, tb, tc)
        if not drdt_j < 0.0:
            return False
        g1[j] = -1.0 / drdt_j
    return True


@njit(cache=True)
def _split_point(g1, coef, half, t_top, tau):
    """x in [-1, 1] where t(x) = t_top + half int_x^1 p = tau (p: the panel's interpolant of
    -dt/dr), by bracketed Newton iteration."""
    nq = g1.size
    a = coef @ g1
    lo, hi = -1.0, 1.0
    xx = 0.0
    p = np.empty(nq + 1)
    for _ in range(50):
        p[0], p[1] = 1.0, xx
        for m in range(1, nq):
            p[m + 1] = ((2 * m + 1) * xx * p[m] - m * p[m - 1]) / (m + 1)
        tail = a[0] * (1.0 - xx)
        slope = a[0]
        for m in range(1, nq):
            tail += a[m] * (p[m - 1] - p[m + 1]) / (2 * m + 1)
            slope += a[m] * p[m]
        resid = t_top + half * tail - tau  # decreasing in x
        if resid > 0.0:
            lo = xx
        else:
            hi = xx
        step = resid / (half * slope)
        nxt = xx + step
        if not (lo < nxt < hi):
            nxt = 0.5 * (lo + hi)
        if abs(nxt - xx) < 1e-15:
            return nxt
        xx = nxt
    return xx


@njit(cache=True)
def tukey_weight(t, t_w, alpha):
    """Value at time t [s] of the Tukey window over [0, t_w] with taper fraction alpha (the
    continuous form of ``tukey``; 0 outside [0, t_w])."""
    if t < 0.0 or t > t_w:
        return 0.0
    if alpha <= 0.0:
        return 1.0
    x = min(t, t_w - t) / t_w
    return 1.0 if x >= 0.5 * alpha else 0.5 * (1.0 - math.cos(2.0 * math.pi * x / alpha))


@njit(cache=True)
def _fast_terms(m1_msun, q, a, r0, phi0, d_gpc, ang, amp, n_pl, cuts, t_w, taper, r_stop,
                bounds, fk, tx, ty, c, k, r_max, x, w, jmat, coef, noise_code, t_obs_yr,
                dgrid, dphi, domega, denv1, denv2, ddop, dfreq, d_end):
    """(<d|h>, <h|h>) by envelope integration over Gauss nodes in r of the template inspiral.

    The template's t(r) and Phi(r) are quadratures of dt/dr = 1 / (dr/dt) on panels whose
    edges are ``bounds`` (decreasing radii, from the data's inspiral) clipped to (r_stop, r0).
    A panel that crosses one of ``cuts`` (increasing times [s]: the end of the data, the edges
    of the Tukey taper over [0, t_w], and last T_obs) is split there, so that no integrand
    has a kink or jump inside a panel; the integrand carries the window squared, as the FFT
    reference does. Returns (nan, nan) if the orbit does not shrink.
    """
    m1_s = m1_msun * MTSUN_SI
    m2_over_d = q * m1_s / (d_gpc * GPC_S)
    ln = inclination(ang[0], ang[1], ang[2], ang[3])
    cx, pre = flux_at_spin(a, fk, tx, ty, c, k, r_max)
    work = np.empty(3 * (k + 1))
    tp = np.array([amp, n_pl, 0.0, 0.0])
    tb = np.zeros(2)
    tc = np.zeros((4, 1))
    nq = x.size
    g1, om, g2 = np.empty(nq), np.empty(nq), np.empty(nq)
    dh, hh = 0.0, 0.0
    t_top, phi_top, r_top = 0.0, phi0, r0
    ib = 0
    while ib < bounds.size and bounds[ib] >= r0:
        ib += 1
    icut = 0
    while True:
        r_bot = bounds[ib] if ib < bounds.size and bounds[ib] > r_stop else r_stop
        if not _panel_nodes(r_top, r_bot, x, a, q, fk, ty, cx, k, r_max, pre, work, tp, tb, tc,
                            g1, om):
            return np.nan, np.nan
        half = 0.5 * (r_top - r_bot)
        split = t_top + half * (w @ g1) > cuts[icut] / m1_s
        if split:  # end the panel where t reaches the cut; the next panel starts there
            r_bot = 0.5 * (r_top + r_bot) + half * _split_point(g1, coef, half, t_top,
                                                                 cuts[icut] / m1_s)
            half = 0.5 * (r_top - r_bot)
            _panel_nodes(r_top, r_bot, x, a, q, fk, ty, cx, k, r_max, pre, work, tp, tb, tc,
                         g1, om)
        g2[:] = g1 * om
        t_nodes = t_top + half * (jmat @ g1)
        phi_nodes = phi_top + half * (jmat @ g2)
        for j in range(nq):
            t_s = t_nodes[j] * m1_s
            e1, e2, doppler, f = envelope_node(t_s, om[j], m1_s, m2_over_d, ln, ang[0], ang[1],
                                               ang[2], ang[3])
            wt = half * w[j] * g1[j] * m1_s * tukey_weight(t_s, t_w, taper) ** 2  # dt [s]
            hh += wt * (abs(e1) ** 2 + abs(e2) ** 2) / psd_value(f, noise_code, t_obs_yr)
            if t_s < d_end:
                d1, d2, psi_d, fd = _data_node(t_s, dgrid, dphi, domega, denv1, denv2, ddop,
                                               dfreq, d_end)
                dpsi = psi_d - 2.0 * phi_nodes[j] - doppler
                cross = (d1 * e1.conjugate() + d2 * e2.conjugate()) * complex(
                    math.cos(dpsi), math.sin(dpsi))
                dh += wt * cross.real / psd_value(0.5 * (f + fd), noise_code, t_obs_yr)
        t_bot = t_top + half * (w @ g1)
        if split:
            t_bot = cuts[icut] / m1_s
            if icut == cuts.size - 1:
                break
            icut += 1
        elif r_bot <= r_stop:
            break
        else:
            ib += 1
        t_top, phi_top, r_top = t_bot, phi_top + half * (w @ g2), r_bot
    return dh, hh


@njit(cache=True)
def _data_power(t_nodes, w_nodes, t_w, taper, dgrid, dphi, domega, denv1, denv2, ddop, dfreq,
                d_end, noise_code, t_obs_yr):
    total = 0.0
    for i in range(t_nodes.size):
        d1, d2, _, fd = _data_node(t_nodes[i], dgrid, dphi, domega, denv1, denv2, ddop, dfreq,
                                   d_end)
        total += (w_nodes[i] * tukey_weight(t_nodes[i], t_w, taper) ** 2
                  * (abs(d1) ** 2 + abs(d2) ** 2) / psd_value(fd, noise_code, t_obs_yr))
    return total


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


class InjectionData:
    """Noise-free data: a case's injected inspiral, Hermite-interpolable at any time.

    r(t) and Phi_phi(t) are stored on t_j = t_end (1 - (1 - j/N)^2), j = 0..N, which is
    uniform in sqrt(t_end - t): near the ISCO r - r_isco ~ sqrt(t_plunge - t). Slopes are the
    trajectory's own dr/dt and Omega, so the interpolation is C^1 cubic Hermite.
    """

    def __init__(self, case, flux, torque, traj_cfg, d_l_gpc, noise, dt_s=10.0, taper=0.0,
                 n_grid=2**17, panel_yr=1.0, refine_m=100.0, refine_ratio=4.0):
        self.case, self.d_l_gpc, self.noise = case, float(d_l_gpc), noise
        self.torque_label = torque.label
        tol = tolerances(traj_cfg)
        m1, q, a = case["M1"], case["q"], case["a"]
        self.t_obs_s = case["T_obs"] * YRSID_SI
        m1_s = m1 * MTSUN_SI
        args = (m1, q, a, case["r0"], case["Phi0"], self.t_obs_s, flux, torque)
        end = integrate_inspiral(*args, **tol)
        self.t_end_s = end.t_end_s
        j = np.arange(n_grid + 1) / n_grid
        grid = self.t_end_s * (1.0 - (1.0 - j) ** 2)
        grid[-1] = self.t_end_s
        ins = integrate_inspiral(*args, t_out_s=grid, **tol)
        if not np.isfinite(ins.r[-1]):  # the stop time is found to ~1e-16 relative
            ins.r[-1], ins.phi_phi[-1] = ins.r_end, ins.phi_end
        self.grid, self.r, self.phi = grid, ins.r, ins.phi_phi
        self.rdot = drdt(ins.r, a, q, flux, torque) / m1_s
        self.omega = 1.0 / (ins.r ** 1.5 + a) / m1_s
        angles = np.array([case["theta_S"], case["phi_S"], case["theta_K"], case["phi_K"]])
        self.env1, self.env2, self.doppler, self.f_gw = _envelope_grid(
            grid, ins.r, float(a), m1_s, m1 * q * MTSUN_SI / (self.d_l_gpc * GPC_S), angles)
        # the Tukey window of the FFT reference spans its samples 0, dt, ..., (n - 1) dt
        self.taper = float(taper)
        self.t_w = (np.arange(0.0, self.t_obs_s, dt_s).size - 1) * dt_s
        cuts = [self.t_end_s, self.t_w, self.t_obs_s]
        if taper > 0:
            cuts += [0.5 * taper * self.t_w, (1.0 - 0.5 * taper) * self.t_w]
        self.cuts = np.unique([c for c in cuts if 0.0 < c <= self.t_obs_s])
        edges_t = panel_times(self.t_end_s, m1_s, panel_yr * YRSID_SI, refine_m, refine_ratio)
        self.bounds = np.array([self.r_at(t) for t in edges_t])  # decreasing radii
        edges_t = np.unique(np.concatenate([edges_t, self.cuts[self.cuts < self.t_end_s]]))
        self.dd = self._self_product(edges_t)

    @property
    def kernel_args(self):
        return (self.grid, self.phi, self.omega, self.env1, self.env2, self.doppler, self.f_gw,
                self.t_end_s)

    def r_at(self, t_s):
        """r [M1] of the data at time t_s [s]."""
        return _hermite(self.r, self.rdot, *_locate(self.grid, float(t_s), self.t_end_s))

    def _self_product(self, edges_t, nq=16, sub=8):
        """<d|d> by Gauss-Legendre in t on sub-divided panels (the same interpolant as <d|h>)."""
        x, w, _, _ = _gauss_legendre(nq)
        fine = np.unique(np.concatenate([np.linspace(lo, hi, sub + 1)
                                         for lo, hi in zip(edges_t[:-1], edges_t[1:])]))
        half = 0.5 * np.diff(fine)[:, None]
        nodes = (0.5 * (fine[1:] + fine[:-1])[:, None] + half * x).ravel()
        weights = (half * w).ravel()
        return _data_power(nodes, weights, self.t_w, self.taper, *self.kernel_args,
                           *self.noise.kernel_args)


class FastLikelihood:
    """ln L(theta) = -<d - h|d - h> / 2 over ``PARAMETERS`` for noise-free ``InjectionData``.

    The template is a power-law torque inspiral (paper Eq. 6). <d|h> and <h|h> are envelope
    integrals (``physics.md`` section 7) over Gauss-Legendre nodes in r of the template; see
    ``_fast_terms``. Outside the physical domain (``in_domain``) or where the torque makes the
    orbit grow, ln L = -inf.
    """

    def __init__(self, data, flux, traj_cfg, nq=12):
        self.data, self.flux = data, flux
        self.stop_offset = traj_cfg.get("stop_offset", 1e-3)
        self.x, self.w, self.jmat, self.coef = _gauss_legendre(nq)
        self.n_calls = 0

    def terms(self, theta):
        """(<d|d>, <d|h>, <h|h>) at theta (nan where undefined)."""
        m1, q, a, r0, phi0, d, th_s, ph_s, th_k, ph_k, amp, n = physical(theta)
        ang = np.array([th_s, ph_s, th_k, ph_k])
        dat = self.data
        dh, hh = _fast_terms(m1, q, a, r0, phi0, d, ang, amp, n, dat.cuts, dat.t_w, dat.taper,
                             r_isco(a) + self.stop_offset, dat.bounds, *self.flux.args,
                             self.x, self.w, self.jmat, self.coef, *dat.noise.kernel_args,
                             *dat.kernel_args)
        return dat.dd, dh, hh

    def __call__(self, theta):
        self.n_calls += 1
        if not in_domain(theta, self.flux, self.stop_offset):
            return -np.inf
        dd, dh, hh = self.terms(theta)
        if not np.isfinite(dh):
            return -np.inf
        return -0.5 * (dd - 2.0 * dh + hh)


class ExactLikelihood:
    """The reference ln L = -<d - h|d - h> / 2 with the FFT inner product of full-rate series
    (``inner_product_fft``) on the injection's time grid of cadence dt_s. The data are
    recomputed in float64 rather than read from waveform.nc, which stores float32 strain."""

    def __init__(self, case, flux, torque, traj_cfg, d_l_gpc, noise, dt_s, taper):
        self.case, self.flux, self.noise = case, flux, noise
        self.dt_s, self.taper, self.tol = dt_s, taper, tolerances(traj_cfg)
        self.stop_offset = traj_cfg.get("stop_offset", 1e-3)
        self.t_obs_s = case["T_obs"] * YRSID_SI
        self.grid = np.arange(0.0, self.t_obs_s, dt_s)
        theta = case_parameters(case, d_l_gpc)
        ins = integrate_inspiral(case["M1"], case["q"], case["a"], case["r0"], case["Phi0"],
                                 self.t_obs_s, flux, torque, t_out_s=self.grid, **self.tol)
        self.data = self._waveform(theta, ins)

    def _waveform(self, theta, ins):
        m1, q, a, *_, d, th_s, ph_s, th_k, ph_k, _, _ = physical(theta)
        ok = np.isfinite(ins.r)
        out = np.zeros((2, self.grid.size))
        out[0, ok], out[1, ok] = aak_waveform(self.grid[ok], ins.r[ok], ins.phi_phi[ok], a, m1,
                                              m1 * q, d, th_s, ph_s, th_k, ph_k)
        return out

    def template(self, theta):
        """(h_I, h_II) of the power-law template at theta on the data grid."""
        m1, q, a, r0, phi0, *_, amp, n = physical(theta)
        ins = integrate_inspiral(m1, q, a, r0, phi0, self.t_obs_s, self.flux,
                                 TorqueModel.power_law(amp, n), t_out_s=self.grid, **self.tol)
        return self._waveform(theta, ins)

    def __call__(self, theta):
        if not in_domain(theta, self.flux, self.stop_offset):
            return -np.inf
        res = self.data - self.template(theta)
        return -0.5 * inner_product_fft(res, None, self.dt_s, self.noise, self.taper)


def fisher_matrix(like, theta0, steps=None, n_iter=3, bounds=None):
    """F_ij = -d^2 ln L / dtheta_i dtheta_j at theta0 by central differences of ``like``.

    ``like`` should have its maximum (ln L = 0) at theta0, i.e. data = the template at theta0;
    then F is the Fisher matrix <d_i h|d_j h>. Steps start at ``steps`` and are reset to the
    conditional 1-sigma widths 1/sqrt(F_ii) ``n_iter`` times, so that each difference moves
    ln L by O(1), well inside the quadratic regime and far above the quadrature noise.
    ``bounds`` maps a parameter index to its (lower, upper) domain: steps stay within 45% of
    the distance to it (e.g. cos theta_K = 0.9992 for case 3).
    """
    theta0 = np.asarray(theta0, float)
    nd = theta0.size
    h = np.full(nd, 1e-6) if steps is None else np.asarray(steps, float).copy()
    h_max = np.full(nd, np.inf)
    for i, (lo, hi) in (bounds or {}).items():
        h_max[i] = 0.45 * min(theta0[i] - lo, hi - theta0[i])
    h = np.minimum(h, h_max)
    l0 = like(theta0)
    for it in range(n_iter + 1):
        diag = np.empty(nd)
        for i in range(nd):
            e = np.zeros(nd)
            e[i] = h[i]
            diag[i] = -(like(theta0 + e) - 2.0 * l0 + like(theta0 - e)) / h[i] ** 2
        if it < n_iter:
            h = np.minimum(np.where(diag > 0, 1.0 / np.sqrt(np.abs(diag)), 10.0 * h), h_max)
    fisher = np.diag(diag)
    for i in range(nd):
        for j in range(i + 1, nd):
            ei, ej = np.zeros(nd), np.zeros(nd)
            ei[i], ej[j] = h[i], h[j]
            val = (like(theta0 + ei + ej) - like(theta0 + ei - ej) - like(theta0 - ei + ej)
                   + like(theta0 - ei - ej)) / (4.0 * h[i] * h[j])
            fisher[i, j] = fisher[j, i] = -val
    return fisher


def ellipse_points(theta0, fisher, n, radius=3.0, seed=0):
    """n points theta0 + radius_k C^{1/2} u_k inside the radius-sigma Fisher ellipse
    (C = F^{-1}; u_k isotropic unit vectors, radius_k uniform in [0, radius])."""
    rng = np.random.default_rng(seed)
    root = whitening(fisher)
    u = rng.standard_normal((n, theta0.size))
    u /= np.linalg.norm(u, axis=1)[:, None]
    return theta0 + (rng.uniform(0.0, radius, n)[:, None] * u) @ root.T


def whitening(fisher):
    """Matrix W with W W^T = F^{-1}: theta = theta0 + W z makes the Fisher ln L isotropic."""
    vals, vecs = np.linalg.eigh(np.linalg.inv(fisher))
    return vecs * np.sqrt(np.clip(vals, 0.0, None))


def best_fit(like, theta_start, fisher, gtol=1e-6, eps=1e-4):
    """Maximum of ``like`` found by BFGS from theta_start in Fisher-whitened coordinates, with
    finite-difference gradients of step ``eps`` sigma (much smaller steps drown the gradient
    in the quadrature noise of the fast ln L).

    Local: for a table-torque injection start from the power-law fit to the table (A_fit,
    n_fit), not from A_expected, n = 4, whose basin may hold a worse local maximum.
    """
    from scipy.optimize import minimize

    root = whitening(fisher)
    theta_start = np.asarray(theta_start, float)
    res = minimize(lambda z: -like(theta_start + root @ z), np.zeros(theta_start.size),
                   method="BFGS", options={"gtol": gtol, "eps": eps, "maxiter": 5000})
    return theta_start + root @ res.x, -res.fun


class CaseLikelihood:
    """Everything ln L needs for one configured case (rules, command line, benchmark, tests).

    ``fast``/``exact``: ln L for the injection with its own torque; ``reference``: the fast
    ln L for data = the power-law template at ``theta_expected`` (maximum 0 there: the
    Fisher matrix is its Hessian). Built lazily: ``exact`` costs a full-rate waveform.
    """

    def __init__(self, case, flux, torque, expected, traj_cfg, wf_cfg, d_l_gpc):
        self.case, self.flux, self.torque = case, flux, torque
        self.traj_cfg, self.wf_cfg, self.d_l_gpc = traj_cfg, wf_cfg, float(d_l_gpc)
        self.noise = noise_from_config(wf_cfg, case["T_obs"] * YRSID_SI)
        self.theta_expected = case_parameters(case, d_l_gpc, *expected)
        self._cache = {}

    def _data(self, torque):
        return InjectionData(self.case, self.flux, torque, self.traj_cfg, self.d_l_gpc,
                             self.noise, self.wf_cfg["dt_s"], self.wf_cfg["taper"])

    @property
    def fast(self):
        if "fast" not in self._cache:
            self._cache["fast"] = FastLikelihood(self._data(self.torque), self.flux,
                                                 self.traj_cfg)
        return self._cache["fast"]

    @property
    def reference(self):
        if "reference" not in self._cache:
            pl = TorqueModel.power_law(self.theta_expected[10], self.theta_expected[11])
            self._cache["reference"] = FastLikelihood(self._data(pl), self.flux, self.traj_cfg)
        return self._cache["reference"]

    @property
    def exact(self):
        if "exact" not in self._cache:
            self._cache["exact"] = ExactLikelihood(
                self.case, self.flux, self.torque, self.traj_cfg, self.d_l_gpc, self.noise,
                self.wf_cfg["dt_s"], self.wf_cfg["taper"])
        return self._cache["exact"]

    def fisher(self):
        """Fisher matrix at theta_expected (``fisher_matrix`` of ``reference``)."""
        cosines = {PARAMETERS.index(p): (-1.0, 1.0) for p in ("cos_theta_S", "cos_theta_K")}
        return fisher_matrix(self.reference, self.theta_expected, bounds=cosines)


def case_at(case, theta):
    """A copy of a case config with its binary and sky parameters set from theta."""
    m1, q, a, r0, phi0, _, th_s, ph_s, th_k, ph_k, _, _ = (float(v) for v in physical(theta))
    return dict(case, M1=m1, q=q, a=a, r0=r0, Phi0=phi0, theta_S=th_s, phi_S=ph_s,
                theta_K=th_k, phi_K=ph_k)

r"""The 12-parameter ln L of a case: the fast envelope likelihood, the exact FFT reference, and
the one factory (``case_likelihood``) that rules, command line, benchmarks and tests use.

ln L(theta) = -<d - h(theta)|d - h(theta)> / 2 summed over channels I and II (paper Sec. II B)
for noise-free data d and the power-law torque template h (Eq. 6) over
``parameters.PARAMETERS``.

* ``FastLikelihood``: <d|h> and <h|h> are envelope integrals (``docs/physics.md`` section 7)
  over Gauss-Legendre nodes in r of the template; the template's t(r) and Phi_phi(r) are
  quadratures of dt/dr, so no ODE is solved per call. Around plunging data's end the
  products are exact lag-kernel sums over the template's samples (``InjectionData``'s plunge
  window), where the envelope cannot follow abrupt cut-offs.
* ``ExactLikelihood``: FFT of full-rate residuals at the waveform cadence with the Tukey
  taper, the template integrated by the DOP853 inspiral.

Outside the template's domain (``parameters.in_domain``) or where the torque exceeds
``parameters.MAX_TORQUE_RATIO`` times the GW torque, ln L = -inf.

The kernels on the fast ln L's path (here and the node functions they call in ``fluxes``,
``torques``, ``orbits``, ``waveform``, ``injection``, ``noise``, ``inner_products``) are
compiled with numba's ``error_model="numpy"``: a division by zero gives inf or nan, which the
callers test, instead of a check on every division that raises.
"""

import math

import numpy as np
from numba import njit

from .constants import GPC_S, MTSUN_SI, YRSID_SI
from .fluxes import FLUX_TEUKOLSKY, edot_given_omega, flux_at_spin, table_ratio
from .injection import InjectionData, channels, data_node, plunge_chi
from .inner_products import (channel_spectra, gauss_legendre, inner_product_fft,
                             spectral_product, tukey_weight)
from .noise import noise_from_config, psd_value
from .orbits import dL_dr, omega_cbrt, r_isco
from .parameters import MAX_TORQUE_RATIO, case_parameters, domain_ok, in_domain, physical
from .torques import TorqueModel, ldot_power_law
from .trajectory import integrate_inspiral, tolerances
from .waveform import cos_sin, envelope_node, observed_frequency, sky_frame


@njit(cache=True, error_model="numpy")
def _panel_nodes(r_top, r_bot, x, a, q, flux, cx, pre, amp, n_pl, g1, om, third, work):
    """Fill g1 with -dt/dr [M1/M1], om with Omega [1/M1] and third with Omega^(1/3) at the
    panel's Gauss nodes in r; False where the template is outside its regime: |Ldot_env| >
    MAX_TORQUE_RATIO |Ldot_GW| (the perturbative, GW-driven inspiral the template and this
    quadrature assume). The equations of ``trajectory.rhs`` for the power-law torque, with
    Ldot_GW = -q Edot / Omega multiplied through (one division per node instead of three).
    The square roots, divisions and Halley steps come first in a loop of their own, which
    compiles to vector instructions; ``work``: (2, nq) scratch for sqrt(r) and dL/dr."""
    fk, _, xb, _, r_max = flux
    half, mid = 0.5 * (r_top - r_bot), 0.5 * (r_top + r_bot)
    sr, dl = work[0], work[1]
    for j in range(x.size):
        r = mid + half * x[j]
        s = math.sqrt(r)  # locals, not the arrays: their stores may alias for the compiler
        o = 1.0 / (r * s + a)
        sr[j], om[j], third[j], dl[j] = s, o, omega_cbrt(s, o, a), dL_dr(a, r)
    for j in range(x.size):
        r = mid + half * x[j]
        if fk == FLUX_TEUKOLSKY and r <= r_max:  # the common case, inlined: a call costs more
            o = om[j]
            edot = 6.4 * o * o * o * third[j] * table_ratio(sr[j], xb, cx, pre)
        else:
            edot = edot_given_omega(a, r, sr[j], om[j], third[j], fk, xb, cx, r_max, pre)
        gw_om = q * edot
        env_om = ldot_power_law(amp, n_pl, q, r) * om[j]  # -Ldot_GW Omega and Ldot_env Omega
        if not abs(env_om) <= MAX_TORQUE_RATIO * abs(gw_om):
            return False
        g1[j] = dl[j] * om[j] / (gw_om - env_om)
    return True


# Bonnet's recurrence P_{m+1} = ((2m + 1) x P_m - m P_{m-1}) / (m + 1) and the tail
# int_x^1 P_m = (P_{m-1} - P_{m+1}) / (2m + 1) with their divisions done once: in the noise
# term's Newton iterations they were most of the cost of a point
_M = np.arange(64.0)
_REC_A, _REC_B, _TAIL = (2 * _M + 1) / (_M + 1), _M / (_M + 1), 1.0 / (2 * _M + 1)


@njit(cache=True, error_model="numpy")
def _newton_x(a, half, t_top, tau, xx, p):
    """(xx, s): x = xx + s in [-1, 1] where t(x) = t_top + half int_x^1 p = tau, for the
    Legendre series ``a`` of a panel's -dt/dr, by bracketed Newton iteration from ``xx``, to
    |dx| < 1e-12 (the round-off of t ~ 1e7 M1 limits x to ~1e-14; 1e-12 is 1e-6 s of a 0.1-yr
    panel): Newton converges quadratically: after a step s the error left is about
    |p'/(2p)| s^2, below 1e-12 for s < 1e-7 unless -dt/dr changes by a factor e within 0.005
    in x, so the step that would only confirm it is not taken. On return p holds
    P_0..P_nq at the last iterate xx, for the caller's other series there (s = 0 if the
    iteration did not converge)."""
    nq = a.size
    lo, hi = -1.0, 1.0
    for _ in range(50):
        p[0], p[1] = 1.0, xx
        for m in range(1, nq):
            p[m + 1] = _REC_A[m] * xx * p[m] - _REC_B[m] * p[m - 1]
        slope, tail = a[0], a[0] * (1.0 - xx)
        for m in range(1, nq):
            slope += a[m] * p[m]
            tail += a[m] * (p[m - 1] - p[m + 1]) * _TAIL[m]
        resid = t_top + half * tail - tau  # decreasing in x
        if resid > 0.0:
            lo = xx
        else:
            hi = xx
        if half * slope == 0.0:  # a panel of zero duration, or a stationary point: bisect
            xx = 0.5 * (lo + hi)
            continue
        step = resid / (half * slope)
        if abs(step) < 1e-7:  # before the bracket test: a zero residual is no reason to bisect
            return xx, step
        xx = xx + step if lo < xx + step < hi else 0.5 * (lo + hi)
    return xx, 0.0


@njit(cache=True, error_model="numpy")
def _time_to_x(a, half, t_top, tau, xx, p):
    """x in [-1, 1] where the panel's t(x) = tau (``_newton_x``); p: work array."""
    x0, step = _newton_x(a, half, t_top, tau, xx, p)
    return x0 + step


@njit(cache=True, error_model="numpy")
def _legendre_coefficients(coef, values):
    """The Legendre coefficients coef @ values of a panel's interpolant, as loops: at 12
    nodes a BLAS call and its temporary cost more than the sums."""
    nq = values.size
    out = np.empty(nq)
    for m in range(nq):
        acc = 0.0
        for k in range(nq):
            acc += coef[m, k] * values[k]
        out[m] = acc
    return out


@njit(cache=True, error_model="numpy")
def _series_at_nodes(a, x, lo, hi, out, p):
    """The Legendre series ``a`` (one per row) of a panel's interpolants at the Gauss nodes
    ``x`` of its part [lo, hi] (in its own coordinate), into ``out`` (rows as ``a``): the
    values of smooth integrands at the new nodes to the quadrature's own accuracy, without
    new evaluations; the Legendre values at each node are shared by all rows. p: work
    array."""
    nq = x.size
    for j in range(nq):
        xx = lo + (hi - lo) * 0.5 * (x[j] + 1.0)
        p[0], p[1] = 1.0, xx
        for m in range(1, nq - 1):
            p[m + 1] = _REC_A[m] * xx * p[m] - _REC_B[m] * p[m - 1]
        for k in range(a.shape[0]):
            total = 0.0
            for m in range(nq):
                total += a[k, m] * p[m]
            out[k, j] = total


@njit(cache=True, error_model="numpy")
def _template_point(t_s, guess, panel, m1_s, m2_over_d, sky, p):
    """(x, H_I, H_II, Psi, f_gw [Hz]) of the template at time t_s [s] inside a panel
    ``panel`` = (a1, a2, a3, half, t_top, phi_top): the Legendre series of its -dt/dr, -dPhi/dr
    and Omega, its half-width in r and its top's t [M1] and Phi; x = xx + s solved from
    ``guess`` (``_newton_x``). Omega and Phi are summed on the Legendre values at Newton's
    last iterate xx: Phi moves by -half (dPhi/dr) s to first order to x (the second order,
    ~s^2 < 1e-14 times dPhi/dx, is below 1e-10 rad), Omega's relative change ~1e-7 is
    left out. Saves the series' recurrence at x, a sixth of a plunge-window sample's cost."""
    a1, a2, a3, half, t_top, phi_top = panel
    xx, step = _newton_x(a1, half, t_top, t_s / m1_s, guess, p)
    om, g2, tail = a3[0], a2[0], a2[0] * (1.0 - xx)
    for m in range(1, a1.size):
        om += a3[m] * p[m]
        g2 += a2[m] * p[m]
        tail += a2[m] * (p[m - 1] - p[m + 1]) * _TAIL[m]
    e1, e2, doppler, f = envelope_node(t_s, om, m1_s, m2_over_d, sky)
    return xx + step, e1, e2, 2.0 * (phi_top + half * (tail - g2 * step)) + doppler, f


@njit(cache=True, error_model="numpy")
def _linear_guess(x_prev, t_prev, t_s, t_hi):
    """x at t_s [s], linear in t from (x_prev, t_prev) to the panel's end (x = -1 at t_hi)."""
    if t_hi > t_prev:
        return x_prev - (x_prev + 1.0) * (t_s - t_prev) / (t_hi - t_prev)
    return x_prev


@njit(cache=True, error_model="numpy")
def _noise_points(ip, t_lo, t_hi, last, het, panel, m1_s, m2_over_d, sky, noise_code,
                  t_obs_yr, p):
    """Re sum_p C_p G(T_p) over the heterodyne points T_p in [t_lo, t_hi) [s] of one panel
    ([t_lo, t_hi] for the template's ``last``), from point index ``ip`` on (``heterodyne``
    module); returns (sum, next index)."""
    t_pts, coef, first_direct = het
    total = 0.0
    x_prev, t_prev = 1.0, t_lo  # the panel starts at x = 1
    while ip < t_pts.size and (t_pts[ip] < t_hi or (last and t_pts[ip] <= t_hi)):
        if t_pts[ip] >= t_lo:
            x_prev, e1, e2, psi, f = _template_point(
                t_pts[ip], _linear_guess(x_prev, t_prev, t_pts[ip], t_hi), panel, m1_s,
                m2_over_d, sky, p)
            t_prev = t_pts[ip]
            g = complex(*cos_sin(psi))
            if ip < first_direct:  # interpolation points take the whitened G; samples the strain
                g /= math.sqrt(psd_value(observed_frequency(t_pts[ip], f, sky), noise_code,
                                         t_obs_yr))
            total += (coef[0, ip] * e1 * g + coef[1, ip] * e2 * g).real
        ip += 1
    return total, ip


@njit(cache=True, error_model="numpy")
def _window_samples(js, t_lo, t_hi, last, plunge, panel, m1_s, m2_over_d, sky, p, out):
    """The template's strain times c_j at the plunge window's samples t_j in [t_lo, t_hi) [s]
    of one panel ([t_lo, t_hi] for the template's ``last``), from sample ``js`` on, into
    ``out`` (2, n); returns the next sample index."""
    _, t0, dt, weight, _, _ = plunge
    x_prev, t_prev = 1.0, t_lo
    x1 = x2 = 0.0  # x of the two samples before x_prev
    n_here = 0  # samples solved in this panel: equally spaced in t, so after three of them
    # a quadratic through the last three starts Newton within ~(dx)^3 of the root
    while js < weight.size:
        t_s = t0 + js * dt
        if not (t_s < t_hi or (last and t_s <= t_hi)):
            break
        if t_s >= t_lo:
            guess = 3.0 * (x_prev - x1) + x2 if n_here >= 3 else _linear_guess(x_prev, t_prev,
                                                                                t_s, t_hi)
            x2, x1 = x1, x_prev
            x_prev, e1, e2, psi, _ = _template_point(t_s, guess, panel, m1_s, m2_over_d, sky, p)
            t_prev = t_s
            n_here += 1
            g = complex(*cos_sin(psi))
            out[0, js] = weight[js] * (e1 * g).real
            out[1, js] = weight[js] * (e2 * g).real
        js += 1
    return js


@njit(cache=True, error_model="numpy")
def _window_products(plunge, ch, n_filled):
    """(<chi d|chi h>, <chi h|chi h>) exactly, from the template's weighted samples ``ch``
    (the first n_filled of them nonzero) and the lag kernel K."""
    _, _, _, _, q, kern = plunge
    dh = hh = 0.0
    for j in range(n_filled):
        dh += ch[0, j] * q[0, j] + ch[1, j] * q[1, j]
        acc = 0.5 * kern[0] * (ch[0, j] * ch[0, j] + ch[1, j] * ch[1, j])
        for k in range(j + 1, n_filled):
            acc += kern[k - j] * (ch[0, j] * ch[0, k] + ch[1, j] * ch[1, k])
        hh += 2.0 * acc
    return dh, hh


@njit(cache=True, error_model="numpy")
def _panel_integrals(jmat, w, g1, om, g2, t_part, phi_part):
    """Fill g2 = g1 Omega and the cumulative integrals from the panel's top, t_part = J g1 and
    phi_part = J g2 (per unit half-width); returns the whole panel's (w . g1, w . g2). Loops,
    not ``@``: at 12 nodes the BLAS calls and their temporaries cost more than the sums. The
    products accumulate column by column (``jmat`` is stored transposed, J^T), so that the
    inner loop over nodes has no reduction and compiles to vector instructions, in the same
    order of additions as row-by-row dot products."""
    nq = w.size
    total1 = total2 = 0.0
    for j in range(nq):
        g2[j] = g1[j] * om[j]
        t_part[j] = phi_part[j] = 0.0
        total1 += w[j] * g1[j]
        total2 += w[j] * g2[j]
    for k in range(nq):
        for j in range(nq):
            t_part[j] += jmat[k, j] * g1[k]
            phi_part[j] += jmat[k, j] * g2[k]
    return total1, total2


# a refinement edge this close (relative to the neighbouring panel) to the template's top or
# end would make a sliver panel, which costs as many torque and node evaluations as a full one
_SLIVER = 1e-3


@njit(cache=True, error_model="numpy")
def _panel_bottom(bounds, ib, r_top, r_stop):
    """(r_bot, index of the next edge) of the panel from r_top: the first of ``bounds`` (from
    ``ib`` on) above r_stop, or r_stop; edges within ``_SLIVER`` of a panel width of r_top or
    of the edge below are skipped. The edges only refine the quadrature (kinks are the cuts in
    time), so the neighbour absorbs the sliver at the accuracy of its own nodes."""
    while ib < bounds.size and bounds[ib] > r_stop:
        below = bounds[ib + 1] if ib + 1 < bounds.size and bounds[ib + 1] > r_stop else r_stop
        above, under = r_top - bounds[ib], bounds[ib] - below
        if not (above < _SLIVER * under or under < _SLIVER * above):
            return bounds[ib], ib + 1
        ib += 1
    return r_stop, ib


@njit(cache=True, error_model="numpy")
def _fast_terms(theta, r_stop, layout, flux, quad, noise, data, het, plunge):
    """(<d|h>, <h|h>, <n|h>) by envelope integration over Gauss nodes in r of the template
    inspiral, and exactly over the plunge window; <n|h> = 0 for noise-free data (no
    heterodyne points).

    Bundles: ``layout`` = (cuts, t_w, taper, bounds): the template's t(r) and Phi(r) are
    quadratures of dt/dr = 1 / (dr/dt) on panels whose edges are ``bounds`` (decreasing radii,
    from the data's inspiral) clipped to (r_stop, r0); a panel that crosses one of ``cuts``
    (increasing times [s]: the end of the data, the edges of the Tukey taper over [0, t_w]
    and of the plunge window, and last T_obs) is split there, so that no integrand has a kink
    or jump inside a panel; the integrand carries the window squared, as the FFT reference
    does, times 1 - chi^2. ``flux`` = ``FluxModel.args``; ``quad`` = ``gauss_legendre`` with
    J transposed; ``noise`` = ``NoiseModel.kernel_args``; ``data`` =
    ``InjectionData.kernel_args``; ``het`` = (T_p [s], C_p, index of the first direct sample)
    of ``heterodyne.summary_coefficients``; ``plunge`` = ``InjectionData.plunge_args``: the
    template's strain at the window's samples enters the lag-kernel sums. Returns nans
    outside the template's regime.
    """
    cuts, t_w, taper, bounds = layout
    x, w, jmat, coef = quad
    noise_code, t_obs_yr = noise
    d_end = data[1]
    edges = plunge[0]
    m1_msun, q = math.exp(theta[0]), math.exp(theta[1] - theta[0])
    a, r0, phi0, d_gpc, amp, n_pl = theta[2], theta[3], theta[4], theta[5], theta[10], theta[11]
    sky = sky_frame(math.acos(theta[6]), theta[7], math.acos(theta[8]), theta[9])
    m1_s = m1_msun * MTSUN_SI
    m2_over_d = q * m1_s / (d_gpc * GPC_S)
    cx, pre = flux_at_spin(a, flux[0], flux[1], flux[2], flux[3], flux[4])
    nq = x.size
    g1, om, g2, third = np.empty(nq), np.empty(nq), np.empty(nq), np.empty(nq)
    t_nodes, phi_nodes = np.empty(nq), np.empty(nq)
    work, node_work = np.empty(nq + 1), np.empty((2, nq))
    a_parent, part_values = np.empty((3, nq)), np.empty((3, nq))
    samples = np.zeros((2, plunge[3].size))
    dh, hh, nh = 0.0, 0.0, 0.0
    t_top, phi_top, r_top = 0.0, phi0, r0
    ib = ip = js = 0
    t_start_s = 0.0
    while ib < bounds.size and bounds[ib] >= r0:
        ib += 1
    icut = 0
    # a parent panel [r_top_p, r_bot_p] between two bounds gets its 12 evaluations once; a cut
    # inside it ends a part there, and every part [x_lo, x_hi] of it (its own coordinate)
    # takes its node values from the parent's Legendre series: the torques and fluxes are
    # smooth across the cuts, only the window and the data's end are not
    parent = False
    while True:
        if not parent:
            r_bot_p, ib_next = _panel_bottom(bounds, ib, r_top, r_stop)
            if not _panel_nodes(r_top, r_bot_p, x, a, q, flux, cx, pre, amp, n_pl, g1, om,
                                third, node_work):
                return np.nan, np.nan, np.nan
            half_p, mid_p, t_top_p = 0.5 * (r_top - r_bot_p), 0.5 * (r_top + r_bot_p), t_top
            dt_whole = 0.0
            for j in range(nq):
                dt_whole += w[j] * g1[j]
            t_bot_p = t_top + half_p * dt_whole
            parent, whole, x_hi = True, True, 1.0
        split = t_bot_p > cuts[icut] / m1_s
        if split or not whole:
            if whole:  # the parent's first part: its own node values make the series
                for k, values in enumerate((g1, om, third)):
                    a_parent[k] = _legendre_coefficients(coef, values)
                whole = False
            x_lo = _time_to_x(a_parent[0], half_p, t_top_p, cuts[icut] / m1_s, 0.0, work) \
                if split else -1.0
            _series_at_nodes(a_parent, x, x_lo, x_hi, part_values, work)
            g1[:], om[:] = part_values[0], part_values[1]
            for j in range(nq):  # Omega^(1/3) from its series, made Omega's by a Halley step
                y = part_values[2, j]
                y3 = y * y * y
                third[j] = y * (y3 + 2.0 * om[j]) / (2.0 * y3 + om[j])
        else:
            x_lo = -1.0
        r_bot = mid_p + half_p * x_lo if split else r_bot_p  # exactly the parent's edge
        half = 0.5 * (r_top - r_bot)
        dt_panel, dphi_panel = _panel_integrals(jmat, w, g1, om, g2, t_nodes, phi_nodes)
        for j in range(nq):
            t_nodes[j] = t_top + half * t_nodes[j]
            phi_nodes[j] = phi_top + half * phi_nodes[j]
        for j in range(nq):
            t_s = t_nodes[j] * m1_s
            envelope_part = 1.0 - plunge_chi(t_s, edges) ** 2
            if envelope_part == 0.0:  # inside the window the exact sums take it all
                continue
            e1, e2, doppler, f = envelope_node(t_s, om[j], m1_s, m2_over_d, sky, third[j])
            wt = half * w[j] * g1[j] * m1_s * tukey_weight(t_s, t_w, taper) ** 2 * envelope_part
            # |H|^2 from its parts: abs() of a complex takes a hypot (a square root)
            power = e1.real * e1.real + e1.imag * e1.imag + e2.real * e2.real + e2.imag * e2.imag
            hh += wt * power / psd_value(f, noise_code, t_obs_yr)
            if t_s < d_end:
                d1, d2, psi_d, fd = data_node(t_s, data)
                dpsi = psi_d - 2.0 * phi_nodes[j] - doppler
                cross = (d1 * e1.conjugate() + d2 * e2.conjugate()) * complex(*cos_sin(dpsi))
                dh += wt * cross.real / psd_value(0.5 * (f + fd), noise_code, t_obs_yr)
        t_bot = cuts[icut] / m1_s if split else t_top + half * dt_panel
        last = icut == cuts.size - 1 if split else r_bot <= r_stop
        # the panel ends in s: exactly the cut where split (a point may sit on T_obs)
        t_end_s = cuts[icut] if split else t_bot * m1_s
        # most panels hold no point or sample: their Legendre series are not needed
        points = ip < het[0].size and (het[0][ip] < t_end_s or last)
        window = js < samples.shape[1] and (plunge[1] + js * plunge[2] < t_end_s or last)
        if points or window:
            panel = (_legendre_coefficients(coef, g1), _legendre_coefficients(coef, g2),
                     _legendre_coefficients(coef, om), half, t_top, phi_top)
            if points:
                part, ip = _noise_points(ip, t_start_s, t_end_s, last, het, panel, m1_s,
                                         m2_over_d, sky, noise_code, t_obs_yr, work)
                nh += part
            if window:
                js = _window_samples(js, t_start_s, t_end_s, last, plunge, panel, m1_s,
                                     m2_over_d, sky, work, samples)
        t_start_s = t_end_s
        if last:
            break
        if split:
            icut += 1
            x_hi = x_lo
        else:
            ib, parent = ib_next, False
        t_top, phi_top, r_top = t_bot, phi_top + half * dphi_panel, r_bot
    if js > 0:
        dh_w, hh_w = _window_products(plunge, samples, js)
        dh += dh_w
        hh += hh_w
    return dh, hh, nh


@njit(cache=True, error_model="numpy")
def _fast_lnl(theta, domain, dd, layout, flux, quad, noise, data, het, plunge, offset):
    """ln L at theta, or -inf outside the domain (``domain`` = (spin_lo, spin_hi,
    stop_offset)) or the torque regime; +inf (counted as a failure, then -inf) where the
    quadrature fails (|s - h|^2 < 0). For noisy data ``het`` holds the heterodyne summary and
    ``offset`` = -<n|s> - <n|n>/2; noise-free: no points, offset 0."""
    if not domain_ok(theta, domain[0], domain[1], domain[2]):
        return -np.inf
    dh, hh, nh = _fast_terms(theta, r_isco(theta[2]) + domain[2], layout, flux, quad, noise,
                             data, het, plunge)
    if not math.isfinite(dh):
        return -np.inf
    resid = dd - 2.0 * dh + hh
    if resid < -1e-6 * (dd + hh):
        return np.inf
    return -0.5 * resid + nh + offset


NO_NOISE = (np.zeros(0), np.zeros((2, 0), np.complex128), 0)


class FastLikelihood:
    """ln L(theta) = -<d - h|d - h> / 2 over ``PARAMETERS`` for data d = s + n: s an
    ``InjectionData`` (``_fast_terms``), n absent or a noise realisation given by its
    heterodyne summary ``noise_terms`` = (T_p, C_p, first direct sample, <n|n>, <n|s>, c), c
    the exact minus the heterodyned <n|h_ref> at the summary's reference (``heterodyne``), in
    one compiled call; -inf outside the domain, where the torque leaves the template's regime, or
    if the quadrature fails (|s - h|^2 < 0; counted in ``n_failed``)."""

    def __init__(self, data, flux, stop_offset, nq=12, noise_terms=None):
        self.data, self.flux, self.stop_offset = data, flux, float(stop_offset)
        if not 2 <= nq < _M.size:
            raise ValueError(f"nq = {nq}: the Legendre recurrences hold 2 to {_M.size - 1} nodes")
        x, w, jmat, coef = gauss_legendre(nq)
        self.quad = (x, w, np.ascontiguousarray(jmat.T), coef)  # J^T: ``_panel_integrals``
        if noise_terms is None:
            het, offset = NO_NOISE, 0.0
        else:
            t_p, c_p, first_direct, nn, ns, correction = noise_terms
            het = (np.ascontiguousarray(t_p, float), np.ascontiguousarray(c_p, np.complex128),
                   int(first_direct))
            offset = -float(ns) - 0.5 * float(nn) + float(correction)
        self.args = ((float(flux.spin_range[0]), float(flux.spin_range[1]), self.stop_offset),
                     float(data.dd), (data.cuts, float(data.t_w), float(data.taper), data.bounds),
                     flux.args, self.quad, data.noise.kernel_args, data.kernel_args, het,
                     data.plunge_args, offset)
        self.n_calls = self.n_failed = 0

    def terms(self, theta):
        """(<s|s>, <s|h>, <h|h>, <n|h>) at theta (nan where undefined)."""
        _, dd, layout, flux, quad, noise, data, het, plunge, _ = self.args
        theta = np.asarray(theta, float)
        dh, hh, nh = _fast_terms(theta, r_isco(theta[2]) + self.stop_offset, layout, flux, quad,
                                 noise, data, het, plunge)
        return dd, dh, hh, nh

    def __call__(self, theta):
        self.n_calls += 1
        value = _fast_lnl(np.asarray(theta, float), *self.args)
        if value == np.inf:
            self.n_failed += 1
            return -np.inf
        return value


def within_torque_regime(theta, flux, stop_offset, n_radii=256):
    """|Ldot_env| <= MAX_TORQUE_RATIO |Ldot_GW| from r_isco + stop_offset to r0 (sampled):
    the condition the fast ln L imposes at its quadrature nodes."""
    _, q, a, r0, *_, amp, n = physical(theta)
    r = np.linspace(r_isco(a) + stop_offset, r0, n_radii)
    env = TorqueModel.power_law(amp, n).ldot(a, r, q)
    gw = -q * flux.edot(np.full_like(r, a), r) * (r**1.5 + a)
    return bool(np.all(np.abs(env) <= MAX_TORQUE_RATIO * np.abs(gw)))


class ExactLikelihood:
    """The reference ln L = -<d - h|d - h> / 2 with the FFT inner product of full-rate series
    (``inner_product_fft``) on ``injection.time_grid``. The data are made in float64 from the
    stored inspiral (waveform.nc holds float32 strain); the noise realisation of
    ``noise_seed``, if given, is added to the residual's spectrum (``heterodyne``); the
    template's inspiral is integrated with the trajectory tolerances."""

    def __init__(self, case, inspiral, flux, traj_cfg, d_l_gpc, noise, dt_s, taper,
                 noise_seed=None):
        self.case, self.flux, self.noise = case, flux, noise
        self.dt_s, self.taper, self.tol = dt_s, taper, tolerances(traj_cfg)
        self.stop_offset = self.tol.get("stop_offset", 1e-3)
        self.t_obs_s = case["T_obs"] * YRSID_SI
        self.grid, h1, h2 = channels(case, inspiral, d_l_gpc, dt_s)
        self.data = np.array([h1, h2])
        self.noise_spectra = None
        if noise_seed is not None:
            from .heterodyne import NoiseRealisation

            self.noise_spectra = NoiseRealisation(noise_seed, noise, dt_s, taper,
                                                  self.grid.size).spectra()

    def template(self, theta):
        """(h_I, h_II) of the power-law template at theta on the data grid."""
        m1, q, a, r0, phi0, d, th_s, ph_s, th_k, ph_k, amp, n = physical(theta)
        ins = integrate_inspiral(m1, q, a, r0, phi0, self.t_obs_s, self.flux,
                                 TorqueModel.power_law(amp, n), **self.tol)
        case = dict(self.case, M1=m1, q=q, a=a, theta_S=th_s, phi_S=ph_s, theta_K=th_k,
                    phi_K=ph_k)
        _, h1, h2 = channels(case, ins.dense, d, self.dt_s)
        return np.array([h1, h2])

    def __call__(self, theta):
        if not (in_domain(theta, self.flux.spin_range, self.stop_offset)
                and within_torque_regime(theta, self.flux, self.stop_offset)):
            return -np.inf
        try:
            res = self.data - self.template(theta)
        except RuntimeError:  # the template's orbit does not shrink
            return -np.inf
        if self.noise_spectra is None:
            return -0.5 * inner_product_fft(res, None, self.dt_s, self.noise, self.taper)
        f, spec = channel_spectra(res, self.dt_s, self.taper)
        spec = [a + n for a, n in zip(spec, self.noise_spectra)]
        return -0.5 * spectral_product(f, spec, spec, self.noise.psd(f))


class CaseLikelihood:
    """Everything ln L needs for one configured case (built by ``case_likelihood``).

    ``fast``/``exact``: ln L of the case's data; ``theta_injection``: the injected binary
    with the (A, n) a power-law template is expected to recover; ``reference(theta)``: the
    fast ln L for data = the power-law template at theta (maximum 0 there: the Fisher matrix
    is its Hessian). ``exact`` is built on first use (it costs a full-rate waveform).
    ``noisy``: None (noise-free data) or the noise realisation's summary (``noise_seed``,
    ``t_points``, ``coefficients``, ``first_direct``, ``nn``, ``ns``, ``nh_correction``:
    ``heterodyne.noise_dataset``).
    """

    def __init__(self, case, inspiral, d_l_gpc, flux, traj_cfg, wf_cfg, expected, noisy=None):
        self.case, self.inspiral, self.flux = case, inspiral, flux
        self.traj_cfg, self.wf_cfg, self.d_l_gpc = dict(traj_cfg), dict(wf_cfg), float(d_l_gpc)
        self.stop_offset = self.traj_cfg.get("stop_offset", 1e-3)
        self.noise = noise_from_config(wf_cfg, case["T_obs"] * YRSID_SI)
        self.taper = float(wf_cfg.get("taper", 0.0))
        self.theta_injection = case_parameters(case, d_l_gpc, *expected)
        self.noisy = noisy
        terms = None if noisy is None else (noisy["t_points"], noisy["coefficients"],
                                            noisy["first_direct"], noisy["nn"], noisy["ns"],
                                            noisy["nh_correction"])
        self.fast = FastLikelihood(self._data(inspiral, case, d_l_gpc), flux, self.stop_offset,
                                   noise_terms=terms)
        self._exact = None

    def _data(self, inspiral, case, d_l_gpc):
        return InjectionData(case, inspiral, d_l_gpc, self.noise, self.wf_cfg["dt_s"],
                             self.taper, plunge_window_s=self.wf_cfg["plunge_window_s"],
                             plunge_ramp_s=self.wf_cfg["plunge_ramp_s"])

    @property
    def exact(self):
        if self._exact is None:
            seed = None if self.noisy is None else self.noisy["noise_seed"]
            self._exact = ExactLikelihood(self.case, self.inspiral, self.flux, self.traj_cfg,
                                          self.d_l_gpc, self.noise, self.wf_cfg["dt_s"],
                                          self.taper, noise_seed=seed)
        return self._exact

    def template_inspiral(self, theta):
        """The power-law template's inspiral at theta (its ``DenseInspiral``)."""
        m1, q, a, r0, phi0, *_, amp, n = physical(theta)
        return integrate_inspiral(m1, q, a, r0, phi0, self.case["T_obs"] * YRSID_SI,
                                  self.flux, TorqueModel.power_law(amp, n),
                                  **tolerances(self.traj_cfg)).dense

    def reference_signal(self, theta):
        """(case entry, inspiral) of the power-law template at theta."""
        from .parameters import case_at

        return case_at(self.case, theta), self.template_inspiral(theta)

    def reference(self, theta, signal=None):
        """FastLikelihood whose data are the power-law template at theta (its
        ``reference_signal``, computed here unless given)."""
        case, inspiral = self.reference_signal(theta) if signal is None else signal
        return FastLikelihood(self._data(inspiral, case, theta[5]), self.flux, self.stop_offset)


def case_likelihood(case, inspiral, d_l_gpc, flux, traj_cfg, wf_cfg, expected=(0.0, 0.0),
                    noisy=None):
    """The likelihood of a configured case: ``case`` (its config entry), ``inspiral`` (its
    injected ``DenseInspiral``: from ``results/{case}/injection/trajectory.nc`` in the
    workflow, or integrated), its calibrated D_L [Gpc], the flux model, the ``trajectory`` and
    ``waveform`` config sections, the expected power law (``torques.expected_power_law``) and
    the noise summary of noisy data (``CaseLikelihood``)."""
    return CaseLikelihood(case, inspiral, d_l_gpc, flux, traj_cfg, wf_cfg, expected, noisy)


def case_likelihood_from_files(case, trajectory, distance, flux_cfg, traj_cfg, wf_cfg,
                               expected=(0.0, 0.0), noise=None):
    """``case_likelihood`` from the workflow's files: the stored injected inspiral
    (``results/{case}/injection/trajectory.nc``), calibrated distance (``distance.nc``) and,
    for noisy data, the noise summary (``results/{case}/noise.nc``)."""
    import xarray as xr

    from .fluxes import flux_from_config
    from .heterodyne import read_noise
    from .trajectory import dense_from_dataset

    with xr.open_dataset(trajectory) as tr, xr.open_dataset(distance) as di:
        inspiral, d_l = dense_from_dataset(tr), float(di.attrs["D_L_Gpc"])
    noisy = read_noise(noise) if noise else None
    return case_likelihood(case, inspiral, d_l, flux_from_config(flux_cfg), traj_cfg, wf_cfg,
                           expected, noisy)

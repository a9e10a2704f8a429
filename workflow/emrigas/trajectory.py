r"""Adiabatic inspiral of a circular equatorial orbit under GW fluxes plus a disk torque.

Equations (``docs/physics.md`` section 4; t and r in units of M1, per unit M2):

    dr/dt       = (Ldot_GW + Ldot_env) / (dL/dr),   Ldot_GW = -q Edot(a, r) / Omega,
    dPhi_phi/dt = Omega(a, r).

Integrated with an adaptive explicit Runge-Kutta method of order 8 (Dormand & Prince's DOP853,
Hairer, Norsett & Wanner, *Solving ODEs I*, Sec. II.10) written in numba, with its 7th-order
dense output so that r and Phi_phi are returned on any caller-chosen time grid without
shortening the steps. The Butcher coefficients are read from scipy's table (no copy here).

The inspiral ends at T_obs or when r reaches r_stop = r_isco + stop_offset (dL/dr -> 0 at the
ISCO, where the adiabatic approximation ends; the paper ignores the plunge). The stopping time
is located by bisection on the dense output. Phi_phi reaches 1e5-1e6 rad; with the default
rtol = 1e-10 case 1's final phase moves by ~5e-6 rad when the tolerances shrink 100x
(``tests/test_trajectory.py`` checks <= 1e-3 rad for a 10x change).
"""

from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.integrate._ivp import dop853_coefficients as _dop

from .constants import MTSUN_SI, YRSID_SI
from .fluxes import edot_and_omega, flux_at_spin
from .orbits import dL_dr, r_isco
from .torques import ldot_env

_NS = _dop.N_STAGES  # 12 stages, 13th is the FSAL derivative
_A = np.ascontiguousarray(_dop.A)
_B = np.ascontiguousarray(_dop.B)
_C = np.ascontiguousarray(_dop.C)
_E3 = np.ascontiguousarray(_dop.E3)
_E5 = np.ascontiguousarray(_dop.E5)
_D = np.ascontiguousarray(_dop.D)

STATUS_T_OBS = 0  # reached the end of the observation
STATUS_ISCO = 1  # reached r_stop just outside the ISCO
STATUS_MAX_STEPS = 2


@njit(cache=True, error_model="numpy")
def torques_at(r, a, q, fk, xb, cx, r_max, pre, tk, tp, tb, tc):
    """(Ldot_GW, Ldot_env, Omega, Omega^(1/3)) per unit M2 at radius r [M1]; flux from
    ``flux_at_spin``."""
    edot, om, third = edot_and_omega(a, r, fk, xb, cx, r_max, pre)
    ldot_gw = -q * edot / om
    return ldot_gw, ldot_env(a, r, q, tk, tp, tb, tc), om, third


@njit(cache=True)
def rhs(r, a, q, fk, xb, cx, r_max, pre, tk, tp, tb, tc):
    """(dr/dt, dPhi_phi/dt) of the inspiral at radius r [M1] (the equations above)."""
    gw, env, om, _ = torques_at(r, a, q, fk, xb, cx, r_max, pre, tk, tp, tb, tc)
    return (gw + env) / dL_dr(a, r), om


@njit(cache=True)
def _dense(F, y_old, x, comp):
    """DOP853's 7th-order dense output of component ``comp`` at fraction x of a step."""
    y = 0.0
    for i in range(F.shape[0]):
        y += F[F.shape[0] - 1 - i, comp]
        y *= x if i % 2 == 0 else 1.0 - x
    return y + y_old[comp]


@njit(cache=True)
def _dense_coef(coef, x):
    """``_dense`` of one component from its stored coefficients (y_old, F_0..F_6): the same
    arithmetic, so a stored inspiral evaluates bit for bit as the integrator did."""
    y = 0.0
    n = coef.size - 1
    for i in range(n):
        y += coef[n - i]
        y *= x if i % 2 == 0 else 1.0 - x
    return y + coef[0]


@njit(cache=True)
def _dense_coef_slope(coef, x):
    """d/dx of ``_dense_coef`` (forward-mode through the same nested product)."""
    y, dy = 0.0, 0.0
    n = coef.size - 1
    for i in range(n):
        y += coef[n - i]
        if i % 2 == 0:
            y, dy = y * x, dy * x + y
        else:
            y, dy = y * (1.0 - x), dy * (1.0 - x) - y
    return dy


@njit(cache=True)
def _integrate(r0, phi0, t_max, r_stop, rtol, atol_r, atol_phi, max_steps, t_out,
               a, q, fk, ub, xb, pp, r_max, tk, tp, tb, tc):
    n_out = t_out.size
    r_out = np.full(n_out, np.nan)
    p_out = np.full(n_out, np.nan)
    K = np.zeros((16, 2))
    F = np.zeros((7, 2))
    y = np.array([r0, phi0])
    y_new = np.empty(2)
    ys = np.empty(2)
    atol = np.array([atol_r, atol_phi])
    t = 0.0
    cx, pre = flux_at_spin(a, fk, ub, xb, pp, r_max)
    K[0, 0], K[0, 1] = rhs(y[0], a, q, fk, xb, cx, r_max, pre, tk, tp, tb, tc)
    h = min(1e-3 * abs(r0 / K[0, 0]), 0.1 * t_max)
    if not (np.isfinite(h) and h > 0.0):  # undefined right-hand side at r0
        return (r_out, p_out, 0.0, r0, phi0, STATUS_MAX_STEPS, 0, np.empty(0), np.empty(0),
                np.empty((0, 2, 8)))
    j = 0
    while j < n_out and t_out[j] <= t:
        r_out[j], p_out[j] = y[0], y[1]
        j += 1
    status = STATUS_MAX_STEPS
    seg_t = np.empty(256)
    seg_h = np.empty(256)
    seg_c = np.empty((256, 2, 8))  # per step and component: y_old, F_0 .. F_6
    n_steps = 0
    n_tries = 0  # accepted plus rejected steps: bounds the loop even if every step fails
    t_end = t
    while n_steps < max_steps and n_tries < 4 * max_steps:
        n_tries += 1
        h = min(h, t_max - t)
        for s in range(1, _NS):
            ys[:] = y
            for m in range(s):
                ys += h * _A[s, m] * K[m]
            K[s, 0], K[s, 1] = rhs(ys[0], a, q, fk, xb, cx, r_max, pre, tk, tp, tb, tc)
        y_new[:] = y
        for m in range(_NS):
            y_new += h * _B[m] * K[m]
        K[_NS, 0], K[_NS, 1] = rhs(y_new[0], a, q, fk, xb, cx, r_max, pre, tk, tp, tb, tc)
        e5sq = 0.0
        e3sq = 0.0
        for comp in range(2):
            e5 = 0.0
            e3 = 0.0
            for m in range(_NS + 1):
                e5 += _E5[m] * K[m, comp]
                e3 += _E3[m] * K[m, comp]
            sc = atol[comp] + rtol * max(abs(y[comp]), abs(y_new[comp]))
            e5sq += (e5 / sc) ** 2
            e3sq += (e3 / sc) ** 2
        if e5sq == 0.0 and e3sq == 0.0:
            err = 0.0
        else:
            err = abs(h) * e5sq / np.sqrt((e5sq + 0.01 * e3sq) * 2.0)
        if not np.isfinite(err) or not np.isfinite(y_new[0]) or y_new[0] <= 0.0:
            h *= 0.25  # a stage fell inside the ISCO region where the RHS is undefined
            continue
        if err > 1.0:
            h *= max(0.2, 0.9 * err**-0.125)
            continue
        n_steps += 1
        t_new = t + h
        crossed = y_new[0] <= r_stop
        # every step keeps its dense output: the stored inspiral is evaluated from it
        for s in range(_NS + 1, 16):
            ys[:] = y
            for m in range(s):
                ys += h * _A[s, m] * K[m]
            K[s, 0], K[s, 1] = rhs(ys[0], a, q, fk, xb, cx, r_max, pre, tk, tp, tb, tc)
        for comp in range(2):
            dy = y_new[comp] - y[comp]
            F[0, comp] = dy
            F[1, comp] = h * K[0, comp] - dy
            F[2, comp] = 2.0 * dy - h * (K[_NS, comp] + K[0, comp])
            for p in range(4):
                acc = 0.0
                for m in range(16):
                    acc += _D[p, m] * K[m, comp]
                F[3 + p, comp] = h * acc
        if n_steps > seg_t.size:
            seg_t = np.concatenate((seg_t, np.empty(seg_t.size)))
            seg_h = np.concatenate((seg_h, np.empty(seg_h.size)))
            seg_c = np.concatenate((seg_c, np.empty(seg_c.shape)))
        seg_t[n_steps - 1], seg_h[n_steps - 1] = t, h
        for comp in range(2):
            seg_c[n_steps - 1, comp, 0] = y[comp]
            seg_c[n_steps - 1, comp, 1:] = F[:, comp]
        theta_end = 1.0
        if crossed:
            lo, hi = 0.0, 1.0
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                if _dense(F, y, mid, 0) > r_stop:
                    lo = mid
                else:
                    hi = mid
            theta_end = hi
        t_stop = t + theta_end * h
        while j < n_out and t_out[j] <= t_stop:
            x = (t_out[j] - t) / h
            r_out[j] = _dense(F, y, x, 0)
            p_out[j] = _dense(F, y, x, 1)
            j += 1
        if crossed:
            t_end = t_stop
            r_end = _dense(F, y, theta_end, 0)
            y[1] = _dense(F, y, theta_end, 1)
            y[0] = r_end
            status = STATUS_ISCO
            break
        t = t_new
        y[:] = y_new
        K[0, 0], K[0, 1] = K[_NS, 0], K[_NS, 1]
        t_end = t
        if t >= t_max:
            status = STATUS_T_OBS
            break
        h *= min(10.0, 0.9 * err**-0.125) if err > 0.0 else 10.0
    return (r_out, p_out, t_end, y[0], y[1], status, n_steps, seg_t[:n_steps].copy(),
            seg_h[:n_steps].copy(), seg_c[:n_steps].copy())


@njit(cache=True)
def _evaluate_dense(seg_t, seg_h, seg_c, t_end, t_out, slope):
    """r, Phi_phi (or with ``slope`` their time derivatives) at times t_out [M1] from stored
    steps; NaN after t_end (to round-off: t_end_s / m1_s can exceed t_end by an ulp). Step i
    serves (t_i, t_i + h_i], as in the integrator."""
    r = np.full(t_out.size, np.nan)
    p = np.full(t_out.size, np.nan)
    t_last = t_end * (1.0 + 4e-16)
    for j in range(t_out.size):
        t = t_out[j]
        if not (0.0 <= t <= t_last):
            continue
        i = max(np.searchsorted(seg_t, t, side="left") - 1, 0)
        x = (t - seg_t[i]) / seg_h[i]
        if slope:
            r[j] = _dense_coef_slope(seg_c[i, 0], x) / seg_h[i]
            p[j] = _dense_coef_slope(seg_c[i, 1], x) / seg_h[i]
        else:
            r[j] = _dense_coef(seg_c[i, 0], x)
            p[j] = _dense_coef(seg_c[i, 1], x)
    return r, p


@dataclass(frozen=True)
class DenseInspiral:
    """The integrator's steps with their 7th-order dense output: r(t) and Phi_phi(t) anywhere
    on [0, t_end] to the integrator's own accuracy (what the trajectory file stores).

    Times of the steps are in units of M1 (G M1 / c^3 = ``m1_msun`` MTSUN_SI seconds)."""

    m1_msun: float
    seg_t: np.ndarray  # step start times [M1]
    seg_h: np.ndarray  # step lengths [M1]
    seg_c: np.ndarray  # (step, component r | Phi_phi, 8): y_old, F_0 .. F_6
    t_end: float  # [M1]

    @property
    def m1_s(self):
        return self.m1_msun * MTSUN_SI

    @property
    def t_end_s(self):
        return self.t_end * self.m1_s

    def _times(self, t_s):
        return np.ascontiguousarray(np.atleast_1d(np.asarray(t_s, float)) / self.m1_s)

    def __call__(self, t_s):
        """(r [M1], Phi_phi [rad]) at times t_s [s]; NaN after t_end."""
        return _evaluate_dense(self.seg_t, self.seg_h, self.seg_c, self.t_end,
                               self._times(t_s), False)

    def end(self):
        """(r [M1], Phi_phi [rad]) where the integration stopped."""
        r, p = _evaluate_dense(self.seg_t, self.seg_h, self.seg_c, self.t_end,
                               np.array([self.t_end]), False)
        return float(r[0]), float(p[0])

    def rates(self, t_s):
        """(dr/dt [M1 per s], dPhi_phi/dt [rad/s]) at times t_s [s]."""
        dr, dp = _evaluate_dense(self.seg_t, self.seg_h, self.seg_c, self.t_end,
                                 self._times(t_s), True)
        return dr / self.m1_s, dp / self.m1_s


@dataclass(frozen=True)
class Inspiral:
    """An integrated inspiral. Times in s, radii in M1, phases in rad."""

    t_s: np.ndarray  # the requested output grid
    r: np.ndarray  # r(t) on t_s; NaN after t_end_s
    phi_phi: np.ndarray  # Phi_phi(t) on t_s; NaN after t_end_s
    t_end_s: float  # when the integration stopped
    r_end: float
    phi_end: float
    plunged: bool  # True if it stopped at r_stop (just outside the ISCO), not at T_obs
    r_stop: float
    n_steps: int
    dense: DenseInspiral = None


def integrate_inspiral(m1_msun, q, a, r0, phi0, t_obs_s, flux, torque, t_out_s=None,
                       rtol=1e-10, atol_r=1e-11, atol_phi=1e-7, stop_offset=1e-3,
                       max_steps=1_000_000):
    """Evolve r and Phi_phi from r0 until T_obs or r_isco + stop_offset.

    Parameters
    ----------
    m1_msun : float            primary mass [Msun] (only converts seconds <-> M1)
    q : float                  mass ratio M2/M1
    a : float                  spin a/M1 in [0, 1)
    r0, phi0 : float           initial radius [M1] and azimuthal phase [rad]
    t_obs_s : float            observation time [s]
    flux : fluxes.FluxModel    GW flux model
    torque : torques.TorqueModel
    t_out_s : array, optional  increasing output times [s] (default: none, endpoints only)
    rtol, atol_r, atol_phi     local error tolerances of the DOP853 controller
    stop_offset : float        stop at r = r_isco(a) + stop_offset [M1]

    Raises ValueError for a non-finite input and RuntimeError if the result is not finite.
    """
    inputs = dict(m1_msun=m1_msun, q=q, a=a, r0=r0, phi0=phi0, t_obs_s=t_obs_s, rtol=rtol,
                  atol_r=atol_r, atol_phi=atol_phi, stop_offset=stop_offset)
    bad = {k: v for k, v in inputs.items() if not np.isfinite(v)}
    if bad or not np.all(np.isfinite(torque.params[:2])):
        raise ValueError(f"non-finite inspiral input(s): {bad or {'torque': torque.label}}")
    if not (m1_msun > 0 and 0 < q < 1 and 0 <= a < 1 and t_obs_s > 0):
        raise ValueError(f"unphysical inspiral input: M1 = {m1_msun}, q = {q}, a = {a}, "
                         f"T_obs = {t_obs_s} s")
    m_s = m1_msun * MTSUN_SI
    t_out = np.zeros(0) if t_out_s is None else np.ascontiguousarray(t_out_s, float) / m_s
    r_stop = r_isco(a) + stop_offset
    if not r0 > r_stop:
        raise ValueError(f"r0 = {r0} must exceed r_isco + stop_offset = {r_stop}")
    try:
        (r_out, p_out, t_end, r_end, p_end, status, n_steps, seg_t, seg_h, seg_c) = _integrate(
            float(r0), float(phi0), float(t_obs_s) / m_s, r_stop, rtol, atol_r, atol_phi,
            max_steps, t_out, float(a), float(q), *flux.args, *torque.args)
    except ZeroDivisionError as err:  # dr/dt = 0: an outward torque balancing the GW flux
        raise RuntimeError(f"the orbit stops shrinking (torque {torque.label} balances the "
                           f"GW flux): {err}") from None
    if status == STATUS_MAX_STEPS:
        raise RuntimeError(f"inspiral not finished after {max_steps} steps (t = {t_end * m_s} s)")
    covered = t_out <= t_end
    if not (np.isfinite(t_end) and np.isfinite(r_end) and np.isfinite(p_end)
            and np.all(np.isfinite(r_out[covered])) and np.all(np.isfinite(p_out[covered]))
            and np.all(np.isfinite(seg_c))):
        raise RuntimeError(f"the inspiral produced non-finite values (t_end = {t_end * m_s} s, "
                           f"r_end = {r_end}, Phi_end = {p_end})")
    dense = DenseInspiral(float(m1_msun), seg_t, seg_h, seg_c, float(t_end))
    return Inspiral(t_out * m_s, r_out, p_out, t_end * m_s, r_end, p_end,
                    status == STATUS_ISCO, r_stop, n_steps, dense)


def inspiral_dataset(ins, case, flux, torque):
    """xarray Dataset of an inspiral: r [M1] and Phi_phi [rad] on the output grid t [s] for
    reading, and the integrator's steps with their dense-output coefficients, from which
    ``dense_from_dataset`` evaluates the inspiral anywhere as the integrator did."""
    import xarray as xr

    ok = np.isfinite(ins.r)
    d = ins.dense
    ds = xr.Dataset(
        {
            "r": ("t", ins.r[ok], {"units": "M1", "long_name": "Boyer-Lindquist radius r / M1"}),
            "Phi_phi": ("t", ins.phi_phi[ok], {"units": "rad", "long_name": "azimuthal phase"}),
            "step_t0": ("step", d.seg_t, {"units": "M1", "long_name":
                                          "start time of each integrator step, G M1 / c^3"}),
            "step_h": ("step", d.seg_h, {"units": "M1", "long_name": "length of each step"}),
            "dense_r": (("step", "coefficient"), d.seg_c[:, 0],
                        {"units": "M1", "long_name": "DOP853 dense output of r: y_old, F_0..F_6"}),
            "dense_Phi_phi": (("step", "coefficient"), d.seg_c[:, 1],
                              {"units": "rad", "long_name":
                               "DOP853 dense output of Phi_phi: y_old, F_0..F_6"}),
        },
        coords={"t": ("t", ins.t_s[ok], {"units": "s", "long_name": "time since r = r0"}),
                "step": ("step", np.arange(d.seg_t.size), {"units": "1"}),
                "coefficient": ("coefficient", np.arange(8), {"units": "1"})},
    )
    ds.attrs.update({k: v for k, v in case.items() if k != "torque"})
    ds.attrs.update({
        "units_of_inputs": "M1 [Msun], r0 [M1], angles [rad], Sigma0 [kg m^-2], T_obs [yr]",
        "torque_source": case["torque"]["source"],
        "torque_model": torque.label,
        "torque_config": case["torque"],
        "flux_model": flux.source,
        "t_end_s": ins.t_end_s,
        "t_end_M1": d.t_end,
        "m1_msun": d.m1_msun,
        "r_end": ins.r_end,
        "Phi_phi_end": ins.phi_end,
        "plunged": ins.plunged,
        "r_stop": ins.r_stop,
        "t_end_over_T_obs": ins.t_end_s / (case["T_obs"] * YRSID_SI),
        "n_steps": ins.n_steps,
        "dense_output": "r(t), Phi_phi(t) = trajectory.DenseInspiral: step i serves "
                        "(step_t0_i, step_t0_i + step_h_i] with x = (t - step_t0_i) / step_h_i",
    })
    return ds


def dense_from_dataset(ds):
    """The ``DenseInspiral`` stored in a trajectory Dataset (``inspiral_dataset``)."""
    coef = np.ascontiguousarray(np.stack([ds["dense_r"].values, ds["dense_Phi_phi"].values],
                                         axis=1))
    return DenseInspiral(float(ds.attrs["m1_msun"]), np.ascontiguousarray(ds["step_t0"].values),
                         np.ascontiguousarray(ds["step_h"].values), coef,
                         float(ds.attrs["t_end_M1"]))


def run_case(case, flux, torque, traj_cfg, output_dt_s=None, until_plunge=False):
    """Integrate a case config's inspiral on a uniform grid of cadence ``output_dt_s`` [s].

    The output grid spans [0, T_obs]. With ``until_plunge`` the integration goes on past T_obs
    (up to 10 T_obs) until the ISCO, so that ``t_end_s`` is the plunge time.
    """
    t_obs_s = case["T_obs"] * YRSID_SI
    dt = traj_cfg.get("output_dt_s", 3600.0) if output_dt_s is None else output_dt_s
    t_out = np.arange(0.0, t_obs_s + 0.5 * dt, dt)
    t_out = t_out[t_out <= t_obs_s]
    t_max = 10.0 * t_obs_s if until_plunge else t_obs_s
    return integrate_inspiral(case["M1"], case["q"], case["a"], case["r0"], case["Phi0"], t_max,
                              flux, torque, t_out_s=t_out, **tolerances(traj_cfg))


def tolerances(traj_cfg):
    """The integrator settings present in the ``trajectory`` config section."""
    return {k: traj_cfg[k] for k in ("rtol", "atol_r", "atol_phi", "stop_offset") if k in traj_cfg}


@njit(cache=True)
def _drdt_array(r, a, q, fk, ub, xb, pp, r_max, tk, tp, tb, tc):
    cx, pre = flux_at_spin(a, fk, ub, xb, pp, r_max)
    out = np.empty(r.size)
    for i in range(r.size):
        out[i] = rhs(r[i], a, q, fk, xb, cx, r_max, pre, tk, tp, tb, tc)[0]
    return out


def drdt(r, a, q, flux, torque):
    """dr/dt [1/1, M1 per M1] of the inspiral at radii r [M1] (the right-hand side above)."""
    return _drdt_array(np.ascontiguousarray(r, float), float(a), float(q), *flux.args,
                       *torque.args)

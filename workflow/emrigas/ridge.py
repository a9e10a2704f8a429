r"""The profile likelihood of the torque slope n along the template's degeneracy ridge: an
optimiser's check of the sampler's n posterior (docs/physics.md section 13).

Short signals fix the orbital frequency and its rate at the start far better than the masses
(case2_analytic: ln Omega0 to 4e-6, ln dOmega/dt to 2e-5, ln M1 to 4e-4), and the torque's
slope barely at all: along n the masses, spin, r0 and A move so that Omega0, dOmega/dt and the
torque's share of dr/dt stay put. In the sampler's coordinates (linear in theta) that ridge is
curved; in

    phi = theta with  r0   -> ln Omega0       Omega0 = Omega_phi(a, r0) / (G M1 / c^3)  [ln(rad/s)]
                      lnM2 -> ln dOmega/dt    at t = 0, q (dr/dt)_(q=1) dOmega/dr / (G M1/c^3)^2
                                                                                   [ln(rad/s^2)]
                      A    -> f_env           share of dr/dt due to the torque at r0         [1]

it is nearly straight, so an optimiser can follow it: ``profile_n`` fits the other eleven
coordinates at each n. Its values are an optimiser's, hence lower bounds of the true profile:
a profile that stays near its maximum far outside the sampler's n interval shows that interval
is not the likelihood's. (A Laplace marginal along the ridge is no use here: at fixed n the
cross-sections keep nearly flat directions, Hessian eigenvalues ~1e-6 of the largest.)
"""

import numpy as np
from scipy.optimize import minimize

from .constants import MTSUN_SI
from .orbits import dL_dr, omega_phi
from .parameters import INDEX
from .torques import TorqueModel, ldot_power_law
from .trajectory import drdt

N = INDEX["n"]
OTHERS = [i for i in range(12) if i != N]


def _domega_dr(a, r):
    """d Omega_phi / d r [1/M1^2] of Omega = 1 / (r^{3/2} + a)."""
    return -1.5 * np.sqrt(r) * omega_phi(a, r) ** 2


class RidgeCoordinates:
    """The map theta <-> phi of the module docstring for one flux model."""

    def __init__(self, flux):
        self.flux = flux

    def _rates(self, a, r, n):
        """(dr/dt of the GW flux, dr/dt per unit A of the power-law torque) per unit q [1]."""
        gw = drdt(np.array([r]), a, 1.0, self.flux, TorqueModel.power_law(0.0, n))[0]
        return gw, ldot_power_law(1.0, n, 1.0, r) / dL_dr(a, r)

    def phi(self, theta):
        """phi of theta (12-vectors in PARAMETERS order; f_env replaces A, and so on)."""
        th = np.array(theta, float)
        m1_s = np.exp(th[0]) * MTSUN_SI
        a, r0, amp, n = th[2], th[3], th[INDEX["A"]], th[N]
        gw, env = self._rates(a, r0, n)
        rate = np.exp(th[1] - th[0]) * (gw + amp * env)
        out = th.copy()
        out[3] = np.log(omega_phi(a, r0) / m1_s)
        out[1] = np.log(rate * _domega_dr(a, r0) / m1_s**2)
        out[INDEX["A"]] = amp * env / (gw + amp * env)
        return out

    def theta(self, phi):
        """theta of phi, or None where phi has no inspiral (r0^{3/2} <= 0, f_env >= 1, or
        dOmega/dt <= 0)."""
        th = np.array(phi, float)
        m1_s = np.exp(th[0]) * MTSUN_SI
        a, share, n = th[2], th[INDEX["A"]], th[N]
        r15 = 1.0 / (np.exp(th[3]) * m1_s) - a
        if not (r15 > 0 and share < 1):
            return None
        r0 = r15 ** (2.0 / 3.0)
        gw, env = self._rates(a, r0, n)
        amp = share * gw / ((1.0 - share) * env)
        per_q = (gw + amp * env) * _domega_dr(a, r0) / m1_s**2
        if not per_q > 0:
            return None
        th[3], th[INDEX["A"]] = r0, amp
        th[1] = th[1] - np.log(per_q) + th[0]
        return th


def _hessian(lnl, coords, phi0, scale, h):
    """-d^2 ln L / dy^2 at phi = phi0 + scale @ y, y = 0, over the eleven non-n coordinates
    (central differences of step h)."""

    def f(y):
        p = phi0.copy()
        p[OTHERS] += scale @ y
        return lnl(coords.theta(p))

    k = len(OTHERS)
    e = np.eye(k) * h
    hess = np.empty((k, k))
    for i in range(k):
        for j in range(i, k):
            hess[i, j] = hess[j, i] = -(f(e[i] + e[j]) - f(e[i] - e[j]) - f(e[j] - e[i])
                                        + f(-e[i] - e[j])) / (4 * h * h)
    return hess


def powell_fit(lnl, coords, phi0, scale, reference, max_evals=20000):
    """phi0 with its eleven non-n coordinates moved (phi = phi0 + scale @ y) to maximise ln L
    by Powell's method, twice (the second pass restarts its directions); ``reference`` is a
    ln L near the maximum (the cost is reference - ln L, so that ftol means what it says).
    Returns (phi, ln L)."""

    def cost(y):
        p = phi0.copy()
        p[OTHERS] += scale @ y
        t = coords.theta(p)
        v = lnl(t) if t is not None else -np.inf
        return reference - v if np.isfinite(v) else 1e30

    y = np.zeros(len(OTHERS))
    for tol in (1e-4, 1e-6):
        y = minimize(cost, y, method="Powell",
                     options={"xtol": tol, "ftol": 1e-10, "maxfev": max_evals}).x
    p = phi0.copy()
    p[OTHERS] += scale @ y
    return p, reference - cost(y)


def curvature_scale(lnl, coords, phi, scale, h=0.05):
    """``scale`` times the inverse square root of the Hessian of -ln L at phi in its units
    (|eigenvalues|, floored at 1e-6 of the largest): units in which the ridge's cross-section
    is round there. Where ln L is -inf within the difference steps (phi within h of the
    template's domain or the prior's edge), no Hessian: ``scale`` itself."""
    hess = _hessian(lnl, coords, phi, scale, h)
    if not np.all(np.isfinite(hess)):
        return scale
    eig, vec = np.linalg.eigh(hess)
    eig = np.maximum(np.abs(eig), 1e-6 * np.abs(eig).max())
    return scale @ vec / np.sqrt(eig)


def profile_n(lnl, coords, start, scale, n_range, step=0.5, drop=8.0, jump=3.0,
              max_evals=20000, h=0.05):
    """The profile of ln L over n, walking from ``start`` (theta, e.g. the best sample) in
    steps of ``step`` both ways within ``n_range`` (the last step ends on its end) until it
    falls ``drop`` below its maximum.
    ``scale`` (11 x 11) gives first units of the non-n phi coordinates (e.g. the Cholesky
    factor of their posterior covariance); the walk uses the units in which the Hessian at the
    start is the identity. Each step starts from the straight-line extrapolation of the last
    two points (the ridge is nearly straight in phi); a step after which the profile falls by
    more than ``jump`` is retried at half the length (three times at most): the fit more
    likely lost the ridge than the ridge ended. After the walk, points that dip below their
    neighbours' chord are fitted again from it (``mend_dips``).

    Returns a dict over the points, sorted in n: ``n``, ``profile`` (ln L), ``theta``
    (k x 12) and ``stops``: why each side ended ('range': at the end of n_range, 'drop': the
    profile fell by drop, 'lost': the fit lost the ridge; beyond it the profile is unknown)."""
    reference = lnl(start)
    p_best, top = powell_fit(lnl, coords, coords.phi(start), scale, reference, max_evals)
    scale = curvature_scale(lnl, coords, p_best, scale, h)
    p_best, top = powell_fit(lnl, coords, p_best, scale, reference, max_evals)
    points, stops = [(p_best, top)], {}
    for sign, side in ((1.0, "upper"), (-1.0, "lower")):
        prev, before = points[0], None
        while side not in stops:
            length = step
            end = n_range[1] if sign > 0 else n_range[0]
            if prev[0][N] == end:
                stops[side] = "range"
                break
            for _ in range(4):
                n = prev[0][N] + sign * length
                if (n - end) * sign > 0:  # the last step ends on the range's end
                    n = end
                guess = prev[0].copy()
                if before is not None:
                    guess += (prev[0] - before[0]) * (n - prev[0][N]) / (prev[0][N] - before[0][N])
                guess[N] = n
                if coords.theta(guess) is None or not np.isfinite(lnl(coords.theta(guess))):
                    guess = prev[0].copy()
                    guess[N] = n
                p, v = powell_fit(lnl, coords, guess, scale, reference, max_evals)
                if v > prev[1] - jump:
                    break
                length /= 2
            else:
                stops[side] = "lost"  # even an eighth of a step fell by more than jump
                break
            before, prev = prev, (p, v)
            points.append(prev)
            top = max(top, v)
            if v < top - drop:
                stops[side] = "drop"
    points.sort(key=lambda x: x[0][N])
    points = mend_dips(lnl, coords, points, scale, reference, max_evals)
    return {"n": np.array([p[N] for p, _ in points]),
            "profile": np.array([v for _, v in points]),
            "theta": np.array([coords.theta(p) for p, _ in points]), "stops": stops}


def mend_dips(lnl, coords, points, scale, reference, max_evals=20000, tol=0.1, passes=3):
    """The walk's points (phi, ln L), sorted in n, with each interior point that lies more
    than ``tol`` below the straight line between its neighbours' values fitted again
    (``powell_fit``) from the chord between the neighbours' maximisers in phi, taken at its
    n: the walk's own start at that n was an extrapolation, from which the fit can stop short
    of the ridge (case2_analytic's profile fell 0.9 at n = 4.1 between points 0.0 and 0.03
    below the maximum). The new fit replaces the point only where its ln L is higher: the
    profile is a maximum, so that only tightens its lower bound, and a real dip stays. Up to
    ``passes`` sweeps, since a mended point can show its neighbour's dip."""
    points = list(points)
    for _ in range(passes):
        mended = False
        for i in range(1, len(points) - 1):
            (p0, v0), (p, v), (p1, v1) = points[i - 1], points[i], points[i + 1]
            u = (p[N] - p0[N]) / (p1[N] - p0[N])
            if v >= (1 - u) * v0 + u * v1 - tol:
                continue
            guess = p0 + u * (p1 - p0)
            guess[N] = p[N]
            t = coords.theta(guess)
            if t is None or not np.isfinite(lnl(t)):
                continue
            q, w = powell_fit(lnl, coords, guess, scale, reference, max_evals)
            if w > v:
                points[i], mended = (q, w), True
        if not mended:
            break
    return points


def profile_verdict(n, profile, outside, q05, q95, within, fast_err):
    """The n-profile check's verdict on a posterior (docs/physics.md section 13).

    ``n``, ``profile``: the walk's points (``profile_n``); ``outside``: per point the sampling
    coordinates of the posterior's last box it lies beyond (``Box.missed``: {name: (value,
    lower, upper)}); ``q05``, ``q95``: the sampler's 90% interval of n; ``fast_err``: the
    largest |exact - fast| ln L at the walk's exact checks.

    A point is near the maximum if the profile there is within ``margin = within - 2
    fast_err`` of the profile's maximum: the fast ln L's error can move both ends of that
    difference, so a near point's exact ln L is within ``within`` of the exact value at the
    maximiser. No verdict (``checked`` False) if margin <= 0. Flagged if the near points
    reach a full 90% width beyond the sampler's interval (``beyond_interval``: a Gaussian
    posterior's profile is 12 below its maximum there), or if a near point lies outside the
    box (``box_cut``: the highest such point's n, drop below the maximum and coordinates):
    then the box cuts a ridge the likelihood allows, and the posterior is the box's."""
    n, profile = np.asarray(n, float), np.asarray(profile, float)
    margin = within - 2.0 * fast_err
    checked = bool(margin > 0)
    top = profile.max()
    near = profile >= top - (margin if checked else within)
    width = q95 - q05
    beyond = checked and bool(n[near].min() < q05 - width or n[near].max() > q95 + width)
    cut_points = [i for i in np.flatnonzero(near) if outside[i]]
    cut = None
    if checked and cut_points:
        i = max(cut_points, key=lambda k: profile[k])
        cut = {"n": float(n[i]), "drop": float(top - profile[i]), "outside": outside[i]}
    return {"margin": float(margin), "checked": checked, "near_lo": float(n[near].min()),
            "near_hi": float(n[near].max()), "beyond_interval": beyond, "box_cut": cut,
            "flagged": beyond or cut is not None}


def describe_cut(cut):
    """One line for a ``profile_verdict`` box cut, or 'none'."""
    if cut is None:
        return "none"
    where = ", ".join(f"{name} = {v:.4g} (box [{lo:.4g}, {hi:.4g}])"
                      for name, (v, lo, hi) in cut["outside"].items())
    return f"n = {cut['n']:.3f} ({cut['drop']:.3g} below the profile's maximum): {where}"

r"""Fisher matrices in a well-conditioned basis, and the maximum of a model's ln L.

**Fisher matrix** (``fisher_matrix``). F_ij = <d_i h|d_j h> of the power-law template at
theta, with the envelope inner product the fast ln L integrates (``docs/physics.md``
section 7): for h_alpha = Re[H_alpha e^{i Psi}],

    d_i h_alpha = Re[(d_i H_alpha + i H_alpha d_i Psi) e^{i Psi}],
    F_ij = sum_alpha int w(t) Re[A_i,alpha A_j,alpha^*] / S_n(f_gw(t)) dt,   A = d H + i H d Psi,

on Gauss-Legendre nodes in t with the taper squared in w. In the raw parameters F spans 16
decades (sigma of ln M1 ~ 1e-8, of phi_K ~ 0.1) and its small eigen-directions, the intrinsic
degeneracies, are differences of nearly equal large derivatives. So the derivatives are taken
along directions, by central differences of the template itself (each its own inspiral):

1. along each parameter, with the step that changes Psi by ``target_dpsi`` rad or |H| by 1%,
   giving a first F;
2. along the columns of B = D V Lambda^{-1/2} (eigen-decomposition of the correlation matrix
   D F D, D = diag F_ii^{-1/2}), so that the small combinations are differenced directly
   instead of cancelling; G = B^T F B is measured (= I if the first F was right),
   F = B^-T G B^-1, and B is refreshed until G = I within ``tol``. The covariance is
   B G^-1 B^T, never an inverse of the raw F;
3. the last G is measured again with half steps: ``step_convergence`` = max |G - G_half|.

**Best fit** (``best_fit``), robust in the degenerate directions and against cycle skipping:

1. *phase alignment*: least squares of the SNR-weighted difference between the template's and
   the data's orbital phase Phi_phi(t) over the intrinsic parameters (masses, spin, r0, Phi0
   and, for the torque model, A and n), in the whitened coordinates of the Fisher matrix at
   the start. A phase difference has no 2 pi ambiguity, so this finds the basin of the
   maximum even when the start is many cycles off (a vacuum template against a torqued
   inspiral). After the template's end its phase continues linearly.
2. *Gauss-Newton* on the full fast ln L over every free parameter, in the whitened
   coordinates of the Fisher matrix at the current point (where the Gauss-Newton Hessian is
   -I, so the step is the gradient, by central differences of ln L), with a backtracking
   line search; the Fisher matrix is recomputed after every accepted step. It stops when the
   largest gradient component is below ``gtol`` (ln L then within ~gtol^2 / 2 of the
   maximum).
"""

from dataclasses import dataclass, field

import numpy as np

from .constants import GPC_S, MTSUN_SI, YRSID_SI
from .inner_products import gauss_legendre, tukey_weight
from .injection import envelope_grid, panel_times
from .likelihood import within_torque_regime
from .noise import psd_value
from .parameters import PERIODIC, PARAMETERS, in_domain, physical


class FisherError(RuntimeError):
    """The Fisher matrix is not positive definite: some direction is not constrained."""


def whitening_basis(fisher, names=None, floor=None):
    """B with B^T F B = I, from the correlation matrix (scale-free eigen-decomposition).

    Without ``floor`` a direction without positive curvature raises FisherError naming its
    parameters. With ``floor`` (a trial basis, to be measured again) eigenvalues are taken
    as max(|lambda|, floor * lambda_max).
    """
    d = 1.0 / np.sqrt(np.abs(np.diag(fisher)))
    vals, vecs = np.linalg.eigh(fisher * d[:, None] * d[None, :])
    if floor is not None:
        vals = np.maximum(np.abs(vals), floor * np.max(np.abs(vals)))
    elif not (np.all(np.diag(fisher) > 0) and vals[0] > 0):
        raise FisherError(_bad_direction(vecs[:, 0], vals[0], names))
    return d[:, None] * vecs / np.sqrt(vals)


def _bad_direction(vec, val, names):
    order = np.argsort(-np.abs(vec))[:3]
    parts = ", ".join(f"{names[i] if names else i} ({vec[i]:+.2f})" for i in order)
    return (f"the Fisher matrix is not positive definite (eigenvalue {val:.3g} along "
            f"{parts}): give those parameters explicit prior bounds")


@dataclass
class Fisher:
    """A Fisher matrix over the parameters ``names`` (indices ``free`` into PARAMETERS)."""

    free: list
    names: list
    fisher: np.ndarray  # F in the parameters [1 / (units_i units_j)]
    basis: np.ndarray  # B: theta = theta0 + B z whitens ln L
    whitened: np.ndarray  # G = B^T F B as measured along B (I when converged)
    step_convergence: float  # max |G(steps) - G(half steps)|
    iterations: int
    diagnostics: dict = field(default_factory=dict)

    @property
    def covariance(self):
        return self.basis @ np.linalg.inv(self.whitened) @ self.basis.T

    @property
    def sigma(self):
        return np.sqrt(np.diag(self.covariance))

    @property
    def white_basis(self):
        """B' = B L^-T with G = L L^T: exactly B'^T F B' = I."""
        return self.basis @ np.linalg.inv(np.linalg.cholesky(self.whitened)).T

    @property
    def condition_number(self):
        """Condition number of F in the raw parameters (what inverting it would face)."""
        return float(np.linalg.cond(self.fisher))

    @property
    def correlation_condition_number(self):
        """Condition number of the correlation matrix: the degeneracy, scale-free."""
        d = 1.0 / np.sqrt(np.diag(self.fisher))
        return float(np.linalg.cond(self.fisher * d[:, None] * d[None, :]))


class TemplateEnvelope:
    """The power-law template's envelopes H_I, H_II and phase Psi = 2 Phi_phi + Phi_D on
    fixed time nodes, for derivatives by differences of whole templates."""

    def __init__(self, case_like, theta, n_sub=8, nq=16):
        self.case_like = case_like
        data = case_like.fast.data
        self.t_w, self.taper = data.t_w, data.taper
        self.noise = data.noise.kernel_args
        t_obs = case_like.case["T_obs"] * YRSID_SI
        dense = case_like.template_inspiral(theta)
        t_end = min(dense.t_end_s, t_obs)
        m1_s = np.exp(theta[0]) * MTSUN_SI
        edges = panel_times(t_end, m1_s, 0.25 * YRSID_SI, 100.0, 2.0)
        cuts = [c for c in data.cuts if c < t_end]
        edges = np.unique(np.concatenate([edges, cuts]))
        fine = np.unique(np.concatenate([np.linspace(lo, hi, n_sub + 1)
                                         for lo, hi in zip(edges[:-1], edges[1:])]))
        x, w, _, _ = gauss_legendre(nq)
        half = 0.5 * np.diff(fine)[:, None]
        self.t = (0.5 * (fine[1:] + fine[:-1])[:, None] + half * x).ravel()
        window = np.array([tukey_weight(t, self.t_w, self.taper) for t in self.t])
        self.w = (half * w).ravel() * window**2
        self.h1, self.h2, self.psi, self.f, self.ok = self(theta, dense)
        self.psd = np.array([psd_value(f, *self.noise) for f in self.f])

    def __call__(self, theta, dense=None):
        """(H_I, H_II, Psi, f_gw, valid) at the nodes for parameters theta; None outside the
        template's domain."""
        like = self.case_like
        if not (in_domain(theta, like.flux.spin_range, like.stop_offset)
                and within_torque_regime(theta, like.flux, like.stop_offset)):
            return None
        m1, q, a, r0, phi0, d, th_s, ph_s, th_k, ph_k, amp, n = physical(theta)
        dense = dense or like.template_inspiral(theta)
        r, phi = dense(self.t)
        ok = np.isfinite(r)
        rr = np.where(ok, r, r0)
        m1_s = m1 * MTSUN_SI
        ang = np.array([th_s, ph_s, th_k, ph_k])
        e1, e2, dop, f = envelope_grid(self.t, rr, float(a), m1_s, q * m1_s / (d * GPC_S), ang)
        return e1, e2, np.where(ok, 2.0 * phi, 0.0) + dop, f, ok

    def _central(self, theta, direction, eps):
        p, m = self(theta + eps * direction), self(theta - eps * direction)
        if p is None or m is None:
            raise FisherError(f"a step of the Fisher derivatives leaves the template's domain "
                              f"(theta = {theta.tolist()})")
        ok = p[4] & m[4] & self.ok
        return ((p[0] - m[0]) / (2 * eps), (p[1] - m[1]) / (2 * eps),
                (p[2] - m[2]) / (2 * eps), ok)

    def derivative(self, theta, direction, eps):
        """A_alpha = dH_alpha + i H_alpha dPsi along ``direction``: central differences with
        steps eps and eps / 2 combined by Richardson extrapolation (error O(eps^4); their
        O(eps^2) error dominates plain central differences), zero where a displaced
        template has ended."""
        c1, c2 = self._central(theta, direction, eps), self._central(theta, direction, eps / 2)
        ok = c1[3] & c2[3]
        dh1, dh2, dpsi = ((4.0 * y - x) / 3.0 for x, y in zip(c1[:3], c2[:3]))
        a1 = np.where(ok, dh1 + 1j * self.h1 * dpsi, 0.0)
        a2 = np.where(ok, dh2 + 1j * self.h2 * dpsi, 0.0)
        return a1, a2

    def change(self, theta, direction, eps):
        """Largest |Delta Psi| [rad] and |Delta H| / max |H| over the nodes for a step
        (infinite when the step leaves the template's domain)."""
        p = self(theta + eps * direction)
        if p is None:
            return np.inf, np.inf
        ok = p[4] & self.ok
        h0 = max(np.max(np.abs(self.h1)), np.max(np.abs(self.h2)))
        return (np.max(np.abs(p[2] - self.psi)[ok]),
                max(np.max(np.abs(p[0] - self.h1)[ok]), np.max(np.abs(p[1] - self.h2)[ok])) / h0)

    def gram(self, derivs):
        """G_kl = sum_alpha int w Re[A_k A_l^*] / S_n dt for a list of (A_I, A_II)."""
        a1 = np.array([d[0] for d in derivs])
        a2 = np.array([d[1] for d in derivs])
        wt = self.w / self.psd
        g = (a1 * wt) @ a1.conj().T + (a2 * wt) @ a2.conj().T
        return np.real(0.5 * (g + g.conj().T))


def _step_cap(theta, direction, limits, fraction=0.45):
    """Largest step along ``direction`` that stays within ``fraction`` of the distance to the
    parameter limits (e.g. cos theta_K = 0.9992 for case 3)."""
    cap = np.inf
    for i, name in enumerate(PARAMETERS):
        if name in limits and direction[i] != 0:
            lo, hi = limits[name]
            cap = min(cap, fraction * min(theta[i] - lo, hi - theta[i]) / abs(direction[i]))
    return cap


def _steps(env, theta, dirs, limits, target_dpsi, target_amp):
    """Per direction, the step that changes Psi by target_dpsi or H by target_amp."""
    eps = []
    for d in dirs:
        cap = _step_cap(theta, d, limits)
        trial = min(1e-9, 0.5 * cap)
        for _ in range(20):
            dpsi, damp = env.change(theta, d, trial)
            scale = max(dpsi / target_dpsi, damp / target_amp)
            if not np.isfinite(scale):  # out of the domain: much too far
                scale = 10.0
            elif scale <= 0:  # no visible change: much too short
                scale = 1e-2
            if 0.8 < scale < 1.25 or (trial >= cap and scale < 1):
                break
            trial = min(trial / min(max(scale, 1e-2), 1e2), cap)
        eps.append(trial)
    return np.array(eps)


def fisher_matrix(case_like, theta, free, limits=None, tol=1e-3, max_iter=4,
                  target_dpsi=1.0, target_amp=0.01):
    """The Fisher matrix of the power-law template at theta over parameter indices ``free``
    (module docstring); ``limits`` maps parameter names to hard (lower, upper) limits that
    displaced templates must respect. Raises FisherError if some direction has no positive
    curvature."""
    limits = limits or {}
    theta = np.asarray(theta, float)
    free = list(free)
    names = [PARAMETERS[i] for i in free]
    nd = len(free)
    embed = np.zeros((theta.size, nd))
    embed[free, np.arange(nd)] = 1.0
    env = TemplateEnvelope(case_like, theta)
    dirs = embed.T
    eps = _steps(env, theta, dirs, limits, target_dpsi, target_amp)
    fisher = env.gram([env.derivative(theta, d, e) for d, e in zip(dirs, eps)])
    for it in range(1, max_iter + 1):
        basis = whitening_basis(fisher, names, floor=1e-16)
        dirs = (embed @ basis).T
        eps = _steps(env, theta, dirs, limits, target_dpsi, target_amp)
        g = env.gram([env.derivative(theta, d, e) for d, e in zip(dirs, eps)])
        inv_b = np.linalg.inv(basis)
        fisher = inv_b.T @ g @ inv_b
        fisher = 0.5 * (fisher + fisher.T)
        if np.max(np.abs(g - np.eye(nd))) < tol:
            break
    vals, vecs = np.linalg.eigh(g)
    if vals[0] <= 0:
        vec = basis @ vecs[:, 0]
        raise FisherError(_bad_direction(vec / np.max(np.abs(vec)), vals[0], names))
    g_half = env.gram([env.derivative(theta, d, 0.5 * e) for d, e in zip(dirs, eps)])
    return Fisher(free, names, fisher, basis, g, float(np.max(np.abs(g_half - g))), it,
                  {"steps_along_basis": eps.tolist(), "n_nodes": int(env.t.size)})


def line_widths(like, theta, basis, drop=0.5, max_scale=1.0):
    """Per column b_k of ``basis`` (whitened directions), the steps s_k- and s_k+ at which
    ``like`` falls by ``drop`` below like(theta) along theta -+ s b_k (bisection; capped at
    ``max_scale``, the Fisher prediction for drop = 0.5 being 1). Along a near-degenerate
    direction the linear Fisher matrix is blind to the higher-order terms that confine the
    posterior; these widths are not."""
    l0 = like(theta)
    out = np.empty((basis.shape[1], 2))
    for k in range(basis.shape[1]):
        for j, sign in enumerate((-1.0, 1.0)):
            lo, hi = 0.0, max_scale
            if like(theta + sign * hi * basis[:, k]) >= l0 - drop:
                out[k, j] = hi
                continue
            for _ in range(30):
                mid = np.sqrt(lo * hi) if lo > 0 else 0.5 * hi
                if like(theta + sign * mid * basis[:, k]) >= l0 - drop:
                    lo = mid
                else:
                    hi = mid
                if hi - lo < 0.02 * hi:
                    break
            out[k, j] = 0.5 * (lo + hi)
    return out


# --- best fit --------------------------------------------------------------------------------

INTRINSIC = ("lnM1", "lnM2", "a", "r0", "Phi0", "A", "n")


@dataclass
class FitResult:
    theta: np.ndarray
    lnl: float
    trace: list  # (stage, iteration, ln L) per accepted step


def _within(theta, limits):
    """theta inside the non-periodic ``limits`` (name -> (lo, hi)); azimuths wrap."""
    return all(lo <= theta[PARAMETERS.index(name)] <= hi
               for name, (lo, hi) in (limits or {}).items() if name not in PERIODIC)


CONTINUATION_LNL = -1.0  # noise-free ln L above which phase alignment skips continuation


def phase_alignment(case_like, theta_start, free, fisher, limits, n_nodes=4096, windows=True,
                    log=None):
    """Stage 1 of ``best_fit``: theta whose GW phase 2 Phi_phi(t) matches the data's in the
    SNR-weighted least-squares sense, varying the intrinsic parameters among ``free``, over
    growing windows of the signal (continuation in time). Of the start and each window's
    solution, the one with the highest ln L inside ``limits`` is returned: a template family
    that cannot follow the whole signal (a power law against a stochastic torque) may be
    pulled out of its regime by the last window. For noise-free data whose whole-signal
    solution already has ln L >= ``CONTINUATION_LNL`` the windows are skipped (in the
    workflow's fits they never did better), and with ``windows`` False they are never run
    (they cost 7-13 times the whole-signal solution's ln L evaluations; the coverage test's
    slices run them only where a fit without them falls off the ridge:
    ``slices.case_fit_at``)."""
    from scipy.optimize import least_squares

    from .orbits import omega_phi

    data = case_like.fast.data
    intr = [i for i in free if PARAMETERS[i] in INTRINSIC]
    pos = [free.index(i) for i in intr]
    # whitening of the intrinsic block (conditional on the extrinsic parameters)
    sub = fisher.fisher[np.ix_(pos, pos)]
    basis = whitening_basis(sub, [PARAMETERS[i] for i in intr])
    j = np.arange(1, n_nodes + 1) / n_nodes
    t = data.t_end_s * (1.0 - (1.0 - j) ** 2) * (1.0 - 1e-9)
    _, phi_d = case_like.inspiral(t)
    env = np.interp(t, data.grid, np.abs(data.env1) ** 2 + np.abs(data.env2) ** 2)
    f_gw = np.interp(t, data.grid, data.f_gw)
    code, t_yr = data.noise.kernel_args
    dt = np.gradient(t)
    weight = np.sqrt(env / np.array([psd_value(f, code, t_yr) for f in f_gw]) * dt) * 2.0

    def residual(z):
        theta = theta_start.copy()
        theta[intr] += basis @ z
        try:
            dense = case_like.template_inspiral(theta)
        except (RuntimeError, ValueError):
            return np.full(t.size, 1e3)
        r_h, phi_h = dense(t)
        gone = ~np.isfinite(phi_h)
        if gone.any():  # continue the phase linearly after the template's end
            r_end, p_end = dense.end()
            om = omega_phi(theta[2], r_end) / (np.exp(theta[0]) * MTSUN_SI)
            phi_h[gone] = p_end + om * (t[gone] - dense.t_end_s)
        return weight * (phi_h - phi_d)

    def jacobian(z, step=0.05):  # fixed steps in z: the phase is smooth on that scale
        cols = [(residual(z + step * e) - residual(z - step * e)) / (2 * step)
                for e in np.eye(z.size)]
        return np.array(cols).T

    def solve(z0, fraction):
        weight[:] = np.where(t <= fraction * t[-1], full, 0.0)
        res = least_squares(residual, z0, jac=jacobian, method="lm", x_scale="jac",
                            max_nfev=400, xtol=1e-12, ftol=1e-12)
        theta = theta_start.copy()
        theta[intr] += basis @ res.x
        lnl = float(case_like.fast(theta)) if _within(theta, limits) else -np.inf
        if log:
            log(f"phase alignment over {fraction:.0%} of the signal: chi2 {2 * res.cost:.4g} "
                f"after {res.nfev} evaluations; ln L {lnl:.6g}")
        return res.x, lnl, theta

    # the whole signal at once, and by continuation in time (the phase difference grows along
    # the signal, so the early part is aligned first and each longer window starts from the
    # previous solution): either may fail where the other succeeds
    full = weight.copy()
    best = (float(case_like.fast(theta_start)), theta_start)
    _, lnl, theta = solve(np.zeros(len(intr)), 1.0)
    best = max(best, (lnl, theta), key=lambda c: c[0])
    if not windows:
        return best[1]
    if case_like.noisy is None and best[0] >= CONTINUATION_LNL:
        # noise-free ln L <= 0: the whole-signal solution is within one unit of the maximum,
        # in its basin (a cycle skip costs ~ SNR^2), and Gauss-Newton finishes from there
        if log:
            log(f"ln L {best[0]:.6g} >= {CONTINUATION_LNL} of noise-free data: no continuation")
        return best[1]
    z = np.zeros(len(intr))
    for fraction in (0.1, 0.25, 0.5, 1.0):
        z, lnl, theta = solve(z, fraction)
        best = max(best, (lnl, theta), key=lambda c: c[0])
    return best[1]


def _gradient(like, theta, basis, step=0.2):
    """Central differences of ``like`` along the columns of ``basis``; one-sided where one
    side leaves the domain (-inf), zero where both do."""
    g = np.empty(basis.shape[1])
    l0 = like(theta)
    for k in range(basis.shape[1]):
        up, down = like(theta + step * basis[:, k]), like(theta - step * basis[:, k])
        if np.isfinite(up) and np.isfinite(down):
            g[k] = (up - down) / (2 * step)
        elif np.isfinite(up) or np.isfinite(down):
            g[k] = (up - l0) / step if np.isfinite(up) else (l0 - down) / step
        else:
            g[k] = 0.0
    return g


def best_fit(case_like, theta_start, free, limits, gtol=0.01, max_iter=25, align=True,
             windows=True, log=None):
    """The maximum of ``case_like.fast`` over the parameter indices ``free`` (the others stay
    at theta_start), by phase alignment then Gauss-Newton in whitened coordinates (module
    docstring). Along a direction whose ln L is far from quadratic (the line widths s_k of
    ``line_widths`` are << 1) the gradient is taken with a step 0.1 s_k and the step is
    g_k s_k^2, at most s_k, so that the iteration is a Newton step with the curvature seen at
    the posterior's scale; each iteration keeps the better of that step and the plain
    Gauss-Newton one. ``windows``: as ``phase_alignment``. Returns (FitResult, Fisher at the
    maximum, line widths there)."""
    like = case_like.fast
    theta = np.asarray(theta_start, float).copy()
    nd = len(free)
    embed = np.zeros((theta.size, nd))
    embed[free, np.arange(nd)] = 1.0
    lnl = float(like(theta))
    trace = [("start", 0, lnl)]
    fisher = fisher_matrix(case_like, theta, free, limits)
    if align:
        aligned = phase_alignment(case_like, theta, free, fisher, limits, windows=windows,
                                  log=log)
        if like(aligned) > lnl:
            theta, lnl = aligned, float(like(aligned))
            trace.append(("phase", 1, lnl))
            fisher = fisher_matrix(case_like, theta, free, limits)
    for it in range(1, max_iter + 1):
        basis = embed @ fisher.white_basis
        widths = line_widths(like, theta, basis).min(axis=1)
        grad = np.array([_gradient(like, theta, basis[:, [k]], 0.1 * widths[k])[0]
                         for k in range(nd)])
        scale = np.max(np.abs(grad) * widths)
        if log:
            log(f"Gauss-Newton {it}: ln L {lnl:.6f}, max |grad_z s| {scale:.3g}")
        if scale < gtol:
            break
        # the Gauss-Newton step of the Fisher matrix (exact for a quadratic ln L), and one
        # that trusts each direction only as far as its line width: keep the better
        best = (lnl, None)
        for dz in (grad, np.clip(grad * widths**2, -widths, widths)):
            step = 1.0
            while step > 1e-3:
                trial = theta + basis @ (step * dz)
                l_trial = float(like(trial)) if _within(trial, limits) else -np.inf
                if l_trial > best[0]:
                    best = (l_trial, trial)
                    break
                step *= 0.5
        if best[1] is None:
            break
        lnl, theta = best
        trace.append(("gauss-newton", it, lnl))
        fisher = fisher_matrix(case_like, theta, free, limits)
    # quasi-Newton polish in the coordinates scaled to the line widths, where every direction
    # moves ln L by O(1): BFGS learns the curvature along a curved valley that repeated
    # Gauss-Newton steps cross only slowly
    from scipy.optimize import minimize

    white = embed @ fisher.white_basis
    scaled = white * np.maximum(line_widths(like, theta, white).min(axis=1), 1e-3)

    def objective(z):
        trial = theta + scaled @ z
        return -float(like(trial)) if _within(trial, limits) else np.inf

    res = minimize(objective, np.zeros(nd), method="BFGS",
                   options={"eps": 1e-4, "gtol": 1e-5, "maxiter": 2000})
    if np.isfinite(res.fun) and -res.fun > lnl:
        theta, lnl = theta + scaled @ res.x, float(-res.fun)
        trace.append(("bfgs", int(res.nit), lnl))
        fisher = fisher_matrix(case_like, theta, free, limits)
    widths = line_widths(like, theta, embed @ fisher.white_basis)
    return FitResult(theta, lnl, trace), fisher, widths


def contour_points(like, theta0, basis, n, radius=3.0, seed=0):
    """n points theta0 + s_k B u_k inside the ``radius``-sigma likelihood region: u_k
    isotropic unit vectors, rho_k uniform in [0, radius], and s_k where ``like`` has fallen by
    rho_k^2 / 2 from like(theta0) along B u_k (bisection). Unlike an ellipse of a covariance,
    these stay inside the region whatever the order of the likelihood's fall-off (quartic
    along near-degenerate directions)."""
    rng = np.random.default_rng(seed)
    l0 = like(theta0)
    out = []
    for _ in range(n):
        u = rng.standard_normal(basis.shape[1])
        u /= np.linalg.norm(u)
        target = 0.5 * rng.uniform(0.0, radius) ** 2
        d = basis @ u
        lo, hi = 0.0, 1.0
        while like(theta0 + hi * d) > l0 - target and hi < 1e3:
            lo, hi = hi, 2.0 * hi
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if like(theta0 + mid * d) > l0 - target else (lo, mid)
        out.append(theta0 + 0.5 * (lo + hi) * d)
    return np.array(out)


MODELS = ("torque", "vacuum")


@dataclass
class ModelFit:
    """A model's maximum of ln L and what the prior boxes are built from."""

    model: str
    free: list
    theta: np.ndarray  # 12-vector; parameters not in ``free`` hold their start values
    lnl: float
    fisher: Fisher
    widths: np.ndarray  # (direction, side): ``line_widths`` along fisher.white_basis
    starts: list  # (label, theta_start, ln L there, ln L reached)
    trace: list

    @property
    def box_covariance(self):
        """B diag(s^2) B^T: the Fisher covariance with each whitened direction rescaled to
        its line width s (the mean of the two sides)."""
        b = self.fisher.white_basis
        return (b * self.widths.mean(axis=1) ** 2) @ b.T

    @property
    def box_sigma(self):
        """Per free parameter, the width the prior box is measured in."""
        return np.sqrt(np.diag(self.box_covariance))


def fit_model(case_like, model, starts, exclude=(), limits=None, align=True, windows=True,
              log=None):
    """The maximum of the torque model (power-law template, 12 parameters) or the vacuum
    model (A = n = 0) for a case: ``best_fit`` from each (label, theta) of ``starts``, the
    highest kept. Parameters in ``exclude`` (those with explicit prior bounds) stay at their
    start values and take no part in the Fisher matrix. ``align``: begin with the phase
    alignment (starts far from the maximum); ``windows``: its continuation in time
    (``phase_alignment``)."""
    n_all = len(PARAMETERS)
    fixed = {PARAMETERS.index("A"), PARAMETERS.index("n")} if model == "vacuum" else set()
    fixed |= {PARAMETERS.index(p) for p in exclude}
    free = [i for i in range(n_all) if i not in fixed]
    best, summary = None, []
    for label, theta0 in starts:
        theta0 = np.asarray(theta0, float).copy()
        if model == "vacuum":
            theta0[[PARAMETERS.index("A"), PARAMETERS.index("n")]] = 0.0
        l0 = float(case_like.fast(theta0))
        try:
            result, fisher, widths = best_fit(case_like, theta0, free, limits, align=align,
                                              windows=windows, log=log)
        except FisherError as err:  # another start may still succeed
            if log:
                log(f"{model} model from {label}: failed ({err})")
            summary.append((label, theta0, l0, -np.inf))
            continue
        summary.append((label, theta0, l0, result.lnl))
        if log:
            log(f"{model} model from {label}: ln L {l0:.4f} -> {result.lnl:.6f}")
        if best is None or result.lnl > best[0].lnl:
            best = (result, fisher, widths)
    if best is None:
        raise FisherError(f"the {model} model's fit failed from every start: "
                          + ", ".join(label for label, _ in starts))
    result, fisher, widths = best
    return ModelFit(model, free, result.theta, result.lnl, fisher, widths, summary,
                    result.trace)


def fit_dataset(fit, lnl_exact, terms, attrs):
    """``results/{case}/fit_{model}.nc``: the best fit, its ln L (fast and exact FFT), the
    residual SNR and fitting factor, the Fisher matrix in the parameters and in its
    whitened basis with condition numbers, and the box widths. ``terms`` =
    ``FastLikelihood.terms`` at the best fit; the residual SNR and fitting factor are those of
    the injected signal s (noise-free: sqrt(-2 ln L_exact); noisy: |s - h| from the terms)."""
    import xarray as xr

    from .parameters import UNITS

    names = [PARAMETERS[i] for i in fit.free]
    fi = fit.fisher
    dd, dh, hh, nh = terms
    resid_sq = -2.0 * lnl_exact if nh == 0.0 else dd - 2.0 * dh + hh
    pu = {"units": "see parameter_units"}
    ds = xr.Dataset(
        {"theta_best": ("parameter_all", fit.theta, dict(pu, long_name=
                        "maximum of the model's ln L (fixed parameters at their start)")),
         "theta_start": (("start", "parameter_all"), np.array([s[1] for s in fit.starts]), pu),
         "lnL_start": ("start", [s[2] for s in fit.starts], {"units": "1"}),
         "lnL_reached": ("start", [s[3] for s in fit.starts], {"units": "1"}),
         "fisher": (("parameter", "parameter_2"), fi.fisher,
                    {"units": "1/(units_i units_j)", "long_name": "Fisher matrix <d_i h|d_j h>"}),
         "whitening_basis": (("parameter", "direction"), fi.white_basis,
                             dict(pu, long_name="B: theta = theta_best + B z, B^T F B = I")),
         "whitened_fisher": (("direction", "direction_2"), fi.whitened,
                             {"units": "1", "long_name": "G measured along the basis it was "
                                                         "refined in (I when converged)"}),
         "covariance": (("parameter", "parameter_2"), fi.covariance,
                        {"units": "units_i units_j", "long_name": "inverse Fisher matrix"}),
         "sigma": ("parameter", fi.sigma, dict(pu, long_name="Fisher 1-sigma (marginal)")),
         "line_width": (("direction", "side"), fit.widths,
                        {"units": "1", "long_name": "step along each whitened direction where "
                                                    "ln L falls by 0.5 (Fisher: 1)"}),
         "box_sigma": ("parameter", fit.box_sigma, dict(pu, long_name=
                       "width the prior box is measured in: B diag(s^2) B^T")),
         "parameter_units": ("parameter_all", list(UNITS), {"units": "1"})},
        coords={"parameter_all": ("parameter_all", list(PARAMETERS), {"units": "1"}),
                "parameter": ("parameter", names, {"units": "1"}),
                "parameter_2": ("parameter_2", names, {"units": "1"}),
                "direction": ("direction", np.arange(len(names)), {"units": "1"}),
                "direction_2": ("direction_2", np.arange(len(names)), {"units": "1"}),
                "side": ("side", ["minus", "plus"], {"units": "1"}),
                "start": ("start", [s[0] for s in fit.starts], {"units": "1"})},
        attrs=attrs)
    ds.attrs.update({
        "model": fit.model, "lnL_best_fast": fit.lnl, "lnL_best_exact": float(lnl_exact),
        "snr_residual": float(np.sqrt(max(resid_sq, 0.0))),
        "snr_data": float(np.sqrt(dd)), "fitting_factor": float(dh / np.sqrt(dd * hh)),
        "condition_number": fi.condition_number,
        "correlation_condition_number": fi.correlation_condition_number,
        "whitened_condition_number": float(np.linalg.cond(fi.whitened)),
        "step_convergence": fi.step_convergence, "fisher_iterations": fi.iterations,
        "optimizer": "phase alignment (Levenberg-Marquardt on the SNR-weighted GW phase "
                     "difference) then Gauss-Newton in Fisher-whitened coordinates with "
                     "per-direction trust regions (emrigas.fisher.best_fit)",
        "trace": [list(t) for t in fit.trace],
        "fixed_parameters": [p for p in PARAMETERS if PARAMETERS.index(p) not in fit.free]})
    return ds

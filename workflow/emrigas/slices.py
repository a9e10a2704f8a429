r"""The torque model's posterior in slices of fixed n (``docs/physics.md`` section 14).

Over a short signal the masses, spin, r0 and A follow n along a ridge that a linear box cannot
follow: on case2_analytic the fits at n and n +- 1/2 lie hundreds of their conditional widths
off each other's straight line (at n < 1, thousands), so a 12-parameter sampler in a box
about one best fit explores a piece of the ridge only. At fixed n the ridge is cut across and
each cut is a far less curved posterior in the other eleven parameters theta' (its sky and
orientation angles can still have heavy tails: ``docs/physics.md`` section 14). With
a prior uniform in theta over its support S (the reference prior of A and n, the physical
limits, or the coverage test's box), the posterior density is L on S, so

    p(n | d)  is proportional to  I(n) = int_{S at n} L(n, theta') dtheta',

and the 12-parameter evidence is int I(n) dn. ``sample_slices`` computes I at nodes n_k: at each
a fit with n held (``case_fit_at``, started from the fit at the neighbouring node: the
ridge moves continuously), a box from that fit's Fisher matrix, and the workflow's whole
sampling procedure in it (``sampling.sample_with_edge_test``): ln I(n_k) is its ln Z plus the
box's ln volume, with its nested-sampling error. ``combine`` then gives, with I taken linear
between nodes (the trapezoid rule, ``sampling.marginal_on_grid``),

* ln int L dtheta and its error,
* the n marginal as a continuous CDF (``cdf_on_grid``), and
* the other parameters' marginals as the mixture of the slices' posteriors with the
  trapezoid weights w_k (I(n_k) times the node's share of the n axis): the trapezoid rule for
  int p(theta' | n) p(n | d) dn. A marginal that moves by more than its width between nodes is
  then resolved only to the mass of a node. Given a random generator, ``combine`` moves each
  sample of node k to an n drawn from the node's hat function (the trapezoid rule's share of
  n about n_k) and along the ridge by the change of the fits (a cubic spline through them):
  the samples' n marginal is then exactly the trapezoid rule's continuous one, and the other
  marginals are continuous too, to the accuracy of a conditional posterior that moves rigidly
  with the fit between neighbouring nodes.
"""

import logging
import os
from dataclasses import dataclass, replace

import numpy as np
from scipy.interpolate import CubicSpline

from .likelihood import FastLikelihood
from .parameters import INDEX, PARAMETERS
from .rslice import in_support, support_args
from .sampling import (initial_box, marginal_on_grid, pilot_box, sample_with_edge_test,
                       scaled_basis, trapezoid_weights, weights_of)

N = INDEX["n"]
# Test points per share of a box inside the support (``can_start``).
SHARE_DRAWS = 20000
# ln L below the nearest node's fit at which a slice fit made without the phase alignment's
# windows is made again with them (``case_fit_at``): about 6 times the largest change of the
# profile ln L between neighbouring fits (per unit of n) measured on coverage injections 1 and 3.
REFIT_DROP = 1000.0
# ln L below a slice's fit outside the prior's support within which the support's highest
# point found (``fit_in_support``) takes the fit's place as its box's centre: coverage
# injection 4's fits at n = 4.49-5.13 lay outside the box with a point inside 0.25-0.7 below
# them, which boxes about the fits missed (I = 0, or 1e4 below their neighbours). Where the
# profile ln L is flat in n (as there), a slice whose best point inside lies 100 below its fit
# holds about e^-100 of the mass of a slice whose fit is inside, unless its posterior is e^100
# times wider (injection 4's slice at n = 7.5: e^25).
CENTRE_DROP = 100.0
# Why ``sample_slices`` walks (``walk_in_support``) in steps of the grid's finest spacing and
# of half that: on injection 4 (c203d14) the search from a recentred node's point 0.39 away in
# n ended 7822 below the fit at n = 4.394 and 7705 below at 4.492, while the edge bisections'
# searches, from points 0.02-0.2 away, found points 0.3-1.1 below the fits from n = 4.197 to
# 4.369. Nine scratch walks (2026-12-24) to 4.492 from the points found at 4.591 and 4.788, in
# steps of 1/16 or 1/32 (the coverage grid's finest spacing and half of it), ended 0.55-8.7
# below its fit (seven), 8553 below (one) or nowhere inside (one); one to 4.394 from 4.788 0.85
# below: single walks fail too, the best of a neighbour's two did not. And a node beyond the
# last recentred one is walked to as well: at cfdb887 the edge bisections put the ridge's end
# between n = 5.25 and 5.3125, where the direct searches at 5.3125-5.5 ended 472-1.03e4 below
# the fits, but a scratch walk from n = 5 in steps of 1/16 (2026-12-25) found points within
# 1.9 of the fits at every step up to 5.5 but 5.375 (895 below), and none at 5.5625.

# ln L below a slice's fit, the fit inside the prior's support, at which the slice's best
# sample shows that the sampler missed the fit's peak: its ln I is then a lower bound that
# says nothing, and the n marginal leaves it out (``marginal_nodes``). Coverage injection 4's
# slice at n = 4.197 (cfdb887), sampled in the support's cross-section, ended with its best
# sample 585 below its fit and an ln I 592 below its neighbours 0.05 away; the best sample of a
# slice that finds its peak lies within a few of it (the fit is an optimiser's point, so it
# can lie below the peak but not above it).
MISS_DROP = 20.0


class InsideBox:
    """ln L restricted to a box's support (``sampling.Box.contains``; -inf outside): the
    coverage test's prior for slices sampled in boxes of their own. The support is tested by
    ``rslice.in_support`` here and in the compiled slice move alike, so both paths decide
    the same at a face. Picklable."""

    def __init__(self, like, box):
        self.like, self.box = like, box
        self.support = support_args(box)

    def __call__(self, theta):
        return self.like(theta) if in_support(np.asarray(theta, float), self.support) \
            else -np.inf

    def compiled_parts(self):
        """(the fast ln L, the box's support bundle) for the compiled slice move, or None if
        the ln L is not the fast one."""
        if type(self.like) is not FastLikelihood:
            return None
        return self.like, self.support


@dataclass
class SliceFit:
    """The maximum of ln L at one n: theta (12-vector, n held), ln L there, the parameter
    indices of its box's whitened coordinates and the box's basis (12 x len(free), as
    ``sampling.scaled_basis``), and the optimiser's (stage, step, ln L) trace."""

    theta: np.ndarray
    lnl: float
    free: list
    basis: np.ndarray
    trace: list = ()


# the statuses of the nodes on the grid of n (a failed fit or a node not computed is not)
GRID = ("sampled", "outside the support")


def marginal_nodes(slices):
    """The nodes the n marginal is computed from: those on the grid (a status in GRID) but
    the slices that missed their fit's peak (``MISS_DROP``), whose ln I would put a dip into
    I(n) that is the sampler's, not the likelihood's. The refinement keeps them, as lower
    bounds that make the cells beside them steep."""
    return [s for s in slices if s.status in GRID and not s.missed]


class SliceFitError(RuntimeError):
    """No fit at this n from any start."""


def case_fit_at(case_like, explicit, limits, box_floor, refit_drop=None, log=None):
    """``fit_at(n, starts)`` for ``sample_slices``: the torque model's fit
    (``fisher.fit_model``) with n held at n from each (label, theta) of ``starts``, and the box
    basis of its Fisher matrix and line widths.

    ``refit_drop`` None: the phase alignment runs its windows of continuation in time
    (``fisher.phase_alignment``). A number: it solves over the whole signal only, and the fit
    is made again with the windows (the better kept) where it failed or lies more than
    ``refit_drop`` below the ln L of the fit made nearest in n (the profile ln L along the
    ridge changed by at most ~170 per unit of n on coverage injections 1 and 3; a fit stuck
    off the ridge lies thousands below); each such refit is logged to ``log``. Measured on
    coverage injections (2026-12-24): over the nodes of injections 1 and 3 (26 alignments from
    both starts) no window's solution beat the whole-signal one, and without them injection
    3's eight node fits reached the same ln L (within 1e-3) in 203 s instead of 450 s; but on
    injection 4 the fits at n = 5.69-6 without them stuck 9100-9700 below the ridge their
    neighbours lie on, where the windows had found it (``REFIT_DROP``)."""
    from .fisher import FisherError, fit_model

    log = log or logging.getLogger(__name__)
    made = []  # (n, ln L) of every fit made

    def fit_with(starts, windows):
        try:
            return fit_model(case_like, "torque", starts, list(explicit) + ["n"], limits,
                             windows=windows), None
        except FisherError as err:
            return None, err

    def fit_at(n, starts):
        fit, err = fit_with(starts, refit_drop is None)
        if refit_drop is not None:
            near = min(made, key=lambda f: abs(f[0] - n))[1] if made else -np.inf
            if fit is None or fit.lnl < near - refit_drop:
                first = f"failed ({err})" if fit is None else f"ln L {fit.lnl:.3f}"
                again, again_err = fit_with(starts, True)
                second = (f"failed ({again_err})" if again is None
                          else f"ln L {again.lnl:.3f}")
                if again is not None and (fit is None or again.lnl > fit.lnl):
                    fit = again
                err = err or again_err
                kept = "neither" if fit is None else "second" if fit is again else "first"
                log.info("fit at n = %.6g without the phase alignment's windows: %s (nearest "
                         "fit's ln L %.3f); made again with them: %s; kept: %s", n, first,
                         near, second, kept)
        if fit is None:
            raise SliceFitError(str(err))
        made.append((n, float(fit.lnl)))
        return SliceFit(fit.theta, float(fit.lnl), fit.free,
                        scaled_basis(fit.free, fit.fisher.white_basis, fit.widths, box_floor),
                        fit.trace)
    return fit_at


def case_basis_at(case_like, limits, box_floor):
    """``basis_at(theta, free)`` for ``sample_slices``: the box basis (12 x len(free),
    ``sampling.scaled_basis``) of the torque template's Fisher matrix over the parameter
    indices ``free`` at theta (``fisher.fisher_matrix``, the template's alone, whatever the
    data) and of ``case_like.fast``'s line widths there, as ``case_fit_at`` makes it at a fit.
    Raises SliceFitError where the Fisher matrix has a direction without curvature."""
    from .fisher import FisherError, fisher_matrix, line_widths

    def basis_at(theta, free):
        try:
            fisher = fisher_matrix(case_like, theta, free, limits)
        except FisherError as err:
            raise SliceFitError(str(err)) from err
        embed = np.zeros((len(PARAMETERS), len(free)))
        embed[list(free), np.arange(len(free))] = 1.0
        widths = line_widths(case_like.fast, theta, embed @ fisher.white_basis)
        return scaled_basis(free, fisher.white_basis, widths, box_floor)
    return basis_at


@dataclass
class Slice:
    """One node: n, why it holds what it holds, the fit's ln L, ln I = ln int L dtheta' over
    the slice and its error, the slice's samples (12-vectors) with their weights, its cost,
    whether its last round was contained, and whether its last box held the start moved to
    this n (1 or 0; -1 where not sampled): at the true n of an injection a box without the
    truth pins the truth's quantiles at 0 or 1. ``missed``: its best sample lies more than
    MISS_DROP below its fit inside the support, its last run converged (then ``contained`` is
    False too: its ln I is a lower bound, as where the posterior still touches its box)."""

    n: float
    status: str  # 'sampled', 'outside the support', 'fit failed' or 'not computed'
    profile_lnl: float = -np.inf
    ln_int_l: float = -np.inf
    error: float = 0.0
    theta: np.ndarray = None
    weights: np.ndarray = None
    logl: np.ndarray = None
    calls: int = 0
    rounds: int = 0
    contained: bool = True
    theta_fit: np.ndarray = None
    message: str = ""
    holds_start: int = -1
    missed: bool = False


def node_order(nodes, n_start):
    """Indices of ``nodes`` from the one nearest n_start outward, alternating sides: each node
    after the first has its neighbour towards n_start done before it."""
    nodes = np.asarray(nodes, float)
    first = int(np.argmin(np.abs(nodes - n_start)))
    order, lo, hi = [first], first - 1, first + 1
    while lo >= 0 or hi < nodes.size:
        if hi < nodes.size:
            order.append(hi)
            hi += 1
        if lo >= 0:
            order.append(lo)
            lo -= 1
    return order


def support_fraction(box, support, rng, draws=2000):
    """The fraction of ``draws`` uniform points of a slice's box inside ``support``."""
    x = box.lower + rng.uniform(size=(draws, box.lower.size)) * (box.upper - box.lower)
    return float(np.mean([support.contains(t) for t in box.theta(x)]))


def start_need(nlive, ndim):
    """The points dynesty must find inside the support before it starts a run of ``nlive``
    live points in ``ndim`` dimensions: min(nlive, max(ndim + 1, min(nlive - 20, 100)))."""
    return min(nlive, max(ndim + 1, min(nlive - 20, 100)))


def can_start(share, nlive, need):
    """Whether the first 1000 x nlive uniform draws of its box with which dynesty starts a
    run (it stops if none of them is inside the support, and otherwise draws on until it has
    ``start_need`` inside) are expected to hold ``need`` points inside, ``share`` of the box
    lying there. Coverage injection 4 (2026-12-24) had a slice whose pilot box (60 live
    points) held about 6e-4 of its volume inside (1.4 million calls for the pilot) and, at the
    next node, one that held none, which stopped the injection."""
    return share * 1000 * nlive >= need


def cross_section(support, n):
    """The support's cross-section at n as a box of its own, every bound hard (they are the
    prior's), for a support whose coordinates are all direct, n among them (the coverage
    test's box); None for any other support."""
    if support.white or N not in support.direct:
        return None
    keep = [k for k, i in enumerate(support.direct) if i != N]
    center = support.center.copy()
    center[N] = n
    return replace(support, center=center, direct=tuple(support.direct[k] for k in keep),
                   lower=support.lower[keep], upper=support.upper[keep],
                   hard_lower=np.ones(len(keep), bool), hard_upper=np.ones(len(keep), bool),
                   fixed=((N, float(n)),))


def fit_in_support(lnl, fit, support, starts, margin=1e-7):
    """The highest ``lnl`` found inside ``support`` (a box of direct coordinates, the coverage
    test's kind) at the n of ``fit`` (a ``SliceFit`` outside it), varying ``fit.free``:
    SLSQP in the fit's box coordinates z (theta = fit.theta + basis z, in which ln L is about
    quadratic with unit widths) with the support's bounds, moved in by ``margin`` of their
    widths, as linear constraints, from each of ``starts`` (12-vectors) taken to the
    support's point nearest it in z. ln L there is far from quadratic and has other maxima,
    so each start is a local search: (theta, ln L) of the best, or None for a support of
    whitened coordinates or if no search ends at a finite ln L inside the support."""
    from scipy.optimize import LinearConstraint, lsq_linear, minimize

    if support.white:
        return None
    free = list(fit.free)
    lower, upper = support.extent()
    circle = {support.direct[k - len(support.white)] for k in support.periodic or ()}
    rows = [j for j, i in enumerate(free) if i not in circle]
    pad = margin * (upper - lower)
    lo, hi = (lower + pad)[free][rows], (upper - pad)[free][rows]
    basis = fit.basis[free, :]
    inverse = np.linalg.inv(basis)

    def theta_of(z):
        out = np.array(fit.theta, float)
        out[free] += basis @ z
        return out

    def objective(z):
        value = lnl(theta_of(z))
        return -value if np.isfinite(value) else 1e12  # outside the template's domain

    constraint = LinearConstraint(basis[rows], lo - fit.theta[free][rows],
                                  hi - fit.theta[free][rows])
    best = None
    for start in starts:
        y = np.array(start, float)[free]
        y[rows] = lsq_linear(inverse[:, rows], inverse[:, rows] @ y[rows], bounds=(lo, hi),
                             method="bvls").x
        res = minimize(objective, inverse @ (y - fit.theta[free]), method="SLSQP",
                       constraints=[constraint],
                       options={"maxiter": 500, "ftol": 1e-9, "eps": 1e-4})
        theta = theta_of(res.x)
        value = lnl(theta)
        if support.contains(theta) and np.isfinite(value) and (best is None or value > best[1]):
            best = (theta, float(value))
    return best


def walk_in_support(lnl, fit, support, near, step):
    """The support's highest point found at the n of ``fit`` (a ``SliceFit`` outside it) by
    continuation from ``near`` = (n', the fit's theta at n', the support's point found
    there): in equal steps of at most ``step`` in n, each a ``fit_in_support`` search in
    ``fit``'s coordinates with n at the step's value, from the last point moved by the step's
    share of the change of the fits. Each search is local, and a valley inside the support
    that moves with n unlike the fits outside it is followed where one search from n' would
    end in another basin. (theta, ln L), or None if a step finds nothing inside."""
    n_from, fit_from, point = near
    n_to = float(fit.theta[N])
    k = max(int(np.ceil(abs(n_to - n_from) / step - 1e-9)), 1)
    shift = (np.asarray(fit.theta, float) - np.asarray(fit_from, float)) / k
    found = None
    for i in range(1, k + 1):
        frame = np.array(fit.theta, float)
        frame[N] = n_to if i == k else n_from + (n_to - n_from) * i / k
        found = fit_in_support(lnl, replace(fit, theta=frame), support, [point + shift])
        if found is None:
            return None
        point = found[0]
    return found


def support_reach(support):
    """``reach(box, k)`` for ``sampling.sample_with_edge_test``: the lowest and highest value of
    a box's sampling coordinate k over the points of ``support`` (a ``sampling.Box``: its
    bounds, as ``Box.contains`` tests them, and its limits) and of the box's own limits,
    within the box's other bounds. Both sets are linear in the box's coordinates, so each is
    a linear program; (-inf, inf) where unbounded, (nan, nan) where no point of the support
    lies within the other bounds. Rows are scaled to their widths, so that the solver's
    tolerance is relative to each constraint's own range."""
    from scipy.optimize import linprog

    nw_s = len(support.white)
    full = set(support.periodic or ())  # an azimuth over its full circle constrains nothing
    rows, lows, highs = [], [], []
    if nw_s:
        inverse = np.linalg.inv(support.basis[list(support.white), :])
        for r in range(nw_s):
            g = np.zeros(len(PARAMETERS))
            g[list(support.white)] = inverse[r]
            rows.append(g)
            lows.append(support.lower[r] + g @ support.center)
            highs.append(support.upper[r] + g @ support.center)
    for k, i in enumerate(support.direct):
        if nw_s + k not in full:
            g = np.zeros(len(PARAMETERS))
            g[i] = 1.0
            rows.append(g)
            lows.append(support.lower[nw_s + k])
            highs.append(support.upper[nw_s + k])
    limits = tuple(support.limits)

    def reach(box, k):
        nw, nx = len(box.white), box.lower.size
        # theta = t0 + T x over the box's coordinates x = (z, direct)
        t_mat = np.zeros((len(PARAMETERS), nx))
        t_mat[:, :nw] = box.basis
        t0 = np.array(box.center, float)
        for j, i in enumerate(box.direct):
            t_mat[i] = 0.0
            t_mat[i, nw + j], t0[i] = 1.0, 0.0
        g_rows, lo, hi = list(rows), list(lows), list(highs)
        for name, a, b in limits + tuple(box.limits):
            g = np.zeros(len(PARAMETERS))
            g[PARAMETERS.index(name)] = 1.0
            g_rows.append(g)
            lo.append(a)
            hi.append(b)
        g = np.array(g_rows)
        a_mat, lo, hi = g @ t_mat, np.array(lo) - g @ t0, np.array(hi) - g @ t0
        scale = np.where(np.isfinite(hi - lo), hi - lo, 1.0)
        a_mat, lo, hi = a_mat / scale[:, None], lo / scale, hi / scale
        a_ub = np.vstack([a_mat[np.isfinite(hi)], -a_mat[np.isfinite(lo)]])
        b_ub = np.concatenate([hi[np.isfinite(hi)], -lo[np.isfinite(lo)]])
        bounds = [(box.lower[j], box.upper[j]) if j != k else (None, None) for j in range(nx)]
        ends = []
        for sign in (1.0, -1.0):
            cost = np.zeros(nx)
            cost[k] = sign
            res = linprog(cost, A_ub=a_ub, b_ub=b_ub, bounds=bounds, method="highs")
            if res.status == 2:  # infeasible
                return np.nan, np.nan
            ends.append(-sign * np.inf if res.status == 3 else float(res.x[k]))
        return ends[0], ends[1]
    return reach


def cell_spread(x, ln_i):
    """Per cell of the grid x (increasing; ln I at its nodes, -inf where I = 0), how much of
    the n marginal's mass is in doubt there: |the cell's integral with I linear (the
    trapezoid rule) - with ln I linear (exact where I falls exponentially)| / the trapezoid
    rule's integral over the grid. The two agree where I changes little across a cell; where
    it falls from its peak to ~0 between two nodes the trapezoid rule puts half the higher
    node's I times the cell's width there, the log-linear rule about that / the fall in ln I,
    and nothing between the nodes tells which is nearer the truth."""
    x, ln_i = np.asarray(x, float), np.asarray(ln_i, float)
    z = np.exp(ln_i - np.max(ln_i))
    linear = 0.5 * np.diff(x) * (z[1:] + z[:-1])
    with np.errstate(invalid="ignore", divide="ignore"):  # -inf - -inf where I = 0 at both
        drop = ln_i[:-1] - ln_i[1:]
        exponential = np.where(np.abs(drop) > 1e-6, np.diff(x) * (z[:-1] - z[1:]) / drop,
                               linear)
    exponential = np.where(np.isfinite(drop), exponential, 0.0)  # I = 0 at one node or both
    return np.abs(linear - exponential) / linear.sum()


def cells_in_doubt(slices, max_spread):
    """The cells between neighbouring sampled slices of the grid (``slices`` with a status in
    GRID, in increasing n) whose ``cell_spread`` exceeds ``max_spread``, in most doubt first:
    (spread, slice a, slice b, whether both were contained). Only a cell between two
    contained slices measures I's fall: a slice still touching its box has an ln I that is a
    lower bound, and can lie far below the truth (coverage injection 4 at 3d5946d: at
    n = 4.49, 1.0e4 below its neighbours 0.3 away on either side, which were contained within
    1.3 of the peak; its box about a fit outside the prior missed a point inside 0.5 below
    that fit)."""
    grid = [s for s in slices if s.status in GRID]
    if not max_spread or len(grid) < 2:
        return []
    spread = cell_spread([s.n for s in grid], [s.ln_int_l for s in grid])
    cells = [(v, a, b, bool(a.contained and b.contained)) for a, b, v in
             zip(grid, grid[1:], spread) if a.status == b.status == "sampled" and v > max_spread]
    return sorted(cells, key=lambda c: -c[0])


def sample_slices(lnl, fit_at, nodes, start, priors, limits, settings, edge, checkpoint_dir,
                  identity, seed=0, support=None, refine=0, stop_outside=None,
                  max_spread=None, centre_drop=None, basis_at=None, log=None):
    """``Slice`` at each of ``nodes`` (values of n), in increasing n, computed in
    ``node_order`` from ``start``'s n: ``fit_at(n, starts)`` (a ``SliceFit``;
    ``case_fit_at``) from ``start`` (12-vector) and from the nearest fit already made, each
    moved to the node; that fit's box (``sampling.initial_box`` with ``priors``, n fixed);
    the posterior of ``lnl`` in it by ``sampling.sample_with_edge_test`` with a seed of its
    own (``seed`` * 1009 + node index: the slices' ln Z errors are independent, as
    ``sampling.marginal_on_grid`` assumes).

    ``support`` (a ``sampling.Box``): ln L is -inf outside it. With ``centre_drop`` (the
    coverage test's CENTRE_DROP), a slice whose fit lies outside it is centred on the
    support's highest point found at its n where that lies within ``centre_drop`` of the fit
    (``fit_in_support``; that point is then the slice's fit), and given ``basis_at``
    (``case_basis_at``) its box takes the basis of the Fisher matrix and line widths at that
    point in place of the fit's: the fit's Fisher matrix describes L about the fit, and the
    point can lie hundreds of its widths away along a direction where ln L is far from
    quadratic (coverage injection 4, 2026-12-25: the slices at n = 4 and 4.098, still touching
    their boxes about the fits' basis when the widened boxes held too little of the prior's
    box for dynesty to start, were contained after 3 and 4 runs in the point's basis, their
    ln I 2.5 and 1.1 higher). A slice whose fit lies outside and whose box has none of 2000
    test points inside has I = 0. Where the support's cross-section at n (``cross_section``)
    is the smaller box, the slice is sampled in it instead (a weak signal, whose fit's box is
    wider than the prior), and so is the start's own slice when its fit's box misses the
    support (a weak signal's fit can leave the prior; the start, inside it, shows the slice
    is not empty). A slice whose fit lies
    near the support's faces, with its box reaching far beyond them, runs no pilot where so
    little of the pilot's widened box lies inside the support that dynesty would need more
    than a third of its starting draws (``can_start``), and is sampled in the cross-section
    where dynesty could not start in its own box. The Fisher box is kept wherever it can
    start: on a correlated Gaussian cut through its centre by the support (an orthant
    probability of 0.10) it gave ln I within its errors for two seeds, the cross-section 0.5
    and 1.2 too high (errors 0.45) at three times the calls; on coverage injection 4's first
    slice the cross-section's ln I was 7 below the box's, which it cannot be in truth.

    Where the ridge leaves the support, I(n) falls from its full value to 0 within a few of
    its cross-section's widths (over a short signal a small fraction of a node spacing), and
    the trapezoid rule would spread that fall over the whole interval. With ``refine`` > 0,
    between neighbouring nodes whose fits lie on either side of the support's boundary (a
    failed fit counts as outside), or of which one has I > 0 and the other I = 0, ``refine``
    bisections (fits and support tests only) locate the crossing, and the two nodes that
    bracket it are added to the grid (each sampled, or I = 0 where its box misses the
    support); the new neighbours are tested in turn, down to the median node spacing /
    2^refine. With ``max_spread`` too, a cell between two sampled nodes whose
    ``cell_spread`` exceeds it (I falls too steeply across it for the trapezoid rule) gets a
    sampled node at its middle, and so on down to the same spacing, the cell in most doubt
    first (``cells_in_doubt``; cells left in doubt are named in warnings): on coverage
    injection 4's nodes at ccc0b71, where ln I fell by 1.1e4 from n = 5 to a slice at n = 6
    that still touched its box, the trapezoid rule's and the log-linear rule's u(n) were 0.42
    and 0.67. A cell beside a slice still touching its box is refined too: that slice's ln I
    is a lower bound, which a node between measures and nothing else does (injection 4 at
    6bbbc39 left 0.37 of its n mass in doubt beside such a slice), and a chase after a slice
    that failed ends at the finest spacing, ``refine`` nodes later. A slice whose best sample
    lies more than MISS_DROP below its fit inside the support after a converged run (the
    sampler missed the fit's peak) counts as such a lower bound here, and is left out of the
    n marginal (``marginal_nodes``).
    With ``stop_outside``, once that many consecutive nodes on one side of the
    start have I = 0 (or no fit), the nodes beyond them are not computed and left out of the
    grid (I = 0 there too: this assumes that the ridge does not come back into the support
    farther out, as the template's ridge, monotonic in each parameter along n, does not).
    """
    log = log or logging.getLogger(__name__)
    rng = np.random.default_rng([seed, 7])
    like = lnl if support is None else InsideBox(lnl, support)
    reach = None if support is None else support_reach(support)

    def can_run(box):  # a widened box can hold too little of a thin support (injection 4)
        share = support_fraction(box, support, np.random.default_rng([seed, 8]), SHARE_DRAWS)
        return can_start(share, settings["nlive"], 10)
    # the grid's typical spacing: an extra node (the coverage test's truth) leaves it as it is
    spacing = np.median(np.diff(np.unique(nodes))) if len(nodes) > 1 else 0.0
    # each pair is refined once and its brackets are closer: a guard, not a limit
    floor = spacing / 2 ** refine
    fitted = []  # (n, theta) of every fit made: the next fit starts from the nearest
    recentred = []  # (n, the fit's theta, the support's point its slice is centred on)

    def centred(n, fit, start_here):
        """``fit``, outside the support, or the support's highest point found
        (``fit_in_support``) in its place where that lies within centre_drop of it: from the
        support's points nearest the fit and the start, and from the nearest recentred
        slice's point moved with the ridge (by the change of the fits); where no search comes
        within centre_drop, also by walking (``walk_in_support``) from the nearest recentred
        slice more than the finest spacing below n, then from the one above (where there is
        one), each in steps of that spacing and of half of it, until one does.
        The best point found is kept."""
        starts = [fit.theta, start_here]
        if recentred:
            _, near_fit, near_point = min(recentred, key=lambda r: abs(r[0] - n))
            starts.append(near_point + fit.theta - near_fit)
        found = fit_in_support(lnl, fit, support, starts)
        # the nearest recentred node below n and above it, each walked from in two step sizes:
        # a node between two recentred ones that finds nothing inside puts a dip into I(n),
        # one beyond the last recentred node an end of the ridge where there is none
        sides = [min((r for r in recentred if side * (r[0] - n) > floor),
                     key=lambda r: abs(r[0] - n), default=None) for side in (-1, 1)]
        for near in [s for s in sides if s is not None] if floor > 0 else ():
            if found is not None and found[1] >= fit.lnl - centre_drop:
                break
            for step in (floor, floor / 2):
                walked = walk_in_support(lnl, fit, support, near, step)
                log.info("slice n = %.4g: walking from n = %.4g in steps of %.4g, the highest "
                         "point found inside lies %s", n, near[0], step, "nowhere" if walked
                         is None else f"{fit.lnl - walked[1]:.4g} below the fit")
                if walked is not None and (found is None or walked[1] > found[1]):
                    found = walked
        if found is None or found[1] < fit.lnl - centre_drop:
            log.info("slice n = %.4g: its fit (ln L %.3f) lies outside the prior's support, "
                     "the highest point found inside %s", n, fit.lnl,
                     "none" if found is None else f"{fit.lnl - found[1]:.4g} below it")
            return fit
        recentred.append((n, fit.theta, found[0]))
        basis, why = fit.basis, "the fit's"
        if basis_at is not None:
            try:
                basis, why = basis_at(found[0], fit.free), "that point's"
            except SliceFitError as err:
                why = f"the fit's (none at that point: {err})"
        log.info("slice n = %.4g: its fit (ln L %.3f) lies outside the prior's support; its box "
                 "is centred on the highest point found inside, %.4g below, in %s basis", n,
                 fit.lnl, fit.lnl - found[1], why)
        return replace(fit, theta=found[0], lnl=found[1], basis=basis)

    def probe(n):
        """(fit, box, whether the box meets the support, whether to run the pilot) at n;
        raises SliceFitError."""
        starts = [("the start", start)]
        if fitted:
            near_n, near_theta = min(fitted, key=lambda f: abs(f[0] - n))
            starts.insert(0, (f"the fit at n = {near_n:.4g}", near_theta))
        moved = []
        for label, theta in starts:
            theta = np.array(theta, float)
            theta[N] = n
            moved.append((label + " moved to this n", theta))
        fit = fit_at(n, moved)
        fitted.append((n, fit.theta))
        if centre_drop is not None and support is not None and not support.contains(fit.theta):
            fit = centred(n, fit, moved[-1][1])
        box = initial_box(fit.theta, fit.basis, fit.free, priors, limits, {N: n})
        # the cross-section's bounds are all hard, so a pilot there would move none of them
        cross = cross_section(support, n) if support is not None else None
        if cross is not None and cross.log_volume < box.log_volume:
            return fit, cross, True, False  # a weak signal: the prior's cross-section is smaller
        # a box far wider than the support can have no test point inside while its fit is
        meets = (support is None or support.contains(fit.theta)
                 or support_fraction(box, support, rng) > 0.0)
        if not meets and cross is not None and n == start[N] and support.contains(start):
            return fit, cross, True, False  # the start's slice is not empty, wherever its fit went
        pilot = bool(edge.get("pilot_nlive"))
        if meets and cross is not None:
            if pilot:
                share = support_fraction(pilot_box(box, edge, limits, fit.theta), support, rng,
                                         SHARE_DRAWS)
                # a pilot that needs more than a third of its starting draws is left out
                pilot = can_start(share, edge["pilot_nlive"],
                                  3 * start_need(edge["pilot_nlive"], box.lower.size))
                if not pilot:
                    log.info("slice n = %.4g: %.2g of its pilot's box lies inside the prior's "
                             "support; no pilot", n, share)
            if not pilot:
                share = support_fraction(box, support, rng, SHARE_DRAWS)
                # 10 expected inside: the chance that none is, and dynesty stops, is e^-10
                if not can_start(share, settings["nlive"], 10):
                    log.info("slice n = %.4g: %.2g of its box lies inside the prior's support; "
                             "sampled in the support's cross-section at n", n, share)
                    return fit, cross, True, False
        return fit, box, meets, pilot

    def settle(n, k, probed=None):
        """The Slice at n, sampled with node index k (its seed and checkpoint directory)."""
        try:
            fit, box, inside, pilot = probed or probe(n)
        except SliceFitError as err:
            log.warning("slice n = %.4g: %s; left out", n, err)
            return Slice(n, "fit failed", message=str(err))
        if not inside:
            log.info("slice n = %.4g: its box lies outside the prior's support; I = 0", n)
            return Slice(n, "outside the support", profile_lnl=fit.lnl, theta_fit=fit.theta)
        res, run_box, rounds = sample_with_edge_test(
            like, box, fit.theta, settings, edge if pilot else dict(edge, pilot_nlive=0), limits,
            os.path.join(checkpoint_dir, f"node{k}"), dict(identity, n=n), seed=seed * 1009 + k,
            checkpoint_every=1e9, log=log, reach=reach,
            can_run=None if support is None else can_run)
        at = np.array(start, float)
        at[N] = n
        # the fit is a point of the slice (inside the support), so its ln L is reachable; a
        # run stopped by the call cap is not converged anyway (and says so)
        best = float(np.max(res["logl"]))
        missed = ((support is None or support.contains(fit.theta))
                  and not rounds[-1]["stopped_by_maxcall"] and best < fit.lnl - MISS_DROP)
        if missed:
            log.warning("slice n = %.4g: its best sample lies %.4g below its fit inside the "
                        "prior's support: the sampler missed the fit's peak, and its ln I "
                        "(a lower bound) is left out of the n marginal", n, fit.lnl - best)
        s = Slice(n, "sampled", profile_lnl=float(fit.lnl),
                  ln_int_l=float(res["logz"][-1] + run_box.log_volume),
                  error=float(res["logzerr"][-1]), theta=run_box.theta(res["samples"]),
                  weights=weights_of(res), logl=np.asarray(res["logl"]),
                  calls=int(sum(r["n_likelihood_calls"] for r in rounds)),
                  rounds=len(rounds), contained=not (rounds[-1]["touched"] or missed),
                  theta_fit=fit.theta, holds_start=int(run_box.contains(at)), missed=missed)
        log.info("slice n = %.4g: profile ln L %.3f, ln I %.3f +- %.3f, %d calls in %d "
                 "round(s)%s%s", n, s.profile_lnl, s.ln_int_l, s.error, s.calls, s.rounds,
                 ", still touching its box" if rounds[-1]["touched"] else "",
                 f"; its box does not hold the start: {run_box.missed(at)}"
                 if n == start[N] and not s.holds_start else "")
        return s

    order = node_order(nodes, start[N])
    done, outside = [], {-1: 0, 1: 0}  # consecutive nodes with I = 0 on either side
    for k in order:
        side = int(np.sign(k - order[0]))
        if stop_outside and side and outside[side] >= stop_outside:
            done.append(Slice(float(nodes[k]), "not computed",
                              message=f"beyond {stop_outside} nodes outside the support"))
            continue
        done.append(settle(float(nodes[k]), k))
        if side:
            empty = done[-1].status in ("outside the support", "fit failed")
            outside[side] = outside[side] + 1 if empty else 0
    k = len(nodes)

    def inside(s):
        return s.theta_fit is not None and support.contains(s.theta_fit)

    def crossing(a, b):
        """(test of a probe, whether a passes it) that tells a's side of an edge from b's:
        the fit inside the support (a failed fit counts as outside), else the slice's box
        meeting it (I > 0 on one side, 0 on the other); None if a and b are on one side."""
        if support is None:
            return None
        if inside(a) != inside(b):
            return (lambda probed: support.contains(probed[0].theta)), inside(a)
        if {a.status, b.status} == {"sampled", "outside the support"}:
            return (lambda probed: probed[2]), a.status == "sampled"
        return None

    refined = set()
    finest = 1.01 * floor
    for _ in range(8 * len(nodes) + 8) if refine else ():
        line = sorted((s for s in done if s.status != "not computed"), key=lambda s: s.n)
        wide = [(a, b) for a, b in zip(line, line[1:])
                if (a.n, b.n) not in refined and b.n - a.n > finest]
        pairs = [(a, b) for a, b in wide if crossing(a, b)]
        open_cells = {(a.n, b.n) for a, b in wide}
        steep = [(v, a, b) for v, a, b, _ in cells_in_doubt(line, max_spread)
                 if (a.n, b.n) in open_cells]
        if not pairs and not steep:
            break
        if not pairs:
            doubt, a, b = steep[0]
            refined.add((a.n, b.n))
            mid = 0.5 * (a.n + b.n)
            log.info("ln I changes by %+.4g from n = %.5g to %.5g, where %.3g of the n "
                     "marginal's mass is in doubt; a node at n = %.5g", b.ln_int_l - a.ln_int_l,
                     a.n, b.n, doubt, mid)
            done.append(settle(mid, k))
            k += 1
            continue
        a, b = pairs[0]
        refined.add((a.n, b.n))
        test, a_passes = crossing(a, b)
        inner_n, outer_n = (a.n, b.n) if a_passes else (b.n, a.n)
        added = {}
        for _ in range(refine):
            mid = 0.5 * (inner_n + outer_n)
            try:
                probed = probe(mid)
            except SliceFitError as err:
                log.info("support edge between n = %.4g and %.4g: no fit at %.4g (%s); "
                         "taken as outside", inner_n, outer_n, mid, err)
                outer_n = mid
                continue
            passes = test(probed)
            log.info("support edge: at n = %.5g (fit ln L %.3f) %s", mid, probed[0].lnl,
                     "inside" if passes else "outside")
            if passes:
                inner_n, added["inner"] = mid, probed
            else:
                outer_n, added["outer"] = mid, probed
        log.info("the ridge leaves the prior's support between n = %.5g and %.5g", inner_n,
                 outer_n)
        for side, n in (("inner", inner_n), ("outer", outer_n)):
            if side in added:
                done.append(settle(n, k, added[side]))
                k += 1
    done.sort(key=lambda s: s.n)
    left = cells_in_doubt(done, max_spread)
    for measured, why in ((True, f"at the finest spacing ({floor:.4g})"),
                          (False, f"at the finest spacing ({floor:.4g}) next to a slice still "
                                  "touching its box or that missed its fit's peak (ln I a "
                                  "lower bound there)")):
        cells = [f"[{a.n:.5g}, {b.n:.5g}] {v:.3g}" for v, a, b, m in left if m == measured]
        if cells:
            log.warning("cells of n %s with more of the n marginal's mass in doubt than %.3g: "
                        "%s", why, max_spread, ", ".join(cells))
    return done


def cdf_on_grid(x, ln_z, value):
    """P(X <= value) of the density proportional to Z, linear between the grid values x
    (increasing) and zero outside them."""
    x, z = np.asarray(x, float), np.exp(np.asarray(ln_z, float) - np.max(ln_z))
    cells = 0.5 * np.diff(x) * (z[1:] + z[:-1])
    if value <= x[0]:
        return 0.0
    if value >= x[-1]:
        return 1.0
    k = int(np.searchsorted(x, value, side="right")) - 1
    u = value - x[k]
    slope = (z[k + 1] - z[k]) / (x[k + 1] - x[k])
    return float((cells[:k].sum() + z[k] * u + 0.5 * slope * u * u) / cells.sum())


@dataclass
class Mixture:
    """What ``combine`` makes of the slices: ln int L dtheta and its error, n's 5/50/95%
    points, and the weighted samples (theta m x 12, weights summing to 1, and each sample's
    ln L at its node)."""

    ln_int_l: float
    error: float
    n_quantiles: list
    theta: np.ndarray
    weights: np.ndarray
    logl: np.ndarray


def along_ridge(x, ridge, k, theta, rng):
    """Samples theta (m x 12) of node k of the grid x moved to n drawn from the node's hat
    function (triangular on its neighbours, one-sided at the grid's ends) and by the change
    of ``ridge`` (the fits as a function of n) from n_k to there."""
    lo, hi = x[max(k - 1, 0)], x[min(k + 1, x.size - 1)]
    n_new = rng.triangular(lo, x[k], hi, size=theta.shape[0])
    out = theta + ridge(n_new) - ridge(x[k])
    out[:, N] = n_new
    return out


def combine(slices, rng=None, support=None):
    """The ``Mixture`` of the sampled slices with the trapezoid weights (module docstring).
    Nodes whose fit failed, that were not computed or whose slice missed its fit's peak are
    left out of the grid (``marginal_nodes``); nodes outside the support count with I = 0.
    With ``rng`` the samples are moved ``along_ridge`` to continuous n, taken into the period
    of each azimuth ``support`` (a ``sampling.Box``) spans in full, and those the move takes
    outside the support are dropped."""
    kept = marginal_nodes(slices)
    if len(kept) < 2 or not any(s.status == "sampled" for s in kept):
        missed = [f"{s.n:.5g}" for s in slices if s.missed]
        raise ValueError("no n marginal: it needs 2 nodes of the grid, one of them sampled"
                         + (f" (left out as missed: n = {', '.join(missed)})" if missed else ""))
    x = np.array([s.n for s in kept])
    ln_i = np.array([s.ln_int_l for s in kept])
    ln_total, err, quantiles = marginal_on_grid(x, ln_i, [s.error for s in kept])
    share = trapezoid_weights(x) * np.exp(ln_i - ln_i.max())
    share /= share.sum()
    # a cubic spline through the fits: on tests/test_slices.py's sine ridge (6 nodes) the moved
    # samples' CDF of theta_0 is within 0.01 of the analytic one, with straight lines between
    # the fits 0.14 off (the unmoved mixture: 0.16)
    ridge = (CubicSpline(x, np.array([s.theta_fit for s in kept]), axis=0)
             if rng is not None else None)
    parts = []
    for k, (s, f) in enumerate(zip(kept, share)):
        if s.status != "sampled":
            continue
        theta, w = s.theta, f * s.weights
        if rng is not None:
            theta = along_ridge(x, ridge, k, theta, rng)
            if support is not None:
                theta = support.wrapped(theta)
                w = w * np.array([support.contains(t) for t in theta])
        parts.append((theta, w, s.logl))
    theta, weights, logl = (np.concatenate(v) for v in zip(*parts))
    return Mixture(ln_total, err, quantiles, theta, weights / weights.sum(), logl)


def slices_dataset(slices, mix, attrs, seed=0, draws=2000):
    """xarray Dataset of a posterior sampled in slices: per node its n, status, profile ln L,
    ln I with its error, cost and fit; ``draws`` equal-weight samples of the ``Mixture``
    ``mix``; its ln int L dtheta and n quantiles as attributes beside ``attrs``."""
    import xarray as xr

    from .parameters import PARAMETERS, UNITS

    pick = np.random.default_rng(seed).choice(mix.weights.size, draws, p=mix.weights)
    fits = np.array([s.theta_fit if s.theta_fit is not None else np.full(len(PARAMETERS), np.nan)
                     for s in slices])
    one = {"units": "1"}
    ds = xr.Dataset(
        {"node_n": ("node", [s.n for s in slices], one),
         "node_status": ("node", [s.status for s in slices], one),
         "node_profile_lnl": ("node", [s.profile_lnl for s in slices],
                              dict(one, long_name="ln L of the fit with n held")),
         "node_ln_int_l": ("node", [s.ln_int_l for s in slices],
                           dict(one, long_name="ln of int L dtheta' over the slice")),
         "node_error": ("node", [s.error for s in slices],
                        dict(one, long_name="nested sampling error of node_ln_int_l")),
         "node_calls": ("node", [s.calls for s in slices], one),
         "node_rounds": ("node", [s.rounds for s in slices], one),
         "node_contained": ("node", np.array([s.contained for s in slices], np.int8), one),
         "node_missed": ("node", np.array([s.missed for s in slices], np.int8),
                         dict(one, long_name="the slice's best sample lies more than "
                              f"{MISS_DROP:g} below its fit inside the support: left out of "
                              "the n marginal")),
         "node_box_holds_start": ("node", np.array([s.holds_start for s in slices], np.int8),
                                  dict(one, long_name="the node's last box holds the start "
                                       "(the truth) moved to this n: 1, 0, or -1 not sampled")),
         "node_theta_fit": (("node", "parameter"), fits, {"units": "see parameter_units"}),
         "samples": (("sample", "parameter"), mix.theta[pick], {
             "units": "see parameter_units",
             "long_name": "posterior draws (the slices' samples moved along the ridge)"}),
         "parameter_units": ("parameter", list(UNITS), one)},
        coords={"node": ("node", np.arange(len(slices)), one),
                "sample": ("sample", np.arange(draws), one),
                "parameter": ("parameter", list(PARAMETERS), one)},
        attrs=attrs)
    ds.attrs.update({"ln_int_L": mix.ln_int_l, "ln_int_L_error": mix.error,
                     "n_q05": mix.n_quantiles[0], "n_median": mix.n_quantiles[1],
                     "n_q95": mix.n_quantiles[2],
                     "n_likelihood_calls": int(sum(s.calls for s in slices)),
                     "effective_sample_size": float(1.0 / np.sum(mix.weights ** 2))})
    return ds

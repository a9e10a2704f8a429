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
  resolved only to the mass of a node; the node spacing sets that resolution.
"""

import logging
from dataclasses import dataclass

import numpy as np

from .parameters import INDEX
from .sampling import (initial_box, marginal_on_grid, sample_with_edge_test, scaled_basis,
                       trapezoid_weights, weights_of)

N = INDEX["n"]


class InsideBox:
    """ln L restricted to a box's support (``sampling.Box.contains``; -inf outside): the
    coverage test's prior for slices sampled in boxes of their own. Picklable."""

    def __init__(self, like, box):
        self.like, self.box = like, box

    def __call__(self, theta):
        return self.like(theta) if self.box.contains(theta) else -np.inf


@dataclass
class SliceFit:
    """The maximum of ln L at one n: theta (12-vector, n held), ln L there, the parameter
    indices of its box's whitened coordinates and the box's basis (12 x len(free), as
    ``sampling.scaled_basis``)."""

    theta: np.ndarray
    lnl: float
    free: list
    basis: np.ndarray


class SliceFitError(RuntimeError):
    """No fit at this n from any start."""


def case_fit_at(case_like, explicit, limits, box_floor):
    """``fit_at(n, starts)`` for ``sample_slices``: the torque model's fit
    (``fisher.fit_model``) with n held at n from each (label, theta) of ``starts``, and the box
    basis of its Fisher matrix and line widths."""
    from .fisher import FisherError, fit_model

    def fit_at(n, starts):
        try:
            fit = fit_model(case_like, "torque", starts, list(explicit) + ["n"], limits)
        except FisherError as err:
            raise SliceFitError(str(err)) from None
        return SliceFit(fit.theta, float(fit.lnl), fit.free,
                        scaled_basis(fit.free, fit.fisher.white_basis, fit.widths, box_floor))
    return fit_at


@dataclass
class Slice:
    """One node: n, why it holds what it holds, the fit's ln L, ln I = ln int L dtheta' over
    the slice and its error, the slice's samples (12-vectors) with their weights, its cost
    and whether its last round was contained."""

    n: float
    status: str  # 'sampled', 'fit failed' or 'outside the support'
    profile_lnl: float = -np.inf
    ln_int_l: float = -np.inf
    error: float = 0.0
    theta: np.ndarray = None
    weights: np.ndarray = None
    calls: int = 0
    rounds: int = 0
    contained: bool = True
    theta_fit: np.ndarray = None
    message: str = ""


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


def sample_slices(lnl, fit_at, nodes, start, priors, limits, settings, edge, checkpoint_dir,
                  identity, seed=0, support=None, log=None):
    """``Slice`` at each of ``nodes`` (values of n), in ``node_order`` from ``start``'s n:
    ``fit_at(n, starts)`` (a ``SliceFit``; ``case_fit_at``) from ``start`` (12-vector) and
    from the nearest node already fitted, each moved to the node; that fit's box
    (``sampling.initial_box`` with ``priors``, n fixed); the posterior of ``lnl`` in it by
    ``sampling.sample_with_edge_test`` with a seed of its own (``seed`` * 1009 + node index:
    the slices' ln Z errors are independent, as ``sampling.marginal_on_grid`` assumes).
    ``support`` (a ``sampling.Box``): ln L is -inf outside
    it, and a slice whose box has none of 2000 test points inside has I = 0."""
    log = log or logging.getLogger(__name__)
    rng = np.random.default_rng([seed, 7])
    slices = [None] * len(nodes)
    like = lnl if support is None else InsideBox(lnl, support)
    for k in node_order(nodes, start[N]):
        n = float(nodes[k])
        near = [s for s in slices if s is not None and s.theta_fit is not None]
        starts = [("the start", start)]
        if near:
            nb = min(near, key=lambda s: abs(s.n - n))
            starts.insert(0, (f"the fit at n = {nb.n:.4g}", nb.theta_fit))
        moved = []
        for label, theta in starts:
            theta = np.array(theta, float)
            theta[N] = n
            moved.append((label + " moved to this n", theta))
        try:
            fit = fit_at(n, moved)
        except SliceFitError as err:
            log.warning("slice n = %.4g: %s; left out", n, err)
            slices[k] = Slice(n, "fit failed", message=str(err))
            continue
        box = initial_box(fit.theta, fit.basis, fit.free, priors, limits, {N: n})
        if support is not None and support_fraction(box, support, rng) == 0.0:
            log.info("slice n = %.4g: its box lies outside the prior's support; I = 0", n)
            slices[k] = Slice(n, "outside the support", profile_lnl=fit.lnl,
                              theta_fit=fit.theta)
            continue
        res, run_box, rounds = sample_with_edge_test(
            like, box, fit.theta, settings, edge, limits, checkpoint_dir,
            dict(identity, n=n), seed=seed * 1009 + k, checkpoint_every=1e9, log=log)
        s = Slice(n, "sampled", profile_lnl=float(fit.lnl),
                  ln_int_l=float(res["logz"][-1] + run_box.log_volume),
                  error=float(res["logzerr"][-1]), theta=run_box.theta(res["samples"]),
                  weights=weights_of(res),
                  calls=int(sum(r["n_likelihood_calls"] for r in rounds)),
                  rounds=len(rounds), contained=not rounds[-1]["touched"], theta_fit=fit.theta)
        log.info("slice n = %.4g: profile ln L %.3f, ln I %.3f +- %.3f, %d calls in %d "
                 "round(s)%s", n, s.profile_lnl, s.ln_int_l, s.error, s.calls, s.rounds,
                 "" if s.contained else ", still touching its box")
        slices[k] = s
    return slices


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


def combine(slices):
    """(ln int L dtheta, its error, n's 5/50/95% points, theta (m x 12), weights) of the
    sampled slices: the mixture of their samples with the trapezoid weights (module
    docstring). Nodes whose fit failed are left out of the grid; nodes outside the support
    count with I = 0."""
    kept = [s for s in slices if s.status != "fit failed"]
    if sum(s.status == "sampled" for s in kept) < 2:
        raise ValueError("fewer than 2 slices were sampled: no n marginal")
    x = np.array([s.n for s in kept])
    ln_i = np.array([s.ln_int_l for s in kept])
    ln_total, err, quantiles = marginal_on_grid(x, ln_i, [s.error for s in kept])
    share = trapezoid_weights(x) * np.exp(ln_i - ln_i.max())
    share /= share.sum()
    parts = [(s.theta, f * s.weights) for s, f in zip(kept, share) if s.status == "sampled"]
    theta, weights = (np.concatenate(v) for v in zip(*parts))
    return ln_total, err, quantiles, theta, weights / weights.sum()

r"""dynesty's random-slice move ('rslice') compiled together with the box transform and the
fast ln L, so that a move of ``slices`` slices (about 50 ln L calls) is one compiled call.

dynesty's own move (``dynesty.internal_samplers.RSliceSampler``) evaluates each point through
five Python layers (its slice step's closure, a unit-cube test, the prior transform, two
likelihood wrappers, ours): on case2_analytic's posterior (0.2 yr) they cost about as much
as the fast ln L itself, 30-40 us a call. ``CompiledRSlice`` is the same Markov move, passed
to dynesty through its public ``InternalSampler`` interface (dynesty still chooses the start,
the axes and the scale, and tunes the scale from the move's expansions and contractions):

* each slice: a direction ``axes @ d * scale``, d uniform on the unit sphere, shortened to
  sqrt(ndim)/2 if longer; a random shift of the periodic coordinates' origin; an interval of
  unit length placed at a uniform offset about the point, stepped out by whole units while ln L
  at its ends exceeds ln L*; then shrinkage: a uniform proposal inside the interval, accepted
  if its ln L exceeds ln L*, else the interval's end on its side moves to it;
* a point outside the open unit cube has ln L = -inf (no call is made, but it is counted, as
  dynesty counts it).

Only the random numbers differ from dynesty's: they come from numba's generator seeded from
the seed sequence dynesty hands each move, so a run is reproducible. Where dynesty would
switch to Neal's doubling procedure (a slice stepped out more than 1000 times), the move
hands the remaining slices to dynesty's own code with doubling, as dynesty does.

The ln L may also be restricted to a support box (the coverage test's ``slices.InsideBox``):
``in_support`` is ``Box.contains`` compiled, with the inverse of the box's basis in place of
its linear solve.
"""

import math

import numpy as np
from dynesty.internal_samplers import RSliceSampler, SamplerReturn, generic_slice_step
from dynesty.utils import get_random_generator
from numba import njit

from .likelihood import _fast_lnl
from .parameters import PARAMETERS, TWO_PI

# dynesty's threshold of expansions in one slice beyond which it switches to doubling
MAX_EXPAND = 1000


@njit(cache=True, error_model="numpy")
def box_theta(x, center, basis_t, direct):
    """theta = center + B z with the direct coordinates set, for sampling coordinates x =
    (z, d) (``sampling.Box.theta`` for one point; ``basis_t`` = B^T)."""
    theta = center.copy()
    nw = basis_t.shape[0]
    for k in range(nw):
        for i in range(theta.size):
            theta[i] += x[k] * basis_t[k, i]
    for k in range(direct.size):
        theta[direct[k]] = x[nw + k]
    return theta


@njit(cache=True, error_model="numpy")
def outside_limits(theta, index, lower, upper):
    """True if some theta[index[k]] lies below lower[k] or above upper[k]."""
    for k in range(index.size):
        value = theta[index[k]]
        if value < lower[k] or value > upper[k]:
            return True
    return False


def support_args(box):
    """The support test of a ``sampling.Box`` (``Box.contains``) for ``in_support``: (True,
    center, inverse of the basis' rows of the whitened parameters, their indices, the direct
    parameters' indices, lower, upper, indices and lower bounds of the azimuths taken modulo
    2 pi, and the limits' indices, lows, highs). The inverse replaces ``Box.coordinates_of``'s
    linear solve: the two differ in round-off, so only for a point within ~1e-16 of a face."""
    nw = len(box.white)
    white = np.array(box.white, np.int64)
    periodic = box.periodic or []
    return (True, np.ascontiguousarray(box.center, float),
            np.ascontiguousarray(np.linalg.inv(box.basis[white, :])) if nw else np.zeros((0, 0)),
            white, np.array(box.direct, np.int64), np.ascontiguousarray(box.lower, float),
            np.ascontiguousarray(box.upper, float),
            np.array([box.direct[k - nw] for k in periodic], np.int64),
            np.array([box.lower[k] for k in periodic], float),
            np.array([PARAMETERS.index(n) for n, _, _ in box.limits], np.int64),
            np.array([lo for _, lo, _ in box.limits], float),
            np.array([hi for _, _, hi in box.limits], float))


# no support test: every theta the sampling box gives is in
NO_SUPPORT = (False, np.zeros(0), np.zeros((0, 0)), np.zeros(0, np.int64), np.zeros(0, np.int64),
              np.zeros(0), np.zeros(0), np.zeros(0, np.int64), np.zeros(0),
              np.zeros(0, np.int64), np.zeros(0), np.zeros(0))


@njit(cache=True, error_model="numpy")
def in_support(theta, support):
    """``Box.contains`` for a ``support_args`` bundle (always True for ``NO_SUPPORT``)."""
    active, center, inverse, white, direct, lower, upper, per_i, per_lo, lim_i, lim_lo, \
        lim_hi = support
    if not active:
        return True
    wrapped = theta.copy()
    for k in range(per_i.size):
        wrapped[per_i[k]] = per_lo[k] + (wrapped[per_i[k]] - per_lo[k]) % TWO_PI
    nw = white.size
    for r in range(nw):
        z = 0.0
        for c in range(nw):
            z += inverse[r, c] * (wrapped[white[c]] - center[white[c]])
        if not lower[r] <= z <= upper[r]:
            return False
    for k in range(direct.size):
        if not lower[nw + k] <= wrapped[direct[k]] <= upper[nw + k]:
            return False
    return not outside_limits(theta, lim_i, lim_lo, lim_hi)


@njit(cache=True, error_model="numpy")
def _box_lnl(u, transform, like, support, counts):
    """ln L at unit-cube point u: -inf outside the box's limits or the support, else the
    fast ln L, whose +inf (a failed quadrature) is counted in counts[1] and returned as -inf;
    every fast ln L call counts in counts[4]."""
    lo, width, center, basis_t, direct, limit_index, limit_lo, limit_hi = transform
    theta = box_theta(lo + u * width, center, basis_t, direct)
    if outside_limits(theta, limit_index, limit_lo, limit_hi) or not in_support(theta, support):
        return -np.inf
    counts[4] += 1
    value = _fast_lnl(theta, *like)
    if value == np.inf:
        counts[1] += 1
        return -np.inf
    return value


@njit(cache=True, error_model="numpy")
def _slice(u, direction, periodic, loglstar, transform, like, support, counts):
    """One slice from u along ``direction`` (stepping out, then shrinkage). Returns (new u,
    its ln L, expansions, contractions); u is not changed."""
    n = u.size
    shift = np.empty(periodic.size)
    base = u.copy()
    for k in range(periodic.size):
        shift[k] = np.random.random()
        base[periodic[k]] = (base[periodic[k]] - shift[k]) % 1.0
    rand0 = np.random.random()
    length = math.sqrt(np.sum(direction * direction))
    longest = math.sqrt(n) / 2.0
    step = direction / (length / longest) if length > longest else direction.copy()
    trial = np.empty(n)

    def at(x):  # the point base + x step with the periodic origin shifted back, and its ln L
        counts[0] += 1  # dynesty counts points outside the cube too
        inside = True
        for k in range(n):
            trial[k] = base[k] + x * step[k]
            inside = inside and 0.0 < trial[k] < 1.0
        if not inside:
            return -np.inf
        for k in range(periodic.size):
            trial[periodic[k]] = (trial[periodic[k]] + shift[k]) % 1.0
        return _box_lnl(trial, transform, like, support, counts)

    left, right = -rand0, 1.0 - rand0
    n_expand = n_contract = 0
    while at(left) > loglstar:
        left -= 1.0
        n_expand += 1
    while at(right) > loglstar:
        right += 1.0
        n_expand += 1
    while True:
        x = left + np.random.random() * (right - left)
        value = at(x)
        n_contract += 1
        if value > loglstar:
            return trial.copy(), value, n_expand, n_contract
        if x < 0.0:
            left = x
        elif x > 0.0:
            right = x
        else:  # dynesty raises here too: the interval has shrunk onto the start
            return trial.copy(), np.nan, n_expand, n_contract


# the move's outcomes
DONE, DOUBLING, STUCK = 0, 1, 2


@njit(cache=True, error_model="numpy")
def _move(u, loglstar, axes, scale, slices, max_expand, seed, periodic, transform, like,
          support):
    """``slices`` slices from u along random directions of ``axes`` x ``scale``. Returns (u,
    ln L, slices done, outcome, counts: [points (dynesty's calls), failed quadratures,
    expansions, contractions, fast ln L calls]): DOUBLING after a slice stepped out more
    than ``max_expand`` times (the caller does the rest with doubling), STUCK if a slice
    shrank onto its start."""
    np.random.seed(seed)
    n = u.size
    counts = np.zeros(5, np.int64)
    value = np.nan
    for s in range(slices):
        d = np.empty(n)
        for k in range(n):
            d[k] = np.random.standard_normal()
        d /= math.sqrt(np.sum(d * d))
        direction = (axes @ d) * scale
        u, value, n_expand, n_contract = _slice(u, direction, periodic, loglstar, transform,
                                                like, support, counts)
        counts[2] += n_expand
        counts[3] += n_contract
        if not math.isfinite(value):
            return u, value, s + 1, STUCK, counts
        if n_expand > max_expand:
            return u, value, s + 1, DOUBLING, counts
    return u, value, slices, DONE, counts


class CompiledRSlice(RSliceSampler):
    """dynesty's 'rslice' move, compiled (module docstring), for a ``sampling.Posterior``
    whose ln L is a ``likelihood.FastLikelihood``, bare or restricted to a support box
    (``slices.InsideBox``): ``problem`` = that Posterior. The fast ln L's
    ``n_calls`` and ``n_failed`` count the move's calls as its own calls would.
    ``max_expand``: the expansions of one slice beyond which the move switches to doubling
    (dynesty's 1000; smaller in the tests, to take that path)."""

    def __init__(self, problem=None, max_expand=MAX_EXPAND, **kwargs):
        super().__init__(problem=problem, max_expand=max_expand, **kwargs)
        self.sampler_kwargs["problem"] = problem
        self.sampler_kwargs["max_expand"] = int(max_expand)

    @staticmethod
    def sample(args):
        kwargs = args.kwargs
        if kwargs.get("slice_doubling"):  # dynesty's own move from here on
            return RSliceSampler.sample(args)
        post, slices = kwargs["problem"], int(kwargs["slices"])
        fast, support = post.compiled_parts
        periodic = kwargs.get("periodic")
        rstate = get_random_generator(args.rseed)
        seed = int(rstate.integers(2**32))
        u, logl, done, outcome, counts = _move(
            np.array(args.u, float), float(args.loglstar), np.ascontiguousarray(args.axes, float),
            float(args.scale), slices, kwargs["max_expand"], seed,
            np.asarray(periodic if periodic is not None else [], np.int64), post.transform,
            fast.args, support)
        fast.n_calls += int(counts[4])
        fast.n_failed += int(counts[1])
        if outcome == STUCK:
            raise RuntimeError(f"rslice: a slice shrank onto its start (u = {u}, ln L* = "
                               f"{args.loglstar})")
        ncalls, n_expand, n_contract = (int(c) for c in (counts[0], counts[2], counts[3]))
        if outcome == DOUBLING:  # the rest with Neal's doubling, in dynesty's code
            for _ in range(slices - done):
                d = rstate.standard_normal(size=u.size)
                direction = args.axes @ (d / np.linalg.norm(d)) * args.scale
                u, _, logl, nc, ne, nk, _ = generic_slice_step(
                    u, direction, periodic, args.loglstar, args.loglikelihood,
                    args.prior_transform, True, [], rstate)
                ncalls, n_expand, n_contract = ncalls + nc, n_expand + ne, n_contract + nk
        return SamplerReturn(u=u, v=args.prior_transform(u), logl=logl, ncalls=ncalls,
                             evaluation_history=[],
                             tuning_info={"n_expand": n_expand, "n_contract": n_contract,
                                          "expansion_warning_set": outcome == DOUBLING},
                             proposal_stats={"n_expand": n_expand, "n_contract": n_contract})

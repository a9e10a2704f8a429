r"""Nested sampling of a model's posterior with dynesty, in prior boxes tested for containment.

**Prior.** Uniform over a box in sampling coordinates x = (z, d):

* z: the model's fitted parameters in the whitened coordinates of its fit
  (``fit_{model}.nc``): theta = theta_best + B z, where the columns of B are the Fisher
  matrix's whitened directions scaled by their line widths (where ln L has fallen by 1/2).
  In z the posterior is close to a unit ball, whatever the degeneracies of theta (case 1's
  masses and r0 correlate to 1 - 1e-10), so dynesty's ellipsoids and slices work in a
  well-conditioned space. The box is z_k in [-w, w], w = ``default_width_sigma``: in theta a
  parallelepiped aligned with the degeneracies.
* d: parameters with explicit [lower, upper] bounds in the config (left out of the fit, e.g.
  case 3's spin orientation), sampled as they are; an azimuth whose bounds span the full
  circle is periodic to dynesty.

The prior is truncated at the physical limits (``parameters.physical_limits``: a inside the
flux table, |cos| <= 1, D_L > 0, and the reference prior of A and n): outside them ln L =
-inf. Such a limit is *hard*: the posterior may pile up there.

**Rescaling by the pilot** (``edge.pilot_rescale``). The Fisher matrix can misjudge a
direction's width up to nine times (the pilot's sd of case2's z11: 5.3; of case 3's z5:
6.2), and then the edge test widens that bound round after round, each a full run. With it,
each column of B is multiplied by the pilot's posterior sd of its z, so that the full rounds
sample y_k = z_k / sd_k in [-w, w], extended to the pilot's quantiles as below. Only the
widths are taken from the pilot: its covariance, whitened in full (a Cholesky factor), put
the box's thin directions along the pilot's noise, and two of the eight default posteriors
still touched after four rounds.

**Edge test** (``sample_with_edge_test``). After a run, a coordinate whose posterior puts more
than ``share`` of its mass within ``band`` x (box width) of a soft bound, or (``peak_share``) a
density there above peak_share x its marginal's peak, has that bound moved
``widen`` times further from the best fit, and the run is repeated in the new box, for at
most ``max_rounds`` rounds. Where neither criterion fires, the face test (``face_tail``,
``face_maxima``) moves a bound on whose face of the box ln L comes within ``face_lnl_drop``
of its maximum: a ridge that curves out of the box. Every round's box, edge fractions, face
maxima, ln Z and cost are kept; a posterior still touching after the last round is flagged
(``contained = False``).

**Checkpoints.** Each round checkpoints every ``checkpoint_every`` seconds to
``<dir>/round<k>-<digest>.pkl``, where the digest hashes the job's identity (``job_identity``:
its params and the content of its input files, code included), the sampler settings, the seed
and the round's box and limits. A rerun resumes only a checkpoint with its own digest, says so,
and removes any other (stale) checkpoint, saying that it starts fresh. A
resumed run gives the same samples and ln Z as an uninterrupted one with the same seed:
dynesty restores its random state, and the call cap is what was left of it.
"""

import glob
import hashlib
import json
import logging
import os
import time
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from .likelihood import FastLikelihood
from .parameters import PARAMETERS, PERIODIC, TWO_PI, UNITS
from .rslice import NO_SUPPORT, CompiledRSlice, box_theta, outside_limits

SAMPLER_KEYS = ("nlive", "bound", "sample", "dlogz", "walks", "maxcall")


@dataclass(frozen=True)
class Box:
    """A uniform prior: theta = center + basis @ z (z over ``white``), theta[direct] = d,
    x = (z, d) in [lower, upper], ``fixed`` parameters (index, value) not sampled, and theta
    truncated at ``limits`` (name -> (lo, hi)). ``hard_lower``/``hard_upper`` mark bounds of
    x that sit on a physical limit (the edge test leaves them)."""

    center: np.ndarray  # 12
    basis: np.ndarray  # 12 x n_white
    white: tuple
    direct: tuple
    lower: np.ndarray  # n_white + n_direct
    upper: np.ndarray
    hard_lower: np.ndarray
    hard_upper: np.ndarray
    fixed: tuple = ()
    limits: tuple = ()  # ((name, lo, hi), ...)

    @property
    def coordinates(self):
        return [f"z{k}" for k in range(len(self.white))] + [PARAMETERS[i] for i in self.direct]

    @property
    def free(self):
        return sorted(self.white + self.direct)

    @property
    def names(self):
        return [PARAMETERS[i] for i in self.free]

    @property
    def periodic(self):
        """Indices among x of azimuths sampled directly over the full circle."""
        nw = len(self.white)
        out = [nw + k for k, i in enumerate(self.direct) if PARAMETERS[i] in PERIODIC
               and np.isclose(self.upper[nw + k] - self.lower[nw + k], TWO_PI)]
        return out or None

    def theta(self, x):
        """The 12-vector of sampling coordinates x (one point or an array of points)."""
        x = np.atleast_2d(x)
        nw = len(self.white)
        out = np.repeat(self.center[None, :], x.shape[0], axis=0)
        out += x[:, :nw] @ self.basis.T
        out[:, list(self.direct)] = x[:, nw:]
        return out

    def coordinates_of(self, theta):
        """The sampling coordinates x of a 12-vector theta (the inverse of ``theta``)."""
        white = list(self.white)
        z = np.linalg.solve(self.basis[white, :], (np.asarray(theta) - self.center)[white])
        return np.concatenate([z, np.asarray(theta)[list(self.direct)]])

    def wrapped(self, theta):
        """theta (one 12-vector or rows of them) with each azimuth the box samples over its
        full circle taken into the box's own period."""
        out = np.array(theta, float)
        nw = len(self.white)
        for k in self.periodic or ():
            i, lo = self.direct[k - nw], self.lower[k]
            out[..., i] = lo + (out[..., i] - lo) % TWO_PI
        return out

    def contains(self, theta):
        """theta inside the box and its limits (the support of the box's prior); an azimuth
        sampled over its full circle is taken modulo 2 pi."""
        x = self.coordinates_of(self.wrapped(theta))
        return bool(np.all((x >= self.lower) & (x <= self.upper))) and self.inside_limits(theta)

    def missed(self, theta):
        """{sampling coordinate: (its value at theta, lower, upper)} of the bounds theta lies
        beyond (empty if ``contains``, physical limits aside)."""
        x = self.coordinates_of(self.wrapped(theta))
        return {name: (float(v), float(lo), float(hi))
                for name, v, lo, hi in zip(self.coordinates, x, self.lower, self.upper)
                if not lo <= v <= hi}

    def inside_limits(self, theta):
        return all(lo <= theta[PARAMETERS.index(name)] <= hi for name, lo, hi in self.limits)

    @property
    def log_volume(self):
        """ln of the box's volume in theta over the free parameters (in their units): the
        parallelepiped's |det B| times the widths of x (physical truncation not removed:
        ln Z + log_volume = ln int L dtheta either way)."""
        widths = np.sum(np.log(self.upper - self.lower))
        if not self.white:
            return float(widths)
        sub = self.basis[list(self.white), :]
        return float(np.linalg.slogdet(sub)[1] + widths)

    def log_volume_of(self, names):
        """ln of the volume of the named parameters' own ranges (direct coordinates only)."""
        out = 0.0
        for name in names:
            k = len(self.white) + self.direct.index(PARAMETERS.index(name))
            out += np.log(self.upper[k] - self.lower[k])
        return float(out)

    def extent(self):
        """(lower, upper) of each of the 12 parameters over the box (its projection)."""
        nw = len(self.white)
        half = 0.5 * (self.upper[:nw] - self.lower[:nw])
        mid = 0.5 * (self.upper[:nw] + self.lower[:nw])
        c = self.center + self.basis @ mid
        r = np.abs(self.basis) @ half
        lo, hi = c - r, c + r
        for k, i in enumerate(self.direct):
            lo[i], hi[i] = self.lower[nw + k], self.upper[nw + k]
        for i, v in self.fixed:
            lo[i] = hi[i] = v
        return lo, hi


def final_box(ds):
    """The last round's Box of a stored posterior (``posterior_dataset``): its centre (the
    best fit, and the fixed parameters' values), basis, bounds and hard bounds; the physical
    limits are not stored, so ``contains`` tests the box alone."""
    white = [PARAMETERS.index(p) for p in json.loads(ds.attrs["whitened_parameters"])]
    direct = [PARAMETERS.index(p) for p in json.loads(ds.attrs["direct_parameters"])]
    fixed = tuple((PARAMETERS.index(p), float(v))
                  for p, v in json.loads(ds.attrs["fixed_parameters"]).items())
    free = [PARAMETERS.index(str(p)) for p in ds["parameter"].values]
    center, basis = np.zeros(len(PARAMETERS)), np.zeros((len(PARAMETERS), len(white)))
    center[free] = ds["best_fit"].values
    basis[free] = ds["box_basis"].values
    for i, v in fixed:
        center[i] = v
    last = {k: ds[f"round_{k}"].values[-1] for k in ("lower", "upper", "hard_lower",
                                                     "hard_upper")}
    return Box(center, basis, tuple(white), tuple(direct), last["lower"], last["upper"],
               last["hard_lower"].astype(bool), last["hard_upper"].astype(bool), fixed)


def scaled_basis(white, whitening_basis, line_width, box_floor):
    """The basis (12 x n) of a box over the parameter indices ``white``: the fit's whitened
    directions, each scaled to its line width (mean of its two sides) but not below
    ``box_floor`` (along a curved degeneracy the posterior reaches beyond its straight-line
    width)."""
    basis = np.zeros((len(PARAMETERS), len(white)))
    basis[list(white)] = whitening_basis * np.maximum(np.mean(line_width, axis=1), box_floor)
    return basis


def fit_box_basis(fit, box_floor):
    """(best fit, injection, whitened parameter indices, basis 12 x n, Fisher sigma) of a
    ``fit_{model}.nc`` dataset (``scaled_basis``). The box of every posterior
    (``sampling.initial_box``)."""
    white = [PARAMETERS.index(p) for p in fit["parameter"].values]
    basis = scaled_basis(white, fit["whitening_basis"].values, fit["line_width"].values,
                         box_floor)
    sigma = np.full(len(PARAMETERS), np.nan)
    sigma[white] = fit["sigma"].values
    return fit["theta_best"].values, fit["theta_injection"].values, white, basis, sigma


def initial_box(center, basis, white, spec, limits, fixed=None):
    """The first box around ``center`` (12-vector): ``basis`` (12 x len(white)) the scaled
    whitened directions of the fit over the parameter indices ``white``; ``spec`` the merged
    prior config (``default_width_sigma``: the half-width in z; ``<name>: [lo, hi]`` for
    parameters sampled directly); ``limits`` the hard limits of theta."""
    fixed = dict(fixed or {})
    w = spec.get("default_width_sigma", 8.0)
    white = tuple(white)
    direct = tuple(sorted(PARAMETERS.index(n) for n, v in spec.items()
                          if isinstance(v, (list, tuple)) and PARAMETERS.index(n) not in fixed))
    if set(white) & set(direct):
        raise ValueError("a parameter with explicit bounds cannot also be in the fit's basis")
    missing = [PARAMETERS[i] for i in range(len(PARAMETERS))
               if i not in fixed and i not in white and i not in direct]
    if missing:
        raise ValueError(f"config key sampler.priors.{missing[0]} (or cases.<case>.priors."
                         f"{missing[0]}): {missing} are neither fitted nor given explicit "
                         "bounds [lower, upper]")
    lo = [-w] * len(white)
    hi = [w] * len(white)
    hard_lo, hard_hi = [False] * len(white), [False] * len(white)
    for i in direct:
        name = PARAMETERS[i]
        a, b = spec[name]
        p_lo, p_hi = limits.get(name, (-np.inf, np.inf))
        if name in PERIODIC and b - a >= TWO_PI * (1 - 1e-12):
            a, b, ha, hb = a, a + TWO_PI, True, True
        else:
            ha, hb = a <= p_lo, b >= p_hi
            a, b = max(a, p_lo), min(b, p_hi)
        lo.append(a), hi.append(b), hard_lo.append(ha), hard_hi.append(hb)
    theta0 = np.asarray(center, float).copy()
    for i, v in fixed.items():
        theta0[i] = v
    lim = tuple((n, float(a), float(b)) for n, (a, b) in limits.items() if n not in PERIODIC)
    # a whitened azimuth cannot wrap: one period about the best fit, or a wide box would hold
    # the posterior's copies 2 pi apart and count them in ln Z
    lim += tuple((PARAMETERS[i], float(theta0[i] - np.pi), float(theta0[i] + np.pi))
                 for i in white if PARAMETERS[i] in PERIODIC)
    return Box(theta0, np.asarray(basis, float), white, direct, np.array(lo, float),
               np.array(hi, float), np.array(hard_lo), np.array(hard_hi),
               tuple(sorted(fixed.items())), lim)


def edge_fractions(x, weights, box, band):
    """(lower, upper, peak): per sampling coordinate, the posterior mass within band x (box
    width) of each bound, and the mass of the densest of the 1 / band bins of that width (the
    marginal's peak on the same scale); ``x`` are samples of the coordinates, ``weights`` sum
    to 1."""
    width = box.upper - box.lower
    bins = max(int(round(1.0 / band)), 1)
    peak = np.array([np.histogram(x[:, k], bins=bins, range=(box.lower[k], box.upper[k]),
                                  weights=weights)[0].max() for k in range(x.shape[1])])
    return (weights @ (x - box.lower < band * width), weights @ (box.upper - x < band * width),
            peak)


def touching(box, fractions, share, peak_share=None):
    """[(coordinate, 'lower'|'upper', fraction)] of soft bounds holding more than ``share`` of
    the mass in their band, or (``peak_share``) a density there above peak_share x the
    marginal's peak: a heavy tail cut by the box can hold much mass beyond a bound and little
    in its band (case2_analytic at n = 4: 30% beyond, 0.7% in the band, density 15% of
    the peak)."""
    out = []
    peak = fractions[2] if peak_share else None
    for k, name in enumerate(box.coordinates):
        for side, frac, hard in (("lower", fractions[0][k], box.hard_lower[k]),
                                 ("upper", fractions[1][k], box.hard_upper[k])):
            if not hard and (frac > share or (peak_share and frac > peak_share * peak[k])):
                out.append((name, side, float(frac)))
    return out


def face_lnl_drop(tail):
    """ln L_max - ln L on a box face beyond which a Gaussian posterior holds ``tail`` of its
    mass: z^2 / 2 at the face z = Phi^-1(1 - tail) sigma from the peak (along its normal the
    Gaussian's profile and marginal agree, whatever the dimension; 4.77 for 1e-3)."""
    from scipy.stats import norm

    return 0.5 * float(norm.isf(tail)) ** 2


# Face-search starts: the samples nearest each face, put on it, and the best of them by ln L.
# On coverage injection 1's slice (100 live points, 1886 samples) the searches from the
# fit and from the best sample within the band ended 17 below the samples' maximum on the
# face z10 lower, where the posterior's ridge leaves the box; two of the three best of the
# 100 nearest samples, put on the face (distance ranks 22 and 36, ln L ranks 1228 and 1245:
# samples far out in the other coordinates), climbed to 0.8 above it (2026-12-21).
FACE_NEAREST, FACE_STARTS = 100, 3


def nearest_on_face(post, samples, k, bound, nearest=FACE_NEAREST):
    """(indices of the ``nearest`` samples to the face where box coordinate k = ``bound``,
    those samples put on the face (the others clipped into the box), ln L there)."""
    near = np.argsort(np.abs(samples[:, k] - bound))[:nearest]
    on_face = np.clip(samples[near], post.box.lower, post.box.upper)
    on_face[:, k] = bound
    return near, on_face, np.array([post.loglike(x) for x in on_face])


def face_maxima(post, samples, logl, floor, maxiter=40, nearest=FACE_NEAREST,
                starts=FACE_STARTS):
    """[(coordinate, side, ln L)] per soft bound of ``post.box``: the highest ln L found on
    that face of the box (the coordinate at its bound, the others inside the box) by L-BFGS-B
    from 1 + ``starts`` points on the face: the best fit (z = 0, direct coordinates at the
    middle of their range), and the ``starts`` best by ln L of the ``nearest`` samples to the
    face in that coordinate, each put on the face. A search stops once ln L exceeds ``floor``
    (inf: full searches). The mass tests (``touching``) miss a thin ridge that curves out of
    the box through its faces: along it ln L stays near its maximum while little mass lies
    in any one coordinate's band. The searches are local, so a face's highest point can
    still lie elsewhere; the nearest samples, put on the face, are where the ridges that
    reach it show (FACE_NEAREST)."""
    from scipy.optimize import minimize

    box = post.box
    width = box.upper - box.lower
    finite = np.isfinite(logl)
    samples = samples[finite]
    # ln L relative to the samples' best: L-BFGS-B's stopping test is relative to |ln L|,
    # which is ~6e5 for noisy data
    ref = float(np.max(logl[finite]))
    center = np.clip(np.zeros(box.lower.size), box.lower, box.upper)
    nw = len(box.white)
    center[nw:] = 0.5 * (box.lower[nw:] + box.upper[nw:])
    out = []
    for k, name in enumerate(box.coordinates):
        rest = [j for j in range(box.lower.size) if j != k]
        for side, bound, hard in (("lower", box.lower[k], box.hard_lower[k]),
                                  ("upper", box.upper[k], box.hard_upper[k])):
            if hard:
                continue
            _, on_face, values = nearest_on_face(post, samples, k, bound, nearest)
            values = values - ref
            best = float(np.max(values, initial=-np.inf))
            ranked = [on_face[j] for j in np.argsort(-values)[:starts] if np.isfinite(values[j])]
            for start in [center] + ranked:
                if best > floor - ref:
                    break
                start = start.copy()
                start[k] = bound

                def neg(y, x=start):
                    x = x.copy()
                    x[rest] = y
                    v = post.loglike(x) - ref
                    return -v if np.isfinite(v) else 1e30

                def stop(intermediate_result):
                    if -intermediate_result.fun > floor - ref:
                        raise StopIteration

                r = minimize(neg, start[rest], method="L-BFGS-B", callback=stop,
                             bounds=list(zip(box.lower[rest], box.upper[rest])),
                             options={"eps": 1e-4 * np.min(width), "maxiter": maxiter})
                best = max(best, -float(r.fun))
            out.append((name, side, ref + best))
    return out


def widen(box, touched, factor, limits, center, reach=None):
    """The box with each touched bound moved ``factor`` times further from the best fit (z = 0,
    or ``center`` for direct coordinates), clipped to the physical limits (then hard) and,
    given ``reach`` (as in ``sample_with_edge_test``), to where the support ends along it."""
    lo, hi = box.lower.copy(), box.upper.copy()
    hard_lo, hard_hi = box.hard_lower.copy(), box.hard_upper.copy()
    coords = box.coordinates
    nw = len(box.white)
    for name, side, _ in touched:
        k = coords.index(name)
        c = 0.0 if k < nw else center[box.direct[k - nw]]
        p_lo, p_hi = (-np.inf, np.inf) if k < nw or name in PERIODIC else limits.get(
            name, (-np.inf, np.inf))
        if side == "lower":
            lo[k] = c - factor * (c - lo[k])
            if lo[k] <= p_lo:
                lo[k], hard_lo[k] = p_lo, True
        else:
            hi[k] = c + factor * (hi[k] - c)
            if hi[k] >= p_hi:
                hi[k], hard_hi[k] = p_hi, True
        if k >= nw and name in PERIODIC and hi[k] - lo[k] >= TWO_PI:
            mid = 0.5 * (hi[k] + lo[k])
            lo[k], hi[k] = mid - np.pi, mid + np.pi
            hard_lo[k] = hard_hi[k] = True
    out = replace(box, lower=lo, upper=hi, hard_lower=hard_lo, hard_upper=hard_hi)
    if reach is None:
        return out
    # clipped in the widened box: the others' new bounds can take the support farther out
    lo, hi = lo.copy(), hi.copy()
    for name, side, _ in touched:
        k = coords.index(name)
        end_lo, end_hi = reach(out, k)
        if side == "lower":
            lo[k] = np.fmax(lo[k], end_lo)  # NaN (no support within the others): unclipped
        else:
            hi[k] = np.fmin(hi[k], end_hi)
    return replace(out, lower=lo, upper=hi)


def support_ends(box, touched, reach, rtol=1e-6):
    """(bounds still touched, bounds at the support's end) of the touched soft bounds: beyond
    a bound that ``reach(box, k)`` (the support's extent along coordinate k within the box's
    other bounds) puts within rtol x width of the support's end, no point of the support
    lies, so the box cuts nothing there however much mass presses on it."""
    keep, ended = [], []
    for name, side, frac in touched:
        k = box.coordinates.index(name)
        end_lo, end_hi = reach(box, k)
        tol = rtol * (box.upper[k] - box.lower[k])
        at_end = (box.lower[k] <= end_lo + tol) if side == "lower" else (
            box.upper[k] >= end_hi - tol)
        (ended if at_end else keep).append((name, side, frac))
    return keep, ended


class Posterior:
    """Prior transform and ln L over a box's sampling coordinates (picklable). ``transform``
    bundles the box for the compiled move (``rslice``): (lower, width, center, B^T, direct
    indices, limit indices, limit lows, limit highs)."""

    def __init__(self, like, box):
        self.like, self.box = like, box
        self.lo, self.width = box.lower, box.upper - box.lower
        limits = box.limits
        self.transform = (np.asarray(self.lo, float), np.asarray(self.width, float),
                          np.asarray(box.center, float), np.ascontiguousarray(box.basis.T, float),
                          np.array(box.direct, np.int64),
                          np.array([PARAMETERS.index(n) for n, _, _ in limits], np.int64),
                          np.array([lo for _, lo, _ in limits], float),
                          np.array([hi for _, _, hi in limits], float))

    @property
    def ndim(self):
        return self.lo.size

    @cached_property
    def compiled_parts(self):
        """(FastLikelihood, support bundle) that the compiled slice move evaluates
        (``rslice``): the ln L itself if it is the fast one, or what its own
        ``compiled_parts`` gives (``slices.InsideBox``); None for any other ln L."""
        if type(self.like) is FastLikelihood:
            return self.like, NO_SUPPORT
        parts = getattr(self.like, "compiled_parts", None)
        return parts() if parts is not None else None

    @property
    def compiled(self):
        """True if the whole slice move can run compiled."""
        return self.compiled_parts is not None

    def prior_transform(self, u):
        return self.lo + u * self.width

    def loglike(self, x):
        _, _, center, basis_t, direct, index, lower, upper = self.transform
        theta = box_theta(x, center, basis_t, direct)
        if outside_limits(theta, index, lower, upper):
            return -np.inf
        return self.like(theta)


def job_identity(params, inputs, **extra):
    """What a job's checkpoints belong to: its params (every config value its rule reads,
    ``emrigas.dag``), the sha256 of each input file's content (the package modules the rule
    runs included) and ``extra`` (its wildcards). An edit to any of them between an
    interruption and the rerun makes the checkpoints stale instead of resumed; a file rewritten
    with the same bytes does not. ``params`` and ``inputs`` are name -> value mappings
    (Snakemake's, or dicts); an input's value is a path or a list of paths."""
    def sha256(path):
        with open(path, "rb") as fh:
            return hashlib.sha256(fh.read()).hexdigest()

    files = {name: [sha256(p) for p in ([paths] if isinstance(paths, str) else paths)]
             for name, paths in inputs.items()}
    return {"params": dict(params.items()), "inputs": files, **extra}


def digest(identity):
    """Hex sha256 of a JSON-serialisable identity (sorted keys, floats exact)."""
    text = json.dumps(identity, sort_keys=True, default=lambda v: np.asarray(v).tolist())
    return hashlib.sha256(text.encode()).hexdigest()


def run(post, settings, checkpoint, seed=0, checkpoint_every=60.0, log=None):
    """Run or resume one dynesty static run; returns (results, info).

    ``checkpoint`` is the file of *this* run (its name carries the run's digest, see
    ``checkpoint_for``): if it exists the run resumes from it, with the call cap reduced by
    the calls already made so that it stops where an uninterrupted run would. The caller
    removes the file once its outputs are written.
    """
    import dynesty

    log = log or logging.getLogger(__name__)
    kw = {"slices" if settings["sample"] in ("slice", "rslice") else "walks": settings["walks"]} \
        if "walks" in settings else {}
    t0 = time.perf_counter()
    resumed = os.path.exists(checkpoint)
    maxcall = settings.get("maxcall")
    if resumed:
        sampler = dynesty.NestedSampler.restore(checkpoint)
        done = int(np.sum(sampler.saved_run["nc"]))
        log.info("resuming from checkpoint %s (%d iterations, %d calls done)", checkpoint,
                 sampler.it - 1, done)
        if maxcall is not None:
            maxcall = max(maxcall - done, 0)
    else:
        sample = settings["sample"]
        if sample == "rslice" and post.compiled:  # the same move, compiled (``rslice``)
            sample = CompiledRSlice(problem=post, slices=kw.pop("slices", 3 + post.ndim))
        sampler = dynesty.NestedSampler(
            post.loglike, post.prior_transform, post.ndim, nlive=settings["nlive"],
            bound=settings["bound"], sample=sample, periodic=post.box.periodic,
            rstate=np.random.default_rng(seed), **kw)
    sampler.run_nested(dlogz=settings["dlogz"], maxcall=maxcall, checkpoint_file=checkpoint,
                       checkpoint_every=checkpoint_every, resume=resumed, print_progress=True,
                       print_func=ProgressLog(log, settings["dlogz"], checkpoint))
    res = sampler.results
    info = {"wall_time_s": time.perf_counter() - t0, "resumed": resumed,
            "n_likelihood_calls": int(np.sum(res["ncall"]))}
    info["stopped_by_maxcall"] = settings.get("maxcall") is not None and \
        info["n_likelihood_calls"] >= settings["maxcall"]
    if info["stopped_by_maxcall"]:
        log.warning("stopped by sampler.maxcall = %d before dlogz < %g: this posterior is not "
                    "converged", settings["maxcall"], settings["dlogz"])
    return res, info


class ProgressLog:
    """dynesty print_func: a line to the rule's log every ``every_s`` seconds with what is
    left to do, estimated from the recent rate at which ln(dlogz) falls with iterations and
    the calls per second, and a line for every checkpoint dynesty has written."""

    def __init__(self, log, dlogz_stop, checkpoint, every_s=10.0):
        self.log, self.stop, self.every, self.checkpoint = log, dlogz_stop, every_s, checkpoint
        self.t0 = self.last = time.perf_counter()
        self.last_ck = os.path.getmtime(checkpoint) if os.path.exists(checkpoint) else None
        self.history = []

    def __call__(self, results, niter, ncall, dlogz=None, add_live_it=None, **_):
        now = time.perf_counter()
        if add_live_it is not None or now - self.last < self.every:
            return
        self.last = now
        delta = float(results.delta_logz)
        self.history.append((now, niter, ncall, np.log(max(delta, 1e-300))))
        rate = ncall / max(now - self.t0, 1e-9)
        eta = ""
        if len(self.history) >= 3:  # ln(delta_logz) falls ~linearly in iterations late on
            (_, i0, c0, l0), (_, i1, c1, l1) = self.history[-3], self.history[-1]
            slope = (l1 - l0) / max(i1 - i0, 1)
            if slope < 0 and delta > self.stop:
                left = (np.log(self.stop) - l1) / slope
                calls_left = left * (c1 - c0) / max(i1 - i0, 1)
                eta = (f"; about {left:.0f} iterations, {calls_left:.3g} calls, "
                       f"{calls_left / rate / 60:.1f} min left")
        self.log.info("iteration %d, %d calls (%.0f/s), ln L* %.3f, ln Z %.3f, "
                      "dlogz %.3g (stop at %.3g)%s", niter, ncall, rate, results.loglstar,
                      results.logz, delta, self.stop, eta)
        if os.path.exists(self.checkpoint):
            mtime = os.path.getmtime(self.checkpoint)
            if mtime != self.last_ck:
                self.last_ck = mtime
                self.log.info("checkpoint written: %s (iteration %d)", self.checkpoint, niter)


def checkpoint_for(directory, round_index, run_digest, log=None):
    """This round's checkpoint path; other checkpoints of the round are stale: removed."""
    os.makedirs(directory, exist_ok=True)
    path = os.path.join(directory, f"round{round_index}-{run_digest[:20]}.pkl")
    for other in glob.glob(os.path.join(directory, f"round{round_index}-*.pkl")):
        if other != path:
            os.remove(other)
            if log:
                log.info("removed stale checkpoint %s (made from other inputs, settings or "
                         "seed); starting round %d fresh", other, round_index)
    return path


def weights_of(res):
    w = np.exp(res["logwt"] - res["logz"][-1])
    return w / w.sum()


def trapezoid_weights(x):
    """The trapezoid rule's weights of the grid x (increasing)."""
    half = 0.5 * np.diff(np.asarray(x, float))
    return np.concatenate([half, [0.0]]) + np.concatenate([[0.0], half])


def marginal_on_grid(x, ln_z, ln_z_err, probs=(0.05, 0.5, 0.95)):
    """One parameter's marginal from evidences at fixed values of it: ln Z(x_k) = ln int L
    dtheta' over the other parameters at each grid value x_k (increasing), with nested
    sampling's errors. Z is taken linear between grid points (the trapezoid rule), so the CDF
    is quadratic in each interval. Returns (ln int Z dx, its error from the independent errors
    of the ln Z(x_k), the x at each of ``probs``)."""
    x, ln_z, err = (np.asarray(v, float) for v in (x, ln_z, ln_z_err))
    if x.size < 2 or not (x.shape == ln_z.shape == err.shape and np.all(np.diff(x) > 0)):
        raise ValueError("marginal_on_grid: need >= 2 strictly increasing grid values, each "
                         "with its ln Z and error")
    z = np.exp(ln_z - ln_z.max())
    half = 0.5 * np.diff(x)
    w = trapezoid_weights(x)
    total = w @ z
    cum = np.concatenate([[0.0], np.cumsum(half * (z[1:] + z[:-1]))])
    quantiles = []
    for p in probs:
        k = min(int(np.searchsorted(cum, p * total, side="right")) - 1, x.size - 2)
        need, z0 = p * total - cum[k], z[k]
        slope = (z[k + 1] - z0) / (x[k + 1] - x[k])
        # the root of z0 u + slope u^2 / 2 = need, written without cancellation
        quantiles.append(float(x[k] + 2.0 * need / (z0 + np.sqrt(z0 * z0 + 2.0 * slope * need))))
    return (float(ln_z.max() + np.log(total)), float(np.sqrt(np.sum((w * z * err) ** 2)) / total),
            quantiles)


def pilot_scales(z, weights, min_ess_per_dim=5.0):
    """The weighted sd of each whitened coordinate in samples z (k x m), or None where it is
    not to be trusted (an effective sample size below ``min_ess_per_dim`` x m). In y_k =
    z_k / sd_k the sampled posterior has unit widths even where the Fisher matrix misjudged a
    direction's width."""
    if 1.0 / np.sum(weights**2) < min_ess_per_dim * z.shape[1]:
        return None
    return np.sqrt(weights @ (z - weights @ z) ** 2)


def pilot_box(box, edge, limits, center):
    """The box the pilot samples: ``box`` with every soft bound ``edge["pilot_widen"]`` times
    further from the best fit (``widen``)."""
    soft = [(name, side, 0.0) for k, name in enumerate(box.coordinates)
            for side, hard in (("lower", box.hard_lower[k]), ("upper", box.hard_upper[k]))
            if not hard]
    return widen(box, soft, edge["pilot_widen"], limits, center)


def _pilot(like, box, center, settings, edge, limits, checkpoint_dir, identity, seed,
           checkpoint_every, log, rounds):
    """Round 0: a run with ``pilot_nlive`` live points in the box with every soft bound
    ``pilot_widen`` times further out; each soft bound of the box is then moved out to the
    pilot's 0.1% (99.9%) quantile of that coordinate plus a quarter of its 0.1-99.9% span (never
    in, never beyond the pilot's box). A posterior that reaches beyond its Fisher box along a
    curved degeneracy is then contained by the first full round instead of by several. With
    ``edge["pilot_rescale"]`` the whitened coordinates are first rescaled to the pilot's
    widths (``pilot_scales``; module docstring) and their bounds set in the new ones."""
    from dynesty.utils import get_neff_from_logwt, quantile

    wide = pilot_box(box, edge, limits, center)
    pset = dict(settings, nlive=edge["pilot_nlive"])
    run_id = digest({"identity": identity, "settings": {s: pset[s] for s in SAMPLER_KEYS
                                                        if s in pset},
                     "seed": seed, "round": 0, "lower": wide.lower, "upper": wide.upper,
                     "basis": wide.basis, "center": wide.center,
                     "limits": wide.limits})
    ck = checkpoint_for(checkpoint_dir, 0, run_id, log)
    res, info = run(Posterior(like, wide), pset, ck, seed, checkpoint_every, log)
    w, ess = weights_of(res), get_neff_from_logwt(res["logwt"])
    x = res["samples"]
    lo, hi = box.lower.copy(), box.upper.copy()
    nw = len(box.white)
    scale = pilot_scales(x[:, :nw], w) if edge.get("pilot_rescale") and nw else None
    if scale is not None:
        log.info("pilot (effective sample size %.0f): posterior sd of the Fisher coordinates "
                 "z0..z%d: %s; the full rounds sample z_k / sd_k", ess, nw - 1,
                 " ".join(f"{v:.3g}" for v in scale))
        x = x.copy()
        x[:, :nw] /= scale
        box = replace(box, basis=box.basis * scale)
    elif edge.get("pilot_rescale") and nw:
        log.warning("pilot: too few effective samples (%.0f) for the widths of the %d "
                    "whitened coordinates; the Fisher box is kept", ess, nw)
    for k in range(lo.size):
        q_lo, q_hi = quantile(x[:, k], [0.001, 0.999], weights=w)
        margin = 0.25 * (q_hi - q_lo)
        # rescaled, [-w, w] can reach beyond the pilot's box: bounds then only move out
        a, b = (-np.inf, np.inf) if scale is not None and k < nw else (wide.lower[k],
                                                                         wide.upper[k])
        if not box.hard_lower[k]:
            lo[k] = max(a, min(lo[k], q_lo - margin))
        if not box.hard_upper[k]:
            hi[k] = min(b, max(hi[k], q_hi + margin))
    rounds.append({"box": wide, "fractions": edge_fractions(res["samples"], w, wide,
                                                            edge["band"]),
                   "touched": [], "checkpoint": ck, "logz": float(res["logz"][-1]),
                   "logzerr": float(res["logzerr"][-1]), "pilot": True, **info})
    moved = [f"{n} [{a:.3g}, {b:.3g}]" for n, a, b, a0, b0 in
             zip(box.coordinates, lo, hi, box.lower, box.upper) if a != a0 or b != b0]
    log.info("pilot (%d live points, %d calls, %.0f s) moved the bounds: %s", pset["nlive"],
             info["n_likelihood_calls"], info["wall_time_s"], ", ".join(moved) or "none")
    return replace(box, lower=lo, upper=hi)


def _face_test(post, res, box, frac, edge, log, k):
    """The face test of round k (``face_maxima``): the touched bounds as ``touching`` lists
    them, [(coordinate, side, ln L_max - ln L on the face)] and the ln L calls it made."""
    lmax = float(np.max(res["logl"]))
    drop = face_lnl_drop(edge["face_tail"])
    counted = _Counted(post)
    t0 = time.perf_counter()
    faces = [(n, s, lmax - v) for n, s, v in face_maxima(counted, res["samples"], res["logl"],
                                                          lmax - drop)]
    coords = box.coordinates
    touched = [(n, s, float(frac[0 if s == "lower" else 1][coords.index(n)]))
               for n, s, d in faces if d < drop]
    log.info("round %d face test (%d calls, %.0f s): ln L on the faces is lower than its "
             "maximum by %s; faces within %.2f of it (where a Gaussian holds %g of its mass "
             "beyond): %s", k, counted.calls, time.perf_counter() - t0,
             ", ".join(f"{n} {s} {d:.3g}" for n, s, d in faces) or "(no soft bound)", drop,
             edge["face_tail"], [t[:2] for t in touched] or "none")
    return touched, faces, counted.calls


class _Counted:
    """A Posterior's box and ln L, counting the calls."""

    def __init__(self, post):
        self.box, self.post, self.calls = post.box, post, 0

    def loglike(self, x):
        self.calls += 1
        return self.post.loglike(x)


def sample_with_edge_test(like, box, center, settings, edge, limits, checkpoint_dir, identity,
                          seed=0, checkpoint_every=60.0, log=None, reach=None, can_run=None):
    """Sample the posterior of ``like`` in ``box``, widening touched soft bounds and sampling
    again (module docstring). Returns (results, final box, rounds): ``rounds`` lists per round
    its box, edge fractions, touched bounds, ln Z, calls and wall time. ``reach(box, k)``:
    (lowest, highest) value of coordinate k on the support of ``like`` (where it is finite)
    within the box's other bounds, where a support smaller than the box ends its posterior
    (``support_ends``; None: no such support). ``can_run(box)``: whether dynesty can start in a
    widened box (where ln L is finite on too little of it, dynesty raises); where it cannot,
    the last run's result is returned, still touching."""
    log = log or logging.getLogger(__name__)
    rounds = []
    if edge.get("pilot_nlive"):
        box = _pilot(like, box, center, settings, edge, limits, checkpoint_dir, identity, seed,
                     checkpoint_every, log, rounds)
    for k in range(1, edge["max_rounds"] + 1):
        post = Posterior(like, box)
        run_id = digest({"identity": identity, "settings": {s: settings[s] for s in SAMPLER_KEYS
                                                            if s in settings},
                         "seed": seed, "round": k, "lower": box.lower, "upper": box.upper,
                         "basis": box.basis, "center": box.center,
                         "limits": box.limits})
        ck = checkpoint_for(checkpoint_dir, k, run_id, log)
        for name, a, b in zip(box.coordinates, box.lower, box.upper):
            log.info("round %d prior %s: [%.12g, %.12g]", k, name, a, b)
        res, info = run(post, settings, ck, seed, checkpoint_every, log)
        frac = edge_fractions(res["samples"], weights_of(res), box, edge["band"])
        touched, ended = touching(box, frac, edge["share"], edge.get("peak_share")), []
        if reach is not None and touched:
            touched, ended = support_ends(box, touched, reach)
        log.info("round %d: ln Z = %.3f +- %.3f, %d calls, %.0f s; bounds holding > %.3g of "
                 "the mass or a density > %s of the peak in their band (mass there): %s%s", k,
                 res["logz"][-1], res["logzerr"][-1], info["n_likelihood_calls"],
                 info["wall_time_s"], edge["share"], edge.get("peak_share", "(not tested)"),
                 touched or "none",
                 f"; at the support's end, so cutting nothing: {ended}" if ended else "")
        faces = []
        if not touched and edge.get("face_tail"):
            touched, faces, calls = _face_test(post, res, box, frac, edge, log, k)
            info["n_likelihood_calls"] += calls
            if reach is not None and touched:
                touched, ended = support_ends(box, touched, reach)
                if ended:
                    log.info("round %d: faces at the support's end, so cutting nothing: %s", k,
                             [t[:2] for t in ended])
        rounds.append({"box": box, "fractions": frac, "touched": touched, "faces": faces,
                       "checkpoint": ck, "logz": float(res["logz"][-1]),
                       "logzerr": float(res["logzerr"][-1]), **info})
        if not touched or k == edge["max_rounds"]:
            return res, box, rounds
        wider = widen(box, touched, edge["widen"], limits, center, reach)
        if can_run is not None and not can_run(wider):
            log.warning("round %d: its box widened at %s holds too little of the support for "
                        "dynesty to start; stopping with round %d's result, still touching",
                        k + 1, [t[:2] for t in touched], k)
            return res, box, rounds
        box = wider


SUMMARY_QUANTILES = {"q025": 0.025, "q05": 0.05, "q16": 0.16, "median": 0.5, "q84": 0.84,
                     "q95": 0.95, "q975": 0.975}


def weighted_summary(samples, weights, names, truth):
    """Per parameter the median and the 68%, 90% and 95% central intervals (dynesty's
    weighted quantiles of the raw samples), and whether truth lies inside the 90% one."""
    from dynesty.utils import quantile

    out = {}
    for k, name in enumerate(names):
        q = quantile(samples[:, k], list(SUMMARY_QUANTILES.values()), weights=weights)
        entry = {key: float(v) for key, v in zip(SUMMARY_QUANTILES, q)}
        entry.update(truth=float(truth[k]), truth_in_90=bool(entry["q05"] <= truth[k] <= entry["q95"]))
        out[name] = entry
    return out


def equal_weight(samples, weights, seed=0):
    """Equal-weight resample of weighted samples (dynesty's systematic resampling, seeded)."""
    from dynesty.utils import resample_equal

    return resample_equal(samples, weights, rstate=np.random.default_rng(seed))


def _face_drops(rounds, side):
    """(round, coordinate) array of each round's face test on one side (NaN: not tested)."""
    out = np.full((len(rounds), len(rounds[-1]["box"].coordinates)), np.nan)
    for r, rnd in enumerate(rounds):
        coords = rnd["box"].coordinates
        for name, s, drop in rnd.get("faces", ()):
            if s == side:
                out[r, coords.index(name)] = drop
    return out


def posterior_dataset(res, box, rounds, truth, best, fisher_sigma, settings, edge, attrs,
                      seed=0):
    """xarray Dataset of a posterior: equal-weight and raw weighted samples of the free
    parameters with units, the box of every round (in the sampling coordinates, with the
    basis, and its extent in each parameter) with its edge fractions, ln Z, the summary."""
    import xarray as xr
    from dynesty.utils import get_neff_from_logwt

    free, names = box.free, box.names
    w = weights_of(res)
    theta = box.theta(res["samples"])[:, free]
    eq = equal_weight(theta, w, seed)
    summ = weighted_summary(theta, w, names, truth[free])
    mean = w @ theta
    sd = np.sqrt(w @ (theta - mean) ** 2)
    units = [UNITS[i] for i in free]
    coords = box.coordinates
    last = rounds[-1]
    extent = [r["box"].extent() for r in rounds]
    pu = {"units": "see parameter_units"}
    ds = xr.Dataset(
        {"samples": (("sample", "parameter"), eq, dict(pu, long_name="equal-weight posterior")),
         "raw_samples": (("raw", "parameter"), theta, pu),
         "raw_logwt": ("raw", res["logwt"], {"units": "1", "long_name": "ln weight"}),
         "raw_logl": ("raw", res["logl"], {"units": "1", "long_name": "ln L"}),
         "injection": ("parameter", truth[free], dict(pu, long_name=
                                                      "injection with the expected A and n")),
         "best_fit": ("parameter", best[free], dict(pu, long_name=
                                                    "maximum of ln L (fit_{model}.nc)")),
         "posterior_sd": ("parameter", sd, dict(pu, long_name="weighted standard deviation")),
         "fisher_sigma": ("parameter", fisher_sigma[free], dict(pu, long_name=
                          "Fisher 1-sigma at the best fit (NaN: not in the Fisher matrix)")),
         "prior_lower": ("parameter", extent[-1][0][free], dict(pu, long_name=
                         "lowest value of the parameter in the final box")),
         "prior_upper": ("parameter", extent[-1][1][free], dict(pu, long_name=
                         "highest value of the parameter in the final box")),
         "box_basis": (("parameter", "z"), box.basis[free], dict(pu, long_name=
                       "theta = best_fit + box_basis @ z for the whitened coordinates z")),
         "round_lower": (("round", "coordinate"), np.array([r["box"].lower for r in rounds]),
                         {"units": "1 (z) or parameter units",
                          "long_name": "lower bound of each sampling coordinate"}),
         "round_upper": (("round", "coordinate"), np.array([r["box"].upper for r in rounds]),
                         {"units": "1 (z) or parameter units"}),
         "round_hard_lower": (("round", "coordinate"),
                              np.array([r["box"].hard_lower for r in rounds], np.int8),
                              {"units": "1", "long_name": "1: bound on a physical limit"}),
         "round_hard_upper": (("round", "coordinate"),
                              np.array([r["box"].hard_upper for r in rounds], np.int8),
                              {"units": "1"}),
         "round_edge_lower": (("round", "coordinate"), np.array([r["fractions"][0] for r in rounds]),
                              {"units": "1", "long_name":
                               "posterior mass within band x width of the lower bound"}),
         "round_edge_upper": (("round", "coordinate"), np.array([r["fractions"][1] for r in rounds]),
                              {"units": "1", "long_name":
                               "posterior mass within band x width of the upper bound"}),
         "round_face_lower": (("round", "coordinate"), _face_drops(rounds, "lower"),
                              {"units": "1", "long_name": "ln L_max minus the highest ln L "
                               "found on the lower face (NaN: not tested)"}),
         "round_face_upper": (("round", "coordinate"), _face_drops(rounds, "upper"),
                              {"units": "1", "long_name": "ln L_max minus the highest ln L "
                               "found on the upper face (NaN: not tested)"}),
         "round_extent_lower": (("round", "parameter"), np.array([e[0][free] for e in extent]), pu),
         "round_extent_upper": (("round", "parameter"), np.array([e[1][free] for e in extent]), pu),
         "round_logz": ("round", [r["logz"] for r in rounds], {"units": "1"}),
         "round_calls": ("round", [r["n_likelihood_calls"] for r in rounds], {"units": "1"}),
         "round_wall_time": ("round", [r["wall_time_s"] for r in rounds], {"units": "s"}),
         "parameter_units": ("parameter", units, {"units": "1"})},
        coords={"parameter": ("parameter", names, {"units": "1"}),
                "z": ("z", np.arange(len(box.white)), {"units": "1"}),
                "coordinate": ("coordinate", coords, {"units": "1"}),
                "sample": ("sample", np.arange(eq.shape[0]), {"units": "1"}),
                "raw": ("raw", np.arange(theta.shape[0]), {"units": "1"}),
                "round": ("round", np.arange(len(rounds)) + (0 if rounds[0].get("pilot") else 1),
                          {"units": "1", "long_name": "sampling round (0: the pilot)"})},
        attrs=attrs)
    ds.attrs.update({
        "logz": float(res["logz"][-1]), "logzerr": float(res["logzerr"][-1]),
        "log_prior_volume": box.log_volume, "logl_max": float(np.max(res["logl"])),
        "n_likelihood_calls": int(sum(r["n_likelihood_calls"] for r in rounds)),
        "n_likelihood_calls_last_round": int(last["n_likelihood_calls"]),
        "wall_time_s": float(sum(r["wall_time_s"] for r in rounds)),
        "resumed": any(r["resumed"] for r in rounds),
        "rounds": sum(not r.get("pilot") for r in rounds),
        "pilot_calls": int(sum(r["n_likelihood_calls"] for r in rounds if r.get("pilot"))),
        "contained": not last["touched"],
        "stopped_by_maxcall": bool(last["stopped_by_maxcall"]),
        "effective_sample_size": float(get_neff_from_logwt(res["logwt"])),
        "touching": [f"{n} {s} {f:.3f}" for n, s, f in last["touched"]] or "none",
        "sampler": "dynesty", "sampler_settings": {k: settings[k] for k in SAMPLER_KEYS
                                                   if k in settings},
        "edge_test": edge, "seed": seed, "summary": summ,
        "whitened_parameters": [PARAMETERS[i] for i in box.white],
        "direct_parameters": [PARAMETERS[i] for i in box.direct],
        "fixed_parameters": {PARAMETERS[i]: v for i, v in box.fixed},
        "vacuum_parameters_in_90": {k: v["truth_in_90"] for k, v in summ.items()
                                    if k not in ("A", "n")}})
    return ds

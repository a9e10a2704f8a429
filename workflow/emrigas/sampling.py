r"""Nested sampling of the 12-parameter posterior with dynesty (paper Sec. IV, appendix).

Priors are uniform boxes: for each parameter either explicit bounds from the config or
injection +- width_sigma x its Fisher 1-sigma (``results/{case}/fisher.nc``), clipped to the
physical range (|cos| <= 1, angles in [0, 2 pi) declared periodic to the sampler). The vacuum
model fixes A = 0 (and n, which is then irrelevant) and samples the other 10 parameters.

dynesty writes a checkpoint every ``checkpoint_every`` seconds to a file that is not a rule
output; a rerun with the file present resumes from it (``run``), so an interrupted job does not
start over, and because the checkpoint holds the random state the result is the same.
"""

import logging
import os
import time

import numpy as np

from .likelihood import PARAMETERS, PERIODIC

TWO_PI = 2.0 * np.pi
PHYSICAL = {"cos_theta_S": (-1.0, 1.0), "cos_theta_K": (-1.0, 1.0), "Phi0": (0.0, TWO_PI),
            "phi_S": (0.0, TWO_PI), "phi_K": (0.0, TWO_PI), "D_L": (1e-3, np.inf)}


def prior_bounds(theta0, sigma, prior_cfg):
    """(lower, upper) arrays over PARAMETERS.

    ``prior_cfg`` maps a parameter name to ``[lo, hi]`` (explicit) or to ``{width_sigma: k}``;
    others take ``default_width_sigma`` x sigma around theta0. Periodic angles whose box
    would exceed 2 pi take their full range; boxes are clipped to the physical range.
    """
    default = prior_cfg.get("default_width_sigma", 10.0)
    lo, hi = np.empty(len(PARAMETERS)), np.empty(len(PARAMETERS))
    for i, name in enumerate(PARAMETERS):
        spec = prior_cfg.get(name, {})
        if isinstance(spec, (list, tuple)):
            lo[i], hi[i] = spec
        else:
            if not (np.isfinite(sigma[i]) and sigma[i] > 0):
                raise ValueError(
                    f"config key sampler.priors.{name} (or cases.<case>.priors.{name}): the "
                    f"Fisher sigma of {name} is undefined (the data do not constrain it); give "
                    f"explicit bounds [lower, upper]")
            k = spec.get("width_sigma", default)
            lo[i], hi[i] = theta0[i] - k * sigma[i], theta0[i] + k * sigma[i]
        if name in PHYSICAL:
            p_lo, p_hi = PHYSICAL[name]
            if name in PERIODIC and hi[i] - lo[i] >= p_hi - p_lo:
                lo[i], hi[i] = p_lo, p_hi
            elif name not in PERIODIC:
                lo[i], hi[i] = max(lo[i], p_lo), min(hi[i], p_hi)
        if not hi[i] > lo[i]:
            raise ValueError(f"prior of {name}: empty range [{lo[i]}, {hi[i]}]")
    return lo, hi


class Posterior:
    """Prior transform and log-likelihood over the free parameters (picklable for a Pool).

    ``fixed`` maps parameter indices to values held fixed (the vacuum model: A = 0, n = 0).
    An angle is periodic to dynesty only when its box is the full circle.
    """

    def __init__(self, like, lo, hi, fixed=None):
        self.like, self.lo, self.hi = like, np.asarray(lo), np.asarray(hi)
        self.fixed = dict(fixed or {})
        self.free = [i for i in range(len(PARAMETERS)) if i not in self.fixed]
        self.names = [PARAMETERS[i] for i in self.free]

    @property
    def ndim(self):
        return len(self.free)

    @property
    def periodic(self):
        """Indices (among the free parameters) of angles whose box is the full circle."""
        out = [k for k, i in enumerate(self.free) if PARAMETERS[i] in PERIODIC
               and np.isclose(self.hi[i] - self.lo[i], TWO_PI)]
        return out or None

    def full(self, x):
        theta = np.empty(len(PARAMETERS))
        theta[self.free] = x
        for i, v in self.fixed.items():
            theta[i] = v
        return theta

    def prior_transform(self, u):
        f = self.free
        return self.lo[f] + u * (self.hi[f] - self.lo[f])

    def loglike(self, x):
        return self.like(self.full(x))


def run(post, settings, checkpoint, threads=1, seed=0, log=None):
    """Run (or resume from ``checkpoint``) dynesty's static sampler; returns (results, info).

    ``settings``: nlive, bound, sample, dlogz (and optional walks, maxcall). The checkpoint
    file is kept until the caller has written its outputs (then ``os.remove`` it).
    """
    import dynesty

    log = log or logging.getLogger(__name__)
    pool = None
    if threads > 1:
        from multiprocessing import get_context

        pool = get_context("fork").Pool(threads)
    kw = {k: settings[k] for k in ("walks",) if k in settings}
    t0 = time.perf_counter()
    resumed = os.path.exists(checkpoint)
    try:
        if resumed:
            log.info("resuming from checkpoint %s", checkpoint)
            sampler = dynesty.NestedSampler.restore(checkpoint, pool=pool)
        else:
            sampler = dynesty.NestedSampler(
                post.loglike, post.prior_transform, post.ndim, nlive=settings["nlive"],
                bound=settings["bound"], sample=settings["sample"], periodic=post.periodic,
                rstate=np.random.default_rng(seed), pool=pool,
                queue_size=threads if pool else None, **kw)
        sampler.run_nested(dlogz=settings["dlogz"], maxcall=settings.get("maxcall"),
                           checkpoint_file=checkpoint,
                           checkpoint_every=settings.get("checkpoint_every", 60),
                           resume=resumed, print_progress=True,
                           print_func=_progress_logger(log))
    finally:
        if pool is not None:
            pool.close()
            pool.join()
    res = sampler.results
    info = {"wall_time_s": time.perf_counter() - t0, "resumed": resumed,
            "n_likelihood_calls": int(np.sum(res["ncall"]))}
    return res, info


def _progress_logger(log, every_s=10.0):
    """dynesty print_func writing a line to the rule's log at most every ``every_s`` s."""
    state = {"last": -np.inf}

    def emit(results, niter, ncall, dlogz=None, **_):
        now = time.perf_counter()
        if now - state["last"] >= every_s:
            state["last"] = now
            log.info("iteration %d, calls %d, ln L* %.3f, ln Z %.3f, dlogz %.3f (stop < %s)",
                     niter, ncall, results.loglstar, results.logz, results.delta_logz, dlogz)

    return emit


def equal_weight(res, seed=0):
    """Equal-weight resample of a dynesty run (systematic resampling, seeded)."""
    from dynesty.utils import resample_equal

    w = np.exp(res["logwt"] - res["logz"][-1])
    return resample_equal(res["samples"], w / w.sum(), rstate=np.random.default_rng(seed))


def summary(samples, names, truth):
    """Median, 5% and 95% quantiles per parameter, and whether truth is inside [5%, 95%]."""
    q = np.quantile(samples, [0.05, 0.5, 0.95], axis=0)
    return {n: {"median": float(q[1, k]), "q05": float(q[0, k]), "q95": float(q[2, k]),
                "truth": float(truth[k]),
                "truth_in_90": bool(q[0, k] <= truth[k] <= q[2, k])}
            for k, n in enumerate(names)}


def posterior_dataset(res, eq, post, truth, info, settings, extra_attrs):
    """xarray Dataset of a run: equal-weight and raw weighted samples with units, ln Z."""
    import xarray as xr

    from .likelihood import UNITS

    units = [UNITS[i] for i in post.free]
    best = res["samples"][int(np.argmax(res["logl"]))]
    summ = summary(eq, post.names, truth[post.free])
    ds = xr.Dataset(
        {"samples": (("sample", "parameter"), eq, {"units": "see parameter_units",
                                                   "long_name": "equal-weight posterior"}),
         "raw_samples": (("raw", "parameter"), res["samples"], {"units": "see parameter_units"}),
         "raw_logwt": ("raw", res["logwt"], {"units": "1", "long_name": "ln weight"}),
         "raw_logl": ("raw", res["logl"], {"units": "1", "long_name": "ln L"}),
         "injection": ("parameter", truth[post.free],
                       {"units": "see parameter_units",
                        "long_name": "injection with the expected A and n"}),
         "best_fit": ("parameter", best, {"units": "see parameter_units",
                                          "long_name": "maximum-likelihood sample"}),
         "prior_lower": ("parameter", post.lo[post.free], {"units": "see parameter_units"}),
         "prior_upper": ("parameter", post.hi[post.free], {"units": "see parameter_units"}),
         "parameter_units": ("parameter", units, {"units": "1"})},
        coords={"parameter": ("parameter", post.names, {"units": "1"}),
                "sample": ("sample", np.arange(eq.shape[0]), {"units": "1"}),
                "raw": ("raw", np.arange(res["samples"].shape[0]), {"units": "1"})})
    ds.attrs.update({"logz": float(res["logz"][-1]), "logzerr": float(res["logzerr"][-1]),
                     "logl_max": float(np.max(res["logl"])),
                     "n_likelihood_calls": info["n_likelihood_calls"],
                     "wall_time_s": info["wall_time_s"], "resumed": info["resumed"],
                     "sampler": "dynesty", "sampler_settings": settings,
                     "fixed_parameters": {PARAMETERS[i]: v for i, v in post.fixed.items()},
                     "summary": summ,
                     "vacuum_parameters_in_90": {k: v["truth_in_90"] for k, v in summ.items()
                                                 if k not in ("A", "n")}})
    ds.attrs.update(extra_attrs)
    return ds

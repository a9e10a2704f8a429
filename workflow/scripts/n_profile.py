"""Rule script: the profile ln L of n along the degeneracy ridge of a case's torque model,
checked with the exact FFT ln L, against the sampler's n interval (emrigas.ridge)."""

import numpy as np
import xarray as xr
from dynesty.utils import quantile

from emrigas.io import rule_logging, write_netcdf
from emrigas.likelihood import case_likelihood_from_files
from emrigas.parameters import INDEX, PARAMETERS, physical_limits
from emrigas.ridge import OTHERS, RidgeCoordinates, describe_cut, profile_n, profile_verdict
from emrigas.sampling import final_box

sm = snakemake  # noqa: F821
log = rule_logging(sm)
cfg = dict(sm.params.profile)

with xr.open_dataset(sm.input.fit) as fit:
    truth = fit["theta_injection"].values
with xr.open_dataset(sm.input.posterior) as post:
    theta = post["raw_samples"].values
    ln_w = post["raw_logwt"].values
    logl = post["raw_logl"].values
    extent = (post["round_extent_lower"].values[-1, INDEX["n"]],
              post["round_extent_upper"].values[-1, INDEX["n"]])
    units = [str(u) for u in post["parameter_units"].values]
    box = final_box(post)
w = np.exp(ln_w - ln_w.max())
w /= w.sum()
like = case_likelihood_from_files(dict(sm.params.case), sm.input.trajectory, sm.input.distance,
                                  sm.params.flux, sm.params.trajectory, sm.params.waveform,
                                  truth[10:])
coords = RidgeCoordinates(like.flux)
limits = physical_limits(like.flux.spin_range, sm.params.reference_prior)
n_range = (max(extent[0], limits["n"][0]), min(extent[1], limits["n"][1]))

# the optimiser's first units: the posterior's own spread of the non-n phi coordinates
draws = np.random.default_rng(cfg["seed"]).choice(len(w), cfg["scale_draws"], p=w)
phis = np.array([coords.phi(t) for t in theta[draws]])
scale = np.linalg.cholesky(np.cov(phis[:, OTHERS].T))
start = theta[int(np.argmax(logl))]
log.info("walking n over [%.2f, %.2f] (the last box and the reference prior) from the best "
         "sample, n = %.3f", *n_range, start[INDEX["n"]])
ridge = profile_n(like.fast, coords, start, scale, n_range, step=cfg["step"], drop=cfg["drop"],
                  max_evals=cfg["max_evals"])
n, prof, thetas = ridge["n"], ridge["profile"], ridge["theta"]
for row in zip(n, prof, thetas[:, INDEX["A"]]):
    log.info("n %.3f  profile ln L %.3f  A %.4g", *row)

# the fast ln L off the sampled region, checked against the exact FFT ln L along the ridge
at = np.unique(np.linspace(0, n.size - 1, cfg["exact_points"]).round().astype(int))
exact = np.array([like.exact(thetas[i]) for i in at])
fast_err = float(np.max(np.abs(exact - prof[at])))
log.info("exact - fast ln L at n = %s: %s", np.round(n[at], 3).tolist(),
         np.round(exact - prof[at], 4).tolist())

q05, q50, q95 = (float(quantile(theta[:, INDEX["n"]], [p], weights=w)[0])
                 for p in (0.05, 0.5, 0.95))
outside = [box.missed(t) for t in thetas]
verdict = profile_verdict(n, prof, outside, q05, q95, cfg["within"], fast_err)
cut = describe_cut(verdict["box_cut"])
log.info("n: sampler 90%% [%.3f, %.3f]; profile within %.3g of its maximum (%g less twice the "
         "fast ln L's error) over [%.2f, %.2f]; walk ended by %s; ridge outside the last box "
         "near the maximum: %s; %s", q05, q95, verdict["margin"], cfg["within"],
         verdict["near_lo"], verdict["near_hi"], ridge["stops"], cut,
         "FLAGGED" if verdict["flagged"] else ("consistent" if verdict["checked"] else
                                               "no verdict: fast ln L off the exact"))

ds = xr.Dataset(
    {"profile_lnl": ("n", prof, {"units": "1", "long_name": "max of the fast ln L over the "
                                 "other 11 parameters at fixed n (an optimiser's: a lower bound)"}),
     "ridge_theta": (("n", "parameter"), thetas, {"units": "see parameter_units",
                                                  "long_name": "the profile's maximiser"}),
     "parameter_units": ("parameter", units, {"units": "1"}),
     "exact_lnl": ("exact_n", exact, {"units": "1", "long_name": "exact FFT ln L at the "
                                      "profile's maximiser"}),
     "exact_n": ("exact_n", n[at], {"units": "1", "long_name": "n of the exact checks"}),
     "outside_box": ("n", [len(o) for o in outside], {
         "units": "1", "long_name": "sampling coordinates of the posterior's last box the "
         "profile's maximiser lies beyond"})},
    coords={"n": ("n", n, {"units": "1", "long_name": "power-law torque slope"}),
            "parameter": ("parameter", list(PARAMETERS), {"units": "1"})},
    attrs={"case": sm.wildcards.case, "model": "torque", "best_sample_lnl": float(logl.max()),
           "sampler_n_q05": q05, "sampler_n_q50": q50,
           "sampler_n_q95": q95, "within": cfg["within"], "margin": verdict["margin"],
           "near_lo": verdict["near_lo"], "near_hi": verdict["near_hi"],
           "n_walk_range": list(n_range), "walk_stops": ridge["stops"],
           "exact_minus_fast_max": fast_err, "checked": int(verdict["checked"]),
           "beyond_interval": int(verdict["beyond_interval"]), "box_cut": cut,
           "flagged": int(verdict["flagged"])})
if verdict["box_cut"]:  # for the figures' warning; absent where the box holds the ridge
    ds.attrs.update(box_cut_n=verdict["box_cut"]["n"], box_cut_drop=verdict["box_cut"]["drop"])
write_netcdf(ds, sm.output.profile, config={"case": dict(sm.params.case), "profile": cfg,
                                            "waveform": sm.params.waveform},
             inputs={"posterior": sm.input.posterior, "fit": sm.input.fit,
                     "trajectory": sm.input.trajectory, "distance": sm.input.distance})

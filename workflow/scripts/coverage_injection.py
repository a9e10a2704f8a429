"""Rule script: one injection of the coverage test (emrigas.coverage): theta drawn from the
box about the coverage case's torque-model fit, the power-law template there in its own noise
realisation, sampled in that same box with all 12 parameters; writes the quantile of each
true value in its marginal posterior."""

import os

import numpy as np
import xarray as xr

from emrigas.coverage import (draw_injection, prior_draws_below_best, truth_lnl_quantile,
                             truth_quantiles, valid_template)
from emrigas.heterodyne import noise_dataset, noise_terms
from emrigas.io import rule_logging, write_netcdf
from emrigas.likelihood import case_likelihood, case_likelihood_from_files
from emrigas.parameters import PARAMETERS, case_at, physical_limits
from emrigas.sampling import (fit_box_basis, initial_box, posterior_dataset,
                              sample_with_edge_test, weights_of)

sm = snakemake  # noqa: F821
log = rule_logging(sm)

cov, index = dict(sm.params.coverage), int(sm.wildcards.index)
base_case = dict(sm.params.case)
with xr.open_dataset(sm.input.fit) as fit:
    center, _, white, basis, fisher_sigma = fit_box_basis(fit, sm.params.box_floor)
base = case_likelihood_from_files(base_case, sm.input.trajectory, sm.input.distance,
                                  sm.params.flux, sm.params.trajectory, sm.params.waveform)
limits = physical_limits(base.flux.spin_range, sm.params.reference_prior)
spec = dict(sm.params.priors, default_width_sigma=cov["width_sigma"])
box = initial_box(center, basis, white, spec, limits)
rng = np.random.default_rng([cov["seed"], index])
truth, tries = draw_injection(box, rng, valid_template(base.flux, base.stop_offset))
log.info("injection %d after %d draws: %s", index, tries,
         dict(zip(PARAMETERS, np.round(truth, 8).tolist())))

case = case_at(base_case, truth)
case["torque"] = {"source": "power_law", "A": float(truth[10]), "n": float(truth[11])}
inspiral = base.template_inspiral(truth)
clean = case_likelihood(case, inspiral, truth[5], base.flux, sm.params.trajectory,
                        sm.params.waveform, expected=(truth[10], truth[11]))
het = dict(sm.params.heterodyne, n_bins=cov["n_bins"])
noise_seed = int(cov["seed"]) * 100003 + index
noise = noise_dataset(clean, noise_seed, het, {})  # no posterior yet: the starting bins
like = case_likelihood(case, inspiral, truth[5], base.flux, sm.params.trajectory,
                       sm.params.waveform, expected=(truth[10], truth[11]),
                       noisy=noise_terms(noise))
snr = float(np.sqrt(clean.fast.data.dd))
log.info("optimal SNR %.2f; <n|n>/n_dof %.5f", snr, noise.attrs["nn_over_n_dof"])

settings = dict(sm.params.sampler)
settings.update({k: cov[k] for k in ("nlive", "maxcall") if k in cov})
# the prior is the injections' prior: never widened, no pilot moving it
edge = dict(sm.params.edge, max_rounds=1, pilot_nlive=0)
identity = {"coverage": cov, "index": index, "truth": truth, "noise_seed": noise_seed}
res, box, rounds = sample_with_edge_test(like.fast, box, center, settings, edge, limits,
                                         sm.params.checkpoints, identity, seed=index,
                                         checkpoint_every=sm.config["sampler"].get(
                                             "checkpoint_every", 60), log=log)
theta = box.theta(res["samples"])
u = truth_quantiles(theta, weights_of(res), truth)
lnl_truth = like.fast(truth)
v = truth_lnl_quantile(res["logl"], weights_of(res), lnl_truth)
below = prior_draws_below_best(box, like.fast, float(np.max(res["logl"])),
                               np.random.default_rng([cov["seed"], index, 1]))
ds = posterior_dataset(res, box, rounds, truth, center, fisher_sigma, settings, edge,
                       {"case": sm.params.case_name, "injection_index": index,
                        "noise_seed": noise_seed, "snr_optimal": snr,
                        "nn_over_n_dof": noise.attrs["nn_over_n_dof"], "draws": tries}, index)
ds["truth_quantile"] = ("parameter", u, {"units": "1", "long_name":
                        "posterior mass below the true value (uniform if calibrated)"})
ds["truth_lnl"] = ((), lnl_truth, {"units": "1", "long_name": "fast ln L at the true value"})
ds["truth_lnl_quantile"] = ((), v, {"units": "1", "long_name":
                            "posterior mass with ln L below the truth's (uniform if the "
                            "likelihood is the data's)"})
ds["prior_draw_lnl_below_best"] = ("prior_draw", below, {
    "units": "1", "long_name": "ln L of the best posterior sample minus ln L at uniform draws "
    "from the prior (inf: outside the template's domain)"})
ds["prior_draw"] = ("prior_draw", np.arange(below.size), {"units": "1"})
log.info("quantiles of the truth: %s; ln L(truth) %.3f, %.2f below the best sample, above "
         "%.3f of the posterior mass", dict(zip(PARAMETERS, np.round(u, 3).tolist())),
         lnl_truth, np.max(res["logl"]) - lnl_truth, v)
log.info("ln L at %d prior draws: median %.4g below the best sample; %.4f of them within 12 "
         "of it", below.size, np.median(below), np.mean(below < 12.0))
write_netcdf(ds, sm.output.injection, config={"coverage": cov, "case": base_case,
                                              "sampler": settings, "waveform": sm.params.waveform,
                                              "heterodyne": het},
             inputs={"fit": sm.input.fit, "trajectory": sm.input.trajectory,
                     "distance": sm.input.distance},
             allow_nonfinite=("raw_logl", "raw_logwt", "fisher_sigma",
                              "prior_draw_lnl_below_best"))
for r in rounds:
    os.remove(r["checkpoint"])

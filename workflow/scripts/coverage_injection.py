"""Rule script: one injection of the coverage test (emrigas.coverage): theta drawn from the
coverage box about the coverage case's torque-model fit, the power-law template there in its
own noise realisation, its posterior in slices of fixed n over coverage.n_range
(emrigas.slices) with ln L = -inf outside the box; writes the quantile of each true value in
its marginal posterior."""

import os
import shutil

import numpy as np
import xarray as xr

from emrigas.coverage import (coverage_box, draw_injection, fit_center_sigma,
                              injection_likelihoods, prior_draws_below_best,
                              truth_lnl_quantile, truth_quantiles, valid_template)
from emrigas.io import rule_logging, write_netcdf
from emrigas.likelihood import case_likelihood_from_files
from emrigas.parameters import INDEX, PARAMETERS, physical_limits
from emrigas.sampling import job_identity
from emrigas.slices import (CENTRE_DROP, REFIT_DROP, case_basis_at, case_fit_at, cdf_on_grid,
                            cell_spread, combine, marginal_nodes, sample_slices,
                            slices_dataset)

sm = snakemake  # noqa: F821
log = rule_logging(sm)
N = INDEX["n"]

cov, index = dict(sm.params.coverage), int(sm.wildcards.index)
base_case = dict(sm.params.case)
with xr.open_dataset(sm.input.fit) as fit:
    center, sigma = fit_center_sigma(fit)
base = case_likelihood_from_files(base_case, sm.input.trajectory, sm.input.distance,
                                  sm.params.flux, sm.params.trajectory, sm.params.waveform)
limits = physical_limits(base.flux.spin_range, sm.params.reference_prior)
explicit = {k: v for k, v in sm.params.priors.items() if isinstance(v, list) and k != "n"}
box = coverage_box(center, sigma, cov["half_width_sigma"], cov["n_range"], limits, explicit)
rng = np.random.default_rng([cov["seed"], index])
truth, tries = draw_injection(box, rng, valid_template(base.flux, base.stop_offset))
log.info("injection %d after %d draws: %s", index, tries,
         dict(zip(PARAMETERS, np.round(truth, 8).tolist())))

het = dict(sm.params.heterodyne, n_bins=cov["n_bins"])
noise_seed = int(cov["seed"]) * 100003 + index
clean, noise, like = injection_likelihoods(base, base_case, truth, sm.params.trajectory,
                                           sm.params.waveform, het, noise_seed)
snr = float(np.sqrt(clean.fast.data.dd))
log.info("optimal SNR %.2f; <n|n>/n_dof %.5f", snr, noise.attrs["nn_over_n_dof"])

settings = dict(sm.params.sampler)
settings.update({k: cov[k] for k in ("nlive", "maxcall") if k in cov})
nodes = np.arange(cov["n_range"][0], cov["n_range"][1] + 0.5 * cov["n_step"], cov["n_step"])
# and the truth's n, where the ridge is inside the box: from there the bisections find where
# it leaves (between nodes n_step apart it can lie inside the box nowhere but near the truth)
nodes = np.union1d(nodes[nodes <= cov["n_range"][1]], [truth[N]])
identity = job_identity(sm.params, sm.input, **dict(sm.wildcards.items()))
edge = dict(sm.params.edge, **{k: cov[k] for k in ("max_rounds",) if k in cov})
# the slices sample the parameters the case samples directly over the box's range, n held
lower, upper = box.extent()
priors = {k: v for k, v in sm.params.priors.items() if k not in explicit and k != "n"}
priors.update({k: [float(lower[INDEX[k]]), float(upper[INDEX[k]])] for k in explicit})
fit_at = case_fit_at(like, list(explicit), limits, sm.params.box_floor, refit_drop=REFIT_DROP,
                     log=log)
slices = sample_slices(like.fast, fit_at, nodes, truth, priors, limits, settings,
                       edge, sm.params.checkpoints, identity, seed=index,
                       support=box, refine=cov["support_bisections"],
                       stop_outside=cov["stop_outside"], max_spread=cov["max_cell_spread"],
                       centre_drop=CENTRE_DROP,
                       basis_at=case_basis_at(like, limits, sm.params.box_floor), log=log)
mix = combine(slices, rng=np.random.default_rng([cov["seed"], index, 2]), support=box)
u = truth_quantiles(mix.theta, mix.weights, truth)
grid_n, grid_ln_i = zip(*[(s.n, s.ln_int_l) for s in marginal_nodes(slices)])
u[N] = cdf_on_grid(grid_n, grid_ln_i, truth[N])
in_doubt = float(np.sum(cell_spread(grid_n, grid_ln_i)))
at_truth = [s for s in slices if s.n == truth[N]]
in_box = int(at_truth[0].holds_start) if at_truth else -1
if in_box != 1:
    log.warning("the slice at the true n = %.4g was not sampled in a box holding the truth "
                "(node_box_holds_start %d): its quantiles are bounded by that box", truth[N],
                in_box)
lnl_truth = like.fast(truth)
v = truth_lnl_quantile(mix.logl, mix.weights, lnl_truth)
best = max(float(np.max(s.logl)) for s in slices if s.status == "sampled")
below = prior_draws_below_best(box, like.fast, best,
                               np.random.default_rng([cov["seed"], index, 1]))
ds = slices_dataset(slices, mix, {"case": sm.params.case_name, "injection_index": index,
                                  "noise_seed": noise_seed, "snr_optimal": snr,
                                  "nn_over_n_dof": noise.attrs["nn_over_n_dof"],
                                  "draws": tries, "sampler_settings": settings,
                                  "truth_in_its_node_box": in_box,
                                  "n_mass_in_doubt": in_doubt,
                                  "edge_test": edge, "seed": index},
                    seed=index)
pu = {"units": "see parameter_units"}
ds["injection"] = ("parameter", truth, dict(pu, long_name="true parameters"))
ds["prior_lower"] = ("parameter", lower, dict(pu, long_name="coverage box"))
ds["prior_upper"] = ("parameter", upper, dict(pu, long_name="coverage box"))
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
         lnl_truth, best - lnl_truth, v)
log.info("n: truth %.3f, posterior 5/50/95%% %s (%.3g of its mass in doubt on the grid); "
         "ln int L %.3f +- %.3f; %d calls over %d nodes", truth[N],
         np.round(mix.n_quantiles, 3).tolist(), in_doubt, mix.ln_int_l, mix.error,
         ds.attrs["n_likelihood_calls"], len(slices))
log.info("ln L at %d prior draws: median %.4g below the best sample; %.4f of them within 12 "
         "of it", below.size, np.median(below), np.mean(below < 12.0))
write_netcdf(ds, sm.output.injection, config={"coverage": cov, "case": base_case,
                                              "sampler": settings, "edge": edge,
                                              "priors": priors,
                                              "waveform": sm.params.waveform,
                                              "heterodyne": het},
             inputs={"fit": sm.input.fit, "trajectory": sm.input.trajectory,
                     "distance": sm.input.distance},
             allow_nonfinite=("node_profile_lnl", "node_ln_int_l", "node_theta_fit",
                              "prior_draw_lnl_below_best"))
if os.path.isdir(sm.params.checkpoints):
    shutil.rmtree(sm.params.checkpoints)

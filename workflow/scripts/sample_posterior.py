"""Rule script: a model's posterior for a case with dynesty, in prior boxes around the model's
own best fit that pass the edge test (emrigas.sampling). Checkpoints live under checkpoints/
(not declared outputs) and are removed once the posterior is written."""

import os

import xarray as xr

from emrigas.io import rule_logging, write_netcdf
from emrigas.likelihood import case_likelihood_from_files
from emrigas.parameters import INDEX, physical_limits
from emrigas.sampling import (fit_box_basis, initial_box, job_identity, posterior_dataset,
                              sample_with_edge_test)

sm = snakemake  # noqa: F821
log = rule_logging(sm)

case, model = dict(sm.params.case), sm.wildcards.model
settings, seed = dict(sm.params.sampler), sm.params.sampler.get("seed", 0)
with xr.open_dataset(sm.input.fit) as fit:
    best, truth, white, basis, fisher_sigma = fit_box_basis(fit, sm.params.box_floor)
noise = sm.input.get("noise")
like = case_likelihood_from_files(case, sm.input.trajectory, sm.input.distance, sm.params.flux,
                                  sm.params.trajectory, sm.params.waveform, truth[10:],
                                  noise=noise)
limits = physical_limits(like.flux.spin_range, sm.params.reference_prior)
fixed = {INDEX["A"]: 0.0, INDEX["n"]: 0.0} if model == "vacuum" else {}
box = initial_box(best, basis, white, dict(sm.params.priors), limits, fixed)
# the checkpoints belong to exactly this job's params and input files (by content, code
# included), settings and seed
identity = job_identity(sm.params, sm.input, **dict(sm.wildcards.items()))
res, box, rounds = sample_with_edge_test(
    like.fast, box, best, settings, dict(sm.params.edge), limits, sm.params.checkpoints,
    identity, seed=seed, checkpoint_every=sm.config["sampler"].get("checkpoint_every", 60),
    log=log)
ds = posterior_dataset(res, box, rounds, truth, best, fisher_sigma, settings,
                       dict(sm.params.edge),
                       {"model": model, "case": sm.wildcards.case, "D_L_Gpc": like.d_l_gpc,
                        "noise_curve": like.noise.label,
                        "noise_seed": -1 if not noise else int(sm.wildcards.seed),
                        "lnL_failed_quadrature": like.fast.n_failed}, seed)
if not ds.attrs["contained"]:
    log.warning("the posterior still touches %s after %d rounds: flagged contained = False",
                ds.attrs["touching"], len(rounds))
write_netcdf(ds, sm.output.posterior, config={"case": case, "sampler": settings,
                                              "edge": dict(sm.params.edge),
                                              "priors": dict(sm.params.priors),
                                              "waveform": sm.params.waveform,
                                              "trajectory": sm.params.trajectory},
             inputs={"fit": sm.input.fit, "trajectory": sm.input.trajectory,
                     "distance": sm.input.distance, "noise": noise or "none"},
             # -inf: outside the template's domain; NaN: a parameter not in the Fisher matrix,
             # a face not tested
             allow_nonfinite=("raw_logl", "raw_logwt", "fisher_sigma", "round_face_lower",
                              "round_face_upper"))
for r in rounds:
    os.remove(r["checkpoint"])

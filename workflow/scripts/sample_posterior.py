"""Rule script: dynesty posterior of a case, with the power-law torque or in vacuum (A = 0).

The checkpoint lives under checkpoints/ (not a declared output): a rerun after an
interruption resumes from it, and it is deleted once the posterior is written.
"""

import logging
import os

import xarray as xr

from emrigas.fluxes import flux_from_config
from emrigas.io import write_netcdf
from emrigas.likelihood import PARAMETERS, CaseLikelihood
from emrigas.sampling import Posterior, equal_weight, posterior_dataset, prior_bounds, run
from emrigas.torques import expected_power_law, torque_from_case, torque_table_of

sm = snakemake  # noqa: F821
logging.basicConfig(filename=sm.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
log = logging.getLogger("posterior")

case, cfg = dict(sm.params.case), dict(sm.params.sampler)
model = "vacuum" if sm.wildcards.posterior == "posterior_vacuum" else "torque"
flux = flux_from_config(sm.params.flux)
table = torque_table_of(sm.input.torques)
with xr.open_dataset(sm.input.fisher) as fi:
    sigma, d_l = fi["sigma"].values, float(fi.attrs["D_L_Gpc"])
like = CaseLikelihood(case, flux, torque_from_case(case, table), expected_power_law(case, table),
                      sm.params.trajectory, sm.params.waveform, d_l)
priors = dict(cfg.get("priors", {}))
priors.update(case.get("priors", {}))
lo, hi = prior_bounds(like.theta_expected, sigma, priors)
fixed = {PARAMETERS.index("A"): 0.0, PARAMETERS.index("n"): 0.0} if model == "vacuum" else {}
post = Posterior(like.fast, lo, hi, fixed)
for name, a, b in zip(PARAMETERS, lo, hi):
    log.info("prior %s: [%.10g, %.10g]", name, a, b)
settings = {k: cfg[k] for k in ("nlive", "bound", "sample", "dlogz", "checkpoint_every", "walks",
                                "maxcall") if k in cfg}
checkpoint = sm.params.checkpoint
os.makedirs(os.path.dirname(checkpoint), exist_ok=True)
res, info = run(post, settings, checkpoint, threads=sm.threads, seed=cfg.get("seed", 0), log=log)
log.info("ln Z = %.3f +- %.3f, %d calls, %.1f s", res["logz"][-1], res["logzerr"][-1],
         info["n_likelihood_calls"], info["wall_time_s"])
eq = equal_weight(res, seed=cfg.get("seed", 0))
ds = posterior_dataset(res, eq, post, like.theta_expected, info, settings,
                       {"model": model, "case": sm.wildcards.case, "D_L_Gpc": d_l,
                        "noise_curve": like.noise.label, "injected_torque": like.torque.label})
write_netcdf(ds, sm.output.posterior, config={"case": case, "sampler": cfg,
                                              "waveform": sm.params.waveform,
                                              "trajectory": sm.params.trajectory},
             inputs={"fisher": sm.input.fisher, "torques": list(sm.input.torques) or "none"})
os.remove(checkpoint)

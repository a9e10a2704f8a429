"""Rule script: a model's maximum of ln L for a case (torque: the power-law template;
vacuum: A = n = 0), with the Fisher matrix there (emrigas.fisher). Noise-free data: from the
injection and, for a tabulated torque, from the table's power-law fit. Noisy data (input
``noise``): from the model's noise-free best fit (input ``reference``), which noise moves by
about one sigma."""

import xarray as xr

from emrigas.fisher import fit_dataset, fit_model
from emrigas.io import rule_logging, write_netcdf
from emrigas.likelihood import case_likelihood_from_files
from emrigas.parameters import physical_limits
from emrigas.torques import expected_power_law, torque_table_of

sm = snakemake  # noqa: F821
log = rule_logging(sm)

case, model = dict(sm.params.case), sm.wildcards.model
table = torque_table_of(sm.input.torques)
noise = sm.input.get("noise")
like = case_likelihood_from_files(case, sm.input.trajectory, sm.input.distance, sm.params.flux,
                                  sm.params.trajectory, sm.params.waveform,
                                  expected_power_law(case, table), noise=noise)
if noise:
    with xr.open_dataset(sm.input.reference) as ref:
        starts = [("noise-free best fit", ref["theta_best"].values)]
else:
    starts = [("injection", like.theta_injection)]
    if case["torque"]["source"] == "table" and model == "torque":
        start = like.theta_injection.copy()
        start[10], start[11] = table.attrs["A_fit"], table.attrs["n_fit"]
        starts.append(("table power-law fit", start))
fit = fit_model(like, model, starts, exclude=sm.params.exclude,
                limits=physical_limits(like.flux.spin_range, sm.params.reference_prior),
                align=not noise, log=log.info)
lnl_exact = like.exact(fit.theta)
log.info("%s %s: ln L %.6f (fast), %.6f (exact FFT); residual SNR %.4f; Fisher condition "
         "numbers %.3g (raw), %.3g (correlation), step convergence %.2g", sm.wildcards.case,
         model, fit.lnl, lnl_exact, (-2 * min(lnl_exact, 0.0)) ** 0.5,
         fit.fisher.condition_number, fit.fisher.correlation_condition_number,
         fit.fisher.step_convergence)
ds = fit_dataset(fit, lnl_exact, like.fast.terms(fit.theta),
                 {"case": sm.wildcards.case, "D_L_Gpc": like.d_l_gpc,
                  "noise_curve": like.noise.label,
                  "noise_seed": -1 if not noise else int(sm.wildcards.seed)})
ds["theta_injection"] = ("parameter_all", like.theta_injection,
                         {"units": "see parameter_units",
                          "long_name": "injection with the expected A and n"})
write_netcdf(ds, sm.output.fit, config={"case": case, "waveform": sm.params.waveform,
                                        "trajectory": sm.params.trajectory,
                                        "exclude": sm.params.exclude},
             inputs={"trajectory": sm.input.trajectory, "distance": sm.input.distance,
                     "torques": list(sm.input.torques) or "none", "noise": noise or "none"})

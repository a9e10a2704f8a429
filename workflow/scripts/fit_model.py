"""Rule script: a model's maximum of ln L for a case (torque: the power-law template;
vacuum: A = n = 0), from the injection and, for a tabulated torque, from the table's
power-law fit, with the Fisher matrix there (emrigas.fisher)."""

from emrigas.fisher import fit_dataset, fit_model
from emrigas.io import rule_logging, write_netcdf
from emrigas.likelihood import case_likelihood_from_files
from emrigas.parameters import physical_limits
from emrigas.torques import expected_power_law, torque_table_of

sm = snakemake  # noqa: F821
log = rule_logging(sm)

case, model = dict(sm.params.case), sm.wildcards.model
table = torque_table_of(sm.input.torques)
like = case_likelihood_from_files(case, sm.input.trajectory, sm.input.distance, sm.params.flux,
                                  sm.params.trajectory, sm.params.waveform,
                                  expected_power_law(case, table))
starts = [("injection", like.theta_injection)]
if case["torque"]["source"] == "table" and model == "torque":
    start = like.theta_injection.copy()
    start[10], start[11] = table.attrs["A_fit"], table.attrs["n_fit"]
    starts.append(("table power-law fit", start))
fit = fit_model(like, model, starts, exclude=sm.params.exclude,
                limits=physical_limits(like.flux.spin_range, sm.params.reference_prior), log=log.info)
lnl_exact = like.exact(fit.theta)
log.info("%s %s: ln L %.6f (fast), %.6f (exact FFT); residual SNR %.4f; Fisher condition "
         "numbers %.3g (raw), %.3g (correlation), step convergence %.2g", sm.wildcards.case,
         model, fit.lnl, lnl_exact, (-2 * min(lnl_exact, 0.0)) ** 0.5,
         fit.fisher.condition_number, fit.fisher.correlation_condition_number,
         fit.fisher.step_convergence)
ds = fit_dataset(fit, lnl_exact, like.fast.terms(fit.theta),
                 {"case": sm.wildcards.case, "D_L_Gpc": like.d_l_gpc,
                  "noise_curve": like.noise.label})
ds["theta_injection"] = ("parameter_all", like.theta_injection,
                         {"units": "see parameter_units",
                          "long_name": "injection with the expected A and n"})
write_netcdf(ds, sm.output.fit, config={"case": case, "waveform": sm.params.waveform,
                                        "trajectory": sm.params.trajectory,
                                        "exclude": sm.params.exclude},
             inputs={"trajectory": sm.input.trajectory, "distance": sm.input.distance,
                     "torques": list(sm.input.torques) or "none"})

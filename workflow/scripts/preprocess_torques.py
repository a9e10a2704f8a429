"""Rule script: map a case's torque table onto its Kerr inspiral (results/torques/{case}.nc)."""

from emrigas.fluxes import flux_from_config
from emrigas.io import rule_logging, write_netcdf
from emrigas.torque_tables import preprocess, read_table

sm = snakemake  # noqa: F821
log = rule_logging(sm)

case = dict(sm.params.case)
table = read_table(sm.input.table)
out = preprocess(table, sm.input.table, case, flux_from_config(sm.params.flux),
                 margin=sm.params.margin)
at = out.attrs
log.info("%s (%s table): A_type_I = %.4g, <ratio> = %.4g, A_expected = %.4g (n = 4); "
             "free fit A = %.4g +- %.2g, n = %.3f +- %.2f; max |env/GW| = %.3g",
             sm.wildcards.case, at["source"], at["A_type_I"], at["mean_ratio"], at["A_expected"],
             at["A_fit"], at["A_fit_err"], at["n_fit"], at["n_fit_err"], at["max_abs_env_over_gw"])
write_netcdf(out, sm.output.torques, config={"case": case, "margin": sm.params.margin},
             inputs={"torque_table": sm.input.table,
                     "flux_table": sm.input.flux_table[0] if sm.input.flux_table else "none (4PN)"})

"""Rule script: draw one SURROGATE torque table (emrigas.surrogate) and write it as netCDF."""

from emrigas.io import rule_logging, write_netcdf
from emrigas.torque_tables import surrogate_dataset

sm = snakemake  # noqa: F821
log = rule_logging(sm)

params, sim = dict(sm.params.surrogate), dict(sm.params.simulation)
ds = surrogate_dataset(sm.wildcards.table, params, sim)
log.info("SURROGATE %s: mean ratio %.6g, rms %.6g, %d samples", sm.wildcards.table,
             float(ds["torque_ratio"].mean()), float(ds["torque_ratio"].std()), ds.sizes["radius"])
write_netcdf(ds, sm.output.table, config={"surrogate": params, "simulation": sim})

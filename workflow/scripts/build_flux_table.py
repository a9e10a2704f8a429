"""Rule script: compute (or resume) the Teukolsky flux grid with pybhpt and write the table."""

from emrigas.io import rule_logging, write_netcdf
from emrigas.teukolsky import compute_points, grid_nodes, ordered_points, table_dataset

sm = snakemake  # noqa: F821
log = rule_logging(sm)

g = sm.params.grid
spins, xs, radii = grid_nodes(g["n_spin"], g["n_x"], g["a_max"], g["r_max"])
records = compute_points(ordered_points(spins, radii), sm.params.cache, g["rel_tol"],
                         workers=sm.threads, log=log.info)
ds = table_dataset(records, spins, xs, radii, g["r_max"], g["rel_tol"])
write_netcdf(ds, sm.output.table, config={"flux.grid": dict(g)},
             inputs={"point_cache": sm.params.cache})

"""Rule script: the (alpha, f_Edd) posterior of a disk model from a case's (A, n) posterior
(paper Sec. V, emrigas.disk)."""

import xarray as xr

from emrigas.disk import inversion_dataset
from emrigas.io import rule_logging, write_netcdf

sm = snakemake  # noqa: F821
log = rule_logging(sm)

case, disk = dict(sm.params.case), dict(sm.params.disk)
with xr.open_dataset(sm.input.posterior) as post:
    amp = post["samples"].sel(parameter="A").values
    n = post["samples"].sel(parameter="n").values
if (amp <= 0).mean() > 0.5:
    log.warning("most A samples are <= 0 (outward torque): no Type I disk model fits them")
ds = inversion_dataset(sm.wildcards.disk_model, case, amp, n, disk["log10_alpha"],
                       disk["log10_f_Edd"])
at = ds.attrs
log.info("%s: f_Edd(true) = %.4g (paper: %g, ratio %.3f); truth on the %.3f HPD contour; "
         "effective sample size %.0f of %d cells; mass on the grid's edges %.3g; slope n = %.3f;"
         " A measures Sigma_0 f_Edd^%.4f", sm.wildcards.disk_model, at["f_Edd_true"],
         at["f_Edd_paper"], at["paper_over_f_Edd"], at["truth_credible_level"],
         at["effective_sample_size"], at["grid_cells"], at["mass_on_grid_edges"], at["n_model"],
         at["measured_combination_exponent"])
write_netcdf(ds, sm.output.disk, config={"case": case, "disk": disk},
             inputs={"posterior": sm.input.posterior})

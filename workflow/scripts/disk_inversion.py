"""Rule script: invert a case's (A, n) posterior into disk parameters (paper Sec. V)."""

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
    log.warning("most A samples are <= 0 (outward torque): no Type I disk model fits")
ds = inversion_dataset(sm.wildcards.disk_model, case, amp, n, disk["log10_alpha"], disk["log10_f_Edd"])
log.info("f_Edd(true) = %.4g (paper: 287); 90%% interval of f_Edd at the true alpha: "
         "[%.4g, %.4g]", ds.attrs["f_Edd_true"], ds.attrs["f_Edd_at_true_alpha_q05"],
             ds.attrs["f_Edd_at_true_alpha_q95"])
write_netcdf(ds, sm.output.disk, config={"case": case, "disk": disk},
             inputs={"posterior": sm.input.posterior})

"""Rule script: the noise realisation of one seed for a case and the heterodyne summary with
which the fast likelihood evaluates its noise term about the model's noise-free best fit
(emrigas.heterodyne)."""

import xarray as xr

from emrigas.heterodyne import noise_dataset
from emrigas.io import rule_logging, write_netcdf
from emrigas.likelihood import case_likelihood_from_files

sm = snakemake  # noqa: F821
log = rule_logging(sm)

case, het = dict(sm.params.case), dict(sm.params.heterodyne)
seed = int(sm.wildcards.seed)
with xr.open_dataset(sm.input.reference) as ref:
    reference = ref["theta_best"].values
like = case_likelihood_from_files(case, sm.input.trajectory, sm.input.distance, sm.params.flux,
                                  sm.params.trajectory, sm.params.waveform)
ds = noise_dataset(like, seed, het["n_bins"], het["refine_to_s"],
                   {"case": sm.wildcards.case, "model": sm.wildcards.model},
                   reference_theta=reference)
log.info("%s seed %d: <n|n>/n_dof = %.5f +- %.5f (n_dof %.0f), <n|s> = %.4f; %d heterodyne "
         "points; periodogram / PSD per band: %s", sm.wildcards.case, seed,
         ds.attrs["nn_over_n_dof"], ds.attrs["nn_over_n_dof_sigma"], ds.attrs["n_dof"],
         ds.attrs["ns"], ds.sizes["point"], ds["periodogram_ratio"].values.round(3).tolist())
log.info("<n|h_ref>: exact %.4f, heterodyned %.4f; the fast ln L adds the difference %.4f",
         ds.attrs["nh_reference_exact"], ds.attrs["nh_reference_heterodyne"],
         ds.attrs["nh_correction"])
write_netcdf(ds, sm.output.noise, config={"case": case, "waveform": sm.params.waveform,
                                          "heterodyne": het, "seed": seed},
             inputs={"trajectory": sm.input.trajectory, "distance": sm.input.distance,
                     "reference": sm.input.reference})

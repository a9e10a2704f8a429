"""Rule script: the noise realisation of one seed for a case and the heterodyne summary with
which the fast likelihood evaluates its noise term about the model's noise-free best fit, its
bins refined for draws of the model's noise-free posterior (emrigas.heterodyne)."""

import xarray as xr

from emrigas.heterodyne import noise_dataset, posterior_templates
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
with xr.open_dataset(sm.input.posterior) as post:
    samples = post["samples"].values  # equal-weight draws
templates = posterior_templates(like, samples, reference, het["templates"],
                                het["template_scale"], seed)
ds = noise_dataset(like, seed, het, {"case": sm.wildcards.case, "model": sm.wildcards.model},
                   reference_theta=reference, templates=templates)
log.info("heterodyne: %d bins of order %d, %d direct samples, %d points; largest predicted "
         "noise-term error sd over %d posterior draws %.4f (target %g), largest unseen signal "
         "sd %.4f", ds.attrs["n_bins"], ds.attrs["order"], ds.attrs["direct_samples"],
         ds.sizes["point"], len(templates), ds.attrs.get("predicted_sd", float("nan")),
         het["target_sd"], ds.attrs.get("unseen_sd", float("nan")))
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
                     "reference": sm.input.reference, "posterior": sm.input.posterior})

"""Rule script: residual h_inj - h_best of each model's best fit (fit_{model}.nc), full-rate
channels through the exact FFT for the SNR, binned envelopes for paper Fig. 2.

Each fit is checked against its posterior: a posterior sample whose ln L exceeds the best
fit's by more than 0.05 means the optimizer stopped short (logged, flagged in the file)."""

import numpy as np
import xarray as xr

from emrigas.inner_products import inner_product_fft
from emrigas.io import rule_logging, write_netcdf
from emrigas.likelihood import case_likelihood_from_files

sm = snakemake  # noqa: F821
log = rule_logging(sm)
N_BINS = 4000

case, wf = dict(sm.params.case), dict(sm.params.waveform)
fits, post_max = {}, {}
for model in ("torque", "vacuum"):
    with xr.open_dataset(sm.input[f"fit_{model}"]) as fit:
        fits[model] = (fit["theta_best"].values, float(fit.attrs["lnL_best_fast"]))
        truth = fit["theta_injection"].values
    with xr.open_dataset(sm.input[f"posterior_{model}"]) as post:
        post_max[model] = float(post.attrs["logl_max"])
like = case_likelihood_from_files(case, sm.input.trajectory, sm.input.distance, sm.params.flux,
                                  sm.params.trajectory, wf, truth[10:])
exact = like.exact
variables, attrs = {}, {}
edges = np.linspace(0, exact.grid.size, N_BINS + 1).astype(int)
for model, (theta, lnl) in fits.items():
    res = exact.data - exact.template(theta)
    snr = float(np.sqrt(inner_product_fft(res, None, wf["dt_s"], like.noise, like.taper)))
    above = post_max[model] - lnl
    log.info("%s best fit: fast ln L %.5f, best posterior sample %.5f; residual SNR %.4f "
             "(exact FFT)", model, lnl, post_max[model], snr)
    if above > 0.05:
        log.warning("%s: a posterior sample beats the best fit by %.3f in ln L", model, above)
    attrs[f"snr_residual_{model}"] = snr
    attrs[f"posterior_max_above_best_fit_{model}"] = above
    for k, ch in enumerate(("I", "II")):
        variables[f"peak_{ch}_{model}"] = (
            "bin", np.maximum.reduceat(np.abs(res[k]), edges[:-1]),
            {"units": "1", "channel": ch,
             "long_name": f"max |h_inj - h_best| per time bin ({model} model)"})
variables["peak_I_injection"] = ("bin", np.maximum.reduceat(np.abs(exact.data[0]), edges[:-1]),
                                 {"units": "1", "long_name": "max |h_inj| per bin, channel I"})
ds = xr.Dataset(variables, coords={"t_bin": ("bin", exact.grid[edges[:-1]],
                                             {"units": "s", "long_name": "start of each bin"})})
ds.attrs.update(attrs)
ds.attrs.update({"noise_curve": like.noise.label, "taper": wf["taper"], "dt_s": wf["dt_s"],
                 "D_L_Gpc": like.d_l_gpc, "bins": N_BINS,
                 "snr_method": "exact FFT of the full-rate residual; the binned peaks are "
                               "for display (the full residual: python -m emrigas residual)"})
write_netcdf(ds, sm.output.residual, config={"case": case, "waveform": wf,
                                             "trajectory": sm.params.trajectory},
             inputs={"fit_torque": sm.input.fit_torque, "fit_vacuum": sm.input.fit_vacuum})

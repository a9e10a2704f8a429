"""Rule script: residual h_inj - h_best of the maximum-likelihood samples of the torque and the
vacuum posteriors (full-rate channels, exact FFT SNR), paper Fig. 3's data."""

import logging

import numpy as np
import xarray as xr

from emrigas.fluxes import flux_from_config
from emrigas.io import write_netcdf
from emrigas.likelihood import PARAMETERS, CaseLikelihood, inner_product_fft
from emrigas.torques import expected_power_law, torque_from_case, torque_table_of

sm = snakemake  # noqa: F821
logging.basicConfig(filename=sm.log[0], level=logging.INFO, format="%(asctime)s %(message)s")

case, wf = dict(sm.params.case), dict(sm.params.waveform)
flux = flux_from_config(sm.params.flux)
table = torque_table_of(sm.input.torques)
with xr.open_dataset(sm.input.torque) as tq, xr.open_dataset(sm.input.vacuum) as vac:
    d_l = float(tq.attrs["D_L_Gpc"])
    best = {"torque": tq["best_fit"].values, "vacuum": vac["best_fit"].values}
like = CaseLikelihood(case, flux, torque_from_case(case, table), expected_power_law(case, table),
                      sm.params.trajectory, wf, d_l)
exact = like.exact
variables, attrs = {}, {}
for model, free in best.items():
    theta = like.theta_expected.copy()
    if model == "vacuum":
        theta[[PARAMETERS.index("A"), PARAMETERS.index("n")]] = 0.0
        theta[:10] = free
    else:
        theta[:] = free
    res = exact.data - exact.template(theta)
    snr = float(np.sqrt(inner_product_fft(res, None, wf["dt_s"], like.noise, wf["taper"])))
    logging.info("%s best fit: residual SNR %.4f (fast ln L %.4f)", model, snr, like.fast(theta))
    attrs[f"snr_residual_{model}"] = snr
    attrs[f"best_fit_{model}"] = dict(zip(PARAMETERS, map(float, theta)))
    for k, ch in enumerate(("I", "II")):
        variables[f"residual_{ch}_{model}"] = ("t", res[k].astype(np.float32),
                                               {"units": "1", "channel": ch,
                                                "long_name": f"h_inj - h_best ({model} model)"})
ds = xr.Dataset(variables, coords={"t": ("t", exact.grid, {"units": "s"})})
ds.attrs.update(attrs)
ds.attrs.update({"noise_curve": like.noise.label, "taper": wf["taper"], "dt_s": wf["dt_s"],
                 "D_L_Gpc": d_l, "snr_method": "exact FFT of the full-rate residual"})
write_netcdf(ds, sm.output.residual, encoding={"t": {"zlib": True, "shuffle": True}},
             config={"case": case, "waveform": wf, "trajectory": sm.params.trajectory},
             inputs={"posterior": sm.input.torque, "posterior_vacuum": sm.input.vacuum})

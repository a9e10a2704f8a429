"""Rule script: residual h_inj - h_best of the best fits of the torque and the vacuum models
(full-rate channels, exact FFT SNR), paper Fig. 3's data.

The best fit starts from the posterior's maximum-likelihood sample and is polished by a local
BFGS maximisation of the fast ln L (the best of ~1e4 nested samples in 12 dimensions still
sits ~1 below the maximum of ln L, i.e. a residual SNR of ~1.3 even for an exact template).
"""

import logging

import numpy as np
import xarray as xr

from emrigas.fluxes import flux_from_config
from emrigas.io import write_netcdf
from emrigas.likelihood import PARAMETERS, CaseLikelihood, best_fit, inner_product_fft
from emrigas.sampling import Posterior
from emrigas.torques import expected_power_law, torque_from_case, torque_table_of

sm = snakemake  # noqa: F821
logging.basicConfig(filename=sm.log[0], level=logging.INFO, format="%(asctime)s %(message)s")

case, wf = dict(sm.params.case), dict(sm.params.waveform)
flux = flux_from_config(sm.params.flux)
table = torque_table_of(sm.input.torques)
with xr.open_dataset(sm.input.torque) as tq, xr.open_dataset(sm.input.vacuum) as vac:
    d_l = float(tq.attrs["D_L_Gpc"])
    best = {"torque": tq["best_fit"].values, "vacuum": vac["best_fit"].values}
with xr.open_dataset(sm.input.fisher) as fi:
    fisher = fi["fisher"].values
like = CaseLikelihood(case, flux, torque_from_case(case, table), expected_power_law(case, table),
                      sm.params.trajectory, wf, d_l)
exact = like.exact
variables, attrs = {}, {}
for model, sample in best.items():
    theta = like.theta_expected.copy()
    if model == "vacuum":
        theta[[PARAMETERS.index("A"), PARAMETERS.index("n")]] = 0.0
        theta[:10] = sample
    else:
        theta[:] = sample
    fixed = {10: 0.0, 11: 0.0} if model == "vacuum" else {}
    post = Posterior(like.fast, np.full(12, -np.inf), np.full(12, np.inf), fixed)
    free = np.array(post.free)
    start_lnl = like.fast(theta)
    polished, lnl = best_fit(post.loglike, theta[free], fisher[np.ix_(free, free)])
    if lnl > start_lnl:
        theta[free] = polished
    logging.info("%s: ln L %.4f at the best sample, %.4f polished", model, start_lnl, lnl)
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

"""Rule script: a case's 12 x 12 Fisher matrix at its injection (expected torque A, n)."""

import logging

import numpy as np
import xarray as xr

from emrigas.fluxes import flux_from_config
from emrigas.io import write_netcdf
from emrigas.likelihood import PARAMETERS, UNITS, CaseLikelihood
from emrigas.torques import expected_power_law, torque_from_case, torque_table_of

sm = snakemake  # noqa: F821
logging.basicConfig(filename=sm.log[0], level=logging.INFO, format="%(asctime)s %(message)s")

case = dict(sm.params.case)
flux = flux_from_config(sm.params.flux)
with xr.open_dataset(sm.input.waveform) as wf:
    d_l = float(wf.attrs["D_L_Gpc"])
table = torque_table_of(sm.input.torques)
like = CaseLikelihood(case, flux, torque_from_case(case, table),
                      expected_power_law(case, table), sm.params.trajectory,
                      sm.params.waveform, d_l)
fisher = like.fisher()
cov = np.linalg.inv(fisher)
sigma = np.sqrt(np.diag(cov))
for name, s in zip(PARAMETERS, sigma):
    logging.info("sigma(%s) = %.4g", name, s)
coords = {"parameter": list(PARAMETERS), "parameter_2": list(PARAMETERS)}
ds = xr.Dataset(
    {"fisher": (("parameter", "parameter_2"), fisher,
                {"units": "1/(units_i units_j)", "long_name": "Fisher matrix <d_i h|d_j h>"}),
     "covariance": (("parameter", "parameter_2"), cov, {"units": "units_i units_j"}),
     "sigma": ("parameter", sigma, {"units": "see parameter_units",
                                    "long_name": "Fisher 1-sigma (marginal)"}),
     "theta": ("parameter", like.theta_expected, {"units": "see parameter_units",
                                                  "long_name": "injection, expected A and n"}),
     "parameter_units": ("parameter", list(UNITS), {"units": "1"})},
    coords=coords)
ds["parameter"].attrs["units"] = "1"
ds["parameter_2"].attrs["units"] = "1"
ds.attrs.update({"method": "central second differences of the fast ln L for data = the "
                           "power-law template at theta (maximum 0 there)",
                 "noise_curve": like.noise.label, "D_L_Gpc": d_l,
                 "condition_number": float(np.linalg.cond(fisher))})
write_netcdf(ds, sm.output.fisher, config={"case": case, "waveform": sm.params.waveform,
                                           "trajectory": sm.params.trajectory},
             inputs={"waveform": sm.input.waveform, "torques": list(sm.input.torques) or "none"})

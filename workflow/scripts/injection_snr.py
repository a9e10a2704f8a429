"""Rule script: SNR of a case's injection at D = 1 Gpc (exact FFT and envelope) and the D_L
that gives the configured target SNR."""

import logging

import numpy as np
import xarray as xr

from emrigas.constants import YRSID_SI
from emrigas.fluxes import flux_from_config
from emrigas.io import write_netcdf
from emrigas.likelihood import injection_snrs
from emrigas.torques import injection_torque
from emrigas.trajectory import integrate_inspiral

sm = snakemake  # noqa: F821
logging.basicConfig(filename=sm.log[0], level=logging.INFO, format="%(asctime)s %(message)s")

case, wf = dict(sm.params.case), dict(sm.params.waveform)
flux = flux_from_config(sm.params.flux)
torque = injection_torque(case, sm.input.torques)
traj = sm.params.trajectory
tol = {k: traj[k] for k in ("rtol", "atol_r", "atol_phi", "stop_offset") if k in traj}


def inspiral(grid):
    return integrate_inspiral(case["M1"], case["q"], case["a"], case["r0"], case["Phi0"],
                              case["T_obs"] * YRSID_SI, flux, torque, t_out_s=grid, **tol)


snr_exact, snr_env = injection_snrs(case, inspiral, wf["dt_s"], wf["noise_curve"], wf["taper"])
d_l = snr_exact / case["snr"]
logging.info("%s: SNR at 1 Gpc: exact %.4f, envelope %.4f (%.3f%%); D_L = %.4f Gpc for SNR %g",
             sm.wildcards.case, snr_exact, snr_env, 100 * (snr_env / snr_exact - 1), d_l, case["snr"])
ds = xr.Dataset({
    "snr_1gpc_exact": ((), snr_exact, {"units": "1", "long_name": "FFT SNR at D = 1 Gpc"}),
    "snr_1gpc_envelope": ((), snr_env, {"units": "1", "long_name": "envelope SNR at D = 1 Gpc"}),
    "D_L": ((), d_l, {"units": "Gpc", "long_name": "distance giving the target SNR (exact)"}),
})
ds.attrs.update({"noise_curve": wf["noise_curve"], "dt_s": wf["dt_s"], "taper": wf["taper"],
                 "target_snr": case["snr"], "torque_model": torque.label,
                 "D_L_paper_Gpc": case.get("paper", {}).get("D_L_Gpc", np.nan)})
write_netcdf(ds, sm.output.snr, config={"case": case, "waveform": wf},
             inputs={"torques": list(sm.input.torques) or "none"})

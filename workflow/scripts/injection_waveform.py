"""Rule script: a case's LISA injection (h_I, h_II) at the distance that gives its target SNR."""

import logging

import numpy as np
import xarray as xr

from emrigas.constants import YRSID_SI
from emrigas.fluxes import flux_from_config
from emrigas.io import write_netcdf
from emrigas.likelihood import calibrated_injection
from emrigas.noise import noise_from_config
from emrigas.torques import injection_torque
from emrigas.trajectory import case_inspiral

sm = snakemake  # noqa: F821
logging.basicConfig(filename=sm.log[0], level=logging.INFO, format="%(asctime)s %(message)s")

case, wf = dict(sm.params.case), dict(sm.params.waveform)
flux = flux_from_config(sm.params.flux)
torque = injection_torque(case, sm.input.torques)
traj = sm.params.trajectory
inspiral = case_inspiral(case, flux, torque, traj)
noise = noise_from_config(wf, case["T_obs"] * YRSID_SI)
inj = calibrated_injection(case, inspiral, wf["dt_s"], noise, wf["taper"])
logging.info("%s: D_L = %.4f Gpc for SNR %g (exact FFT); envelope SNR there %.4f (%+.3f%%)",
             sm.wildcards.case, inj["D_L_Gpc"], case["snr"], inj["snr"],
             100 * (inj["snr"] / inj["snr_exact"] - 1))
strain = {"units": "1", "long_name": "strain, long-wavelength LISA channel"}
ds = xr.Dataset(
    {"h_I": ("t", inj["h_I"].astype(np.float32), dict(strain, channel="I")),
     "h_II": ("t", inj["h_II"].astype(np.float32), dict(strain, channel="II"))},
    coords={"t": ("t", inj["t_s"], {"units": "s"})})
ds.attrs.update({"snr": inj["snr"], "snr_exact": inj["snr_exact"],
                 "snr_exact_no_taper": inj["snr_exact_no_taper"], "D_L_Gpc": inj["D_L_Gpc"],
                 "D_L_paper_Gpc": case.get("paper", {}).get("D_L_Gpc", np.nan),
                 "noise_curve": noise.label, "dt_s": wf["dt_s"], "taper": wf["taper"],
                 "torque_model": torque.label, "flux_model": flux.source,
                 "snr_method": "snr: envelope integral; snr_exact: FFT of both channels"})
# the uniform time axis compresses ~10x with byte shuffling; the strain barely does
write_netcdf(ds, sm.output.waveform, encoding={"t": {"zlib": True, "shuffle": True}},
             config={"case": case, "waveform": wf, "trajectory": traj},
             inputs={"torques": list(sm.input.torques) or "none",
                     "flux_table": sm.input.flux_table[0] if sm.input.flux_table else "none (4PN)"})

"""Rule script: the distance that gives a case its target SNR, from its stored inspiral, with
the SNRs at that distance and the distance each noise option would give."""

import numpy as np
import xarray as xr

from emrigas.constants import YRSID_SI
from emrigas.injection import calibrate_distance
from emrigas.io import rule_logging, write_netcdf
from emrigas.noise import noise_from_config
from emrigas.trajectory import dense_from_dataset

sm = snakemake  # noqa: F821
log = rule_logging(sm)

case, wf = dict(sm.params.case), dict(sm.params.waveform)
with xr.open_dataset(sm.input.trajectory) as ds:
    inspiral = dense_from_dataset(ds)
noise = noise_from_config(wf, case["T_obs"] * YRSID_SI)
cal = calibrate_distance(case, inspiral, wf["dt_s"], noise, wf["taper"])
log.info("%s: D_L = %.5f Gpc for SNR %g (exact FFT, %s); envelope SNR there %.4f; by noise "
         "option: %s", sm.wildcards.case, cal["D_L_Gpc"], case["snr"], noise.label,
         cal["snr_envelope"], cal["D_L_by_noise"])
options = list(cal["D_L_by_noise"])
ds = xr.Dataset(
    {"D_L_by_noise": ("noise_option", np.array([cal["D_L_by_noise"][o] for o in options]),
                      {"units": "Gpc", "long_name": "distance for the target SNR with each "
                                                    "noise curve, with or without confusion"})},
    coords={"noise_option": ("noise_option", options, {"units": "1"})},
    attrs={k: cal[k] for k in ("D_L_Gpc", "snr_exact", "snr_exact_no_taper", "snr_envelope")})
ds.attrs.update({"snr_target": case["snr"], "noise_curve": noise.label, "taper": wf["taper"],
                 "dt_s": wf["dt_s"], "method": "D_L = SNR_exact(1 Gpc) / target, exact FFT "
                                              "inner product of both channels"})
write_netcdf(ds, sm.output.distance, config={"case": case, "waveform": wf},
             inputs={"trajectory": sm.input.trajectory})

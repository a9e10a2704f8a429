"""Rule script: a case's LISA channels (h_I, h_II) at its calibrated distance, from its stored
inspiral (float32 strain: the likelihoods recompute float64 from the same inspiral)."""

import numpy as np
import xarray as xr

from emrigas.injection import channels
from emrigas.io import rule_logging, write_netcdf
from emrigas.trajectory import dense_from_dataset

sm = snakemake  # noqa: F821
log = rule_logging(sm)

case = dict(sm.params.case)
with xr.open_dataset(sm.input.trajectory) as tr, xr.open_dataset(sm.input.distance) as di:
    inspiral, d_l = dense_from_dataset(tr), float(di.attrs["D_L_Gpc"])
    noise = di.attrs["noise_curve"]
t, h1, h2 = channels(case, inspiral, d_l, sm.params.dt_s)
strain = {"units": "1", "long_name": "strain, long-wavelength LISA channel"}
ds = xr.Dataset({"h_I": ("t", h1.astype(np.float32), dict(strain, channel="I")),
                 "h_II": ("t", h2.astype(np.float32), dict(strain, channel="II"))},
                coords={"t": ("t", t, {"units": "s"})},
                attrs={"D_L_Gpc": d_l, "dt_s": sm.params.dt_s, "noise_curve_of_D_L": noise})
log.info("%s: %d samples at %g s, D_L = %.5f Gpc", sm.wildcards.case, t.size, sm.params.dt_s, d_l)
# the time axis is 0, dt, 2 dt ...: compressed it takes little room; the strain barely compresses
write_netcdf(ds, sm.output.waveform, encoding={"t": {"zlib": True, "shuffle": True},
                                               "h_I": {"zlib": True, "complevel": 1},
                                               "h_II": {"zlib": True, "complevel": 1}},
             config={"case": case, "dt_s": sm.params.dt_s},
             inputs={"trajectory": sm.input.trajectory, "distance": sm.input.distance})

"""Rule script: integrate one case's inspiral and write its trajectory netCDF."""

import logging
import sys

from emrigas.constants import YRSID_SI
from emrigas.fluxes import flux_from_config
from emrigas.io import write_netcdf
from emrigas.torques import TorqueModel, injection_torque
from emrigas.trajectory import inspiral_dataset, run_case

sm = snakemake  # noqa: F821  (injected by Snakemake)
logging.basicConfig(filename=sm.log[0], level=logging.INFO, format="%(asctime)s %(message)s")
sys.stderr = open(sm.log[0], "a")

case = dict(sm.params.case)
flux = flux_from_config(sm.params.flux)
if sm.params.vacuum:
    case["torque"] = {"source": "none"}
    torque = TorqueModel.none()
else:
    torque = injection_torque(case, sm.input.torques)
# the vacuum run continues past T_obs to the ISCO: its t_end_s is the plunge time
ins = run_case(case, flux, torque, sm.params.trajectory, until_plunge=sm.params.vacuum)
logging.info("%s: t_end = %.6e s (%.6f T_obs), plunged = %s, r_end = %.6f, Phi_end = %.6f rad, "
             "%d steps", sm.wildcards.case, ins.t_end_s, ins.t_end_s / (case["T_obs"] * YRSID_SI),
             ins.plunged, ins.r_end, ins.phi_end, ins.n_steps)
ds = inspiral_dataset(ins, case, flux, torque)
write_netcdf(ds, sm.output.trajectory,
             config={"case": case, "flux": sm.params.flux, "trajectory": sm.params.trajectory},
             inputs={"flux_table": sm.input.flux_table[0] if sm.input.flux_table else "none (4PN)",
                     "torques": sm.input.get("torques", []) or "none"})

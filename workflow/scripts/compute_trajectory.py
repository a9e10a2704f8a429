"""Rule script: integrate one case's inspiral and write its trajectory netCDF (with the
integrator's dense output, from which every later stage evaluates it)."""

from emrigas.constants import YRSID_SI
from emrigas.fluxes import flux_from_config
from emrigas.io import rule_logging, write_netcdf
from emrigas.torques import TorqueModel, injection_torque
from emrigas.trajectory import inspiral_dataset, run_case

sm = snakemake  # noqa: F821  (injected by Snakemake)
log = rule_logging(sm)

case, name = dict(sm.params.case), sm.wildcards.case
flux = flux_from_config(sm.params.flux)
torque = TorqueModel.none() if sm.params.vacuum else injection_torque(case, sm.input.torques)
try:
    # the vacuum run continues past T_obs to the ISCO: its t_end_s is the plunge time
    ins = run_case(case, flux, torque, sm.params.trajectory, until_plunge=sm.params.vacuum)
except (ValueError, RuntimeError) as err:
    raise SystemExit(f"case {name}: the inspiral failed: {err}") from None
log.info("%s: t_end = %.6e s (%.6f T_obs), plunged = %s, r_end = %.6f, Phi_end = %.6f rad, "
         "%d steps", name, ins.t_end_s, ins.t_end_s / (case["T_obs"] * YRSID_SI), ins.plunged,
         ins.r_end, ins.phi_end, ins.n_steps)
ds = inspiral_dataset(ins, case, flux, torque)
if sm.params.vacuum and sm.params.r0_half_digit > 0:
    # how much the plunge moves within the rounding of r0 in the paper's Table I
    for sign, key in ((-1, "t_end_s_r0_minus"), (1, "t_end_s_r0_plus")):
        other = dict(case, r0=case["r0"] + sign * sm.params.r0_half_digit)
        ds.attrs[key] = run_case(other, flux, torque, sm.params.trajectory,
                                 until_plunge=True).t_end_s
    ds.attrs["r0_half_digit"] = sm.params.r0_half_digit
    log.info("r0 -+ %g: t_end = %.6e, %.6e s", sm.params.r0_half_digit,
             ds.attrs["t_end_s_r0_minus"], ds.attrs["t_end_s_r0_plus"])
write_netcdf(ds, sm.output.trajectory,
             config={"case": case, "flux": sm.params.flux, "trajectory": sm.params.trajectory},
             inputs={"flux_table": sm.input.flux_table[0] if sm.input.flux_table else "none (4PN)",
                     "torques": sm.input.get("torques", []) or "none"})

"""Rule script: per case, when the vacuum inspiral from Table I's r0 plunges (and how much the
rounding of r0 moves it), its total phase, and how the injection with its disk torque ends
(CSV)."""

import csv

import xarray as xr

from emrigas.constants import YRSID_SI
from emrigas.io import rule_logging

sm = snakemake  # noqa: F821
log = rule_logging(sm)

rows = []
for case, vac_path, inj_path in zip(sm.params.cases, sm.input.trajectories, sm.input.injections):
    with xr.open_dataset(vac_path) as vac, xr.open_dataset(inj_path) as inj:
        at, t_obs = vac.attrs, float(vac.attrs["T_obs"]) * YRSID_SI
        half = float(at.get("r0_half_digit", 0.0))
        rows.append({
            "case": case, "T_obs_yr": at["T_obs"], "plunged": bool(at["plunged"]),
            "t_end_s": f"{at['t_end_s']:.9e}", "t_end_over_T_obs": f"{at['t_end_over_T_obs']:.6f}",
            "r0_half_digit": half,
            "t_end_over_T_obs_r0_minus": f"{at.get('t_end_s_r0_minus', at['t_end_s']) / t_obs:.6f}",
            "t_end_over_T_obs_r0_plus": f"{at.get('t_end_s_r0_plus', at['t_end_s']) / t_obs:.6f}",
            "Phi_phi_total_rad": f"{float(at['Phi_phi_end']) - float(at['Phi0']):.6f}",
            "r_end_M1": f"{float(at['r_end']):.6f}",
            "injection_plunged": bool(inj.attrs["plunged"]),
            "injection_t_end_over_T_obs": f"{inj.attrs['t_end_over_T_obs']:.6f}",
            "injection_r_end_M1": f"{float(inj.attrs['r_end']):.6f}"})
        log.info("%s", rows[-1])
with open(sm.output.table, "w", newline="") as fh:
    writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)

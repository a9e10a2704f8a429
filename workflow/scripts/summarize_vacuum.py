"""Rule script: t_plunge / T_obs and total Phi_phi of every case's vacuum inspiral (CSV)."""

import xarray as xr

from emrigas.io import rule_logging

sm = snakemake  # noqa: F821
log = rule_logging(sm)

LO, HI = 0.98, 1.002  # the range Table I's r0 was chosen for (issue acceptance)
rows = ["case,T_obs_yr,plunged,t_end_s,t_end_over_T_obs,Phi_phi_total_rad,r_end_M1,"
        "plunged_within_0.98_1.002_T_obs"]
for case, path in zip(sm.params.cases, sm.input.trajectories):
    with xr.open_dataset(path) as ds:
        at = ds.attrs
        ratio = float(at["t_end_over_T_obs"])
        total_phase = float(at["Phi_phi_end"]) - float(at["Phi0"])
        ok = bool(at["plunged"]) and LO <= ratio <= HI
        rows.append(f"{case},{at['T_obs']},{bool(at['plunged'])},{at['t_end_s']:.9e},{ratio:.6f},"
                    f"{total_phase:.6f},{float(at['r_end']):.6f},{ok}")
        log.info(rows[-1])
with open(sm.output.table, "w") as fh:
    fh.write("\n".join(rows) + "\n")

"""Rule script: results/paper/claims.md, each claim of resources/paper/claims.yaml beside the
value this workflow regenerates, its verdict and the reason (emrigas.claims)."""

import csv
import json

import xarray as xr
import yaml

from emrigas.claims import Facts, claims_html, claims_markdown, judged
from emrigas.io import rule_logging

sm = snakemake  # noqa: F821
log = rule_logging(sm)
cases = sm.params.cases
facts = Facts()
for row in csv.DictReader(open(sm.input.distances)):
    facts.distances[row["case"]] = {
        "D_L_Gpc": float(row["D_L_Gpc"]),
        "by_noise": {k[8:-1]: float(v) for k, v in row.items() if k.startswith("D_L_Gpc[")}}
for row in csv.DictReader(open(sm.input.plunge)):
    facts.plunge[row["case"]] = {
        "plunged": row["plunged"] == "True", "t_over_T": float(row["t_end_over_T_obs"]),
        "t_over_T_lo": float(row["t_end_over_T_obs_r0_minus"]),
        "t_over_T_hi": float(row["t_end_over_T_obs_r0_plus"]),
        "r0_half_digit": float(row["r0_half_digit"]),
        "injection_plunged": row["injection_plunged"] == "True",
        "injection_r_end": float(row["injection_r_end_M1"])}
for row in csv.DictReader(open(sm.input.inference)):
    facts.fits[(row["case"], row["model"])] = {"lnL": float(row["lnL_best_fit"]),
                                               "snr_residual": float(row["snr_residual"])}
    if row["model"] == "torque":
        facts.inference[row["case"]] = {k: float(v) for k, v in row.items()
                                        if k.startswith(("lnB", "log_volume"))}
for row in csv.DictReader(open(sm.input.n_profile)):
    facts.n_profiles[row["case"]] = {
        "flagged": row["flagged"] == "True", "q05": float(row["sampler_n_q05"]),
        "q95": float(row["sampler_n_q95"]), "within": float(row["within"]),
        "margin": float(row["margin"]), "beyond_interval": row["beyond_interval"] == "True",
        "box_cut": None if row["box_cut"] == "none" else row["box_cut"],
        "near_lo": float(row["near_lo"]), "near_hi": float(row["near_hi"])}
for case, path in zip(sm.params.table_cases, sm.input.torques):
    with xr.open_dataset(path) as ds:
        facts.tables[case] = {k: float(ds.attrs[k]) for k in ("A_expected", "n_fit")}
for case, path in zip(cases, sm.input.posteriors):
    with xr.open_dataset(path) as ds:
        facts.posteriors[(case, "torque")] = {
            "summary": json.loads(ds.attrs["summary"]), "contained": bool(ds.attrs["contained"]),
            "touching": ds.attrs["touching"],
            "sd": dict(zip(ds["parameter"].values, ds["posterior_sd"].values))}
for case, path in zip(cases, sm.input.residuals):
    with xr.open_dataset(path) as ds:
        facts.residuals[case] = float(ds.attrs["snr_residual_torque"])
paths = iter(sm.input.disks)
for case in sm.params.disk_cases:
    for model in ("constant_mach", "constant_opacity"):
        with xr.open_dataset(next(paths)) as ds:
            facts.disks[(case, model)] = dict(ds.attrs)
rows = judged(yaml.safe_load(open(sm.input.claims)), facts)
for path, text in ((sm.output.claims, claims_markdown(rows, sm.params.surrogate)),
                   (sm.output.html, claims_html(rows, sm.params.surrogate))):
    with open(path, "w") as fh:
        fh.write(text)
for c, value, verdict, reason in rows:
    log.info("%s %s: %s -> %s (%s)", c["kind"], c.get("case"), value, verdict, reason)

"""Rule script: per case, evidences of the torque and vacuum models, their Bayes factor, cost,
and whether each vacuum parameter's injection lies in its 90% interval (CSV)."""

import json

import xarray as xr

sm = snakemake  # noqa: F821
vacuum_names = ["lnM1", "lnM2", "a", "r0", "Phi0", "D_L", "cos_theta_S", "phi_S",
                "cos_theta_K", "phi_K"]
rows = ["case,logZ_torque,logZerr_torque,logZ_vacuum,logZerr_vacuum,lnB_torque_vacuum,"
        "calls_torque,calls_vacuum,wall_s_torque,wall_s_vacuum,A_median,A_q05,A_q95,"
        "A_expected,n_median,n_q05,n_q95,n_expected,A_zero_in_90,vacuum_params_in_90,"
        "vacuum_params_outside_90"]
for case, tq_path, vac_path in zip(sm.params.cases, sm.input.torque, sm.input.vacuum):
    with xr.open_dataset(tq_path) as tq, xr.open_dataset(vac_path) as vac:
        t, v = tq.attrs, vac.attrs
        summ = json.loads(t["summary"])
        a, n = summ["A"], summ["n"]
        inside = json.loads(t["vacuum_parameters_in_90"])
        outside = [p for p in vacuum_names if not inside[p]]
        rows.append(",".join(str(x) for x in [
            case, f"{t['logz']:.3f}", f"{t['logzerr']:.3f}", f"{v['logz']:.3f}",
            f"{v['logzerr']:.3f}", f"{t['logz'] - v['logz']:.3f}", t["n_likelihood_calls"],
            v["n_likelihood_calls"], f"{t['wall_time_s']:.1f}", f"{v['wall_time_s']:.1f}",
            f"{a['median']:.4g}", f"{a['q05']:.4g}", f"{a['q95']:.4g}", f"{a['truth']:.4g}",
            f"{n['median']:.4g}", f"{n['q05']:.4g}", f"{n['q95']:.4g}", f"{n['truth']:.4g}",
            a["q05"] <= 0.0 <= a["q95"], not outside, " ".join(outside) or "-"]))
with open(sm.output.table, "w") as fh:
    fh.write("\n".join(rows) + "\n")

"""Rule script: per case and model, the evidence with the prior volume it depends on, the
Bayes factor of the torque model (as sampled, and for the config's reference A, n prior),
the best fit's residual SNR and fitting factor, cost, rounds of the edge test, and per
parameter the posterior sd over the Fisher sigma and the final edge fractions (CSV)."""

import csv
import json

import numpy as np
import xarray as xr

from emrigas.parameters import PARAMETERS

sm = snakemake  # noqa: F821
ref = sm.params.reference_prior
log_ref_volume = float(np.log(ref["A"][1] - ref["A"][0]) + np.log(ref["n"][1] - ref["n"][0]))
rows = []
for i, case in enumerate(sm.params.cases):
    info = {}
    for model in ("torque", "vacuum"):
        with xr.open_dataset(sm.input[model][i]) as post, \
                xr.open_dataset(sm.input[f"fit_{model}"][i]) as fit:
            at, summ = post.attrs, json.loads(post.attrs["summary"])
            names = list(post["parameter"].values)
            row = {"case": case, "model": model, "logZ": f"{at['logz']:.3f}",
                   "logZerr": f"{at['logzerr']:.3f}",
                   "log_prior_volume": f"{at['log_prior_volume']:.4f}",
                   "log_integral_L": f"{at['logz'] + at['log_prior_volume']:.3f}",
                   "rounds": at["rounds"], "contained": bool(at["contained"]),
                   "touching": at["touching"], "calls": at["n_likelihood_calls"],
                   "calls_last_round": at["n_likelihood_calls_last_round"],
                   "wall_s": f"{at['wall_time_s']:.1f}",
                   "lnL_best_fit": f"{fit.attrs['lnL_best_fast']:.4f}",
                   "snr_residual": f"{fit.attrs['snr_residual']:.4f}",
                   "fitting_factor": f"{fit.attrs['fitting_factor']:.8f}",
                   "snr_injected": f"{fit.attrs['snr_data']:.3f}"}
            for p in ("A", "n"):
                s = summ.get(p)
                for k in ("median", "q05", "q95", "truth"):
                    row[f"{p}_{k}"] = "" if s is None else f"{s[k]:.5g}"
            outside = [p for p in names if p not in ("A", "n") and not summ[p]["truth_in_90"]]
            row["vacuum_params_in_90"] = not outside
            row["vacuum_params_outside_90"] = " ".join(outside) or "-"
            sd = dict(zip(names, post["posterior_sd"].values))
            fs = dict(zip(names, post["fisher_sigma"].values))
            e_lo = dict(zip(names, post["round_edge_lower"].values[-1]))
            e_hi = dict(zip(names, post["round_edge_upper"].values[-1]))
            for p in PARAMETERS:
                row[f"sd_over_fisher[{p}]"] = (f"{sd[p] / fs[p]:.3f}" if p in sd
                                               and np.isfinite(fs[p]) else "")
                row[f"edge[{p}]"] = f"{max(e_lo[p], e_hi[p]):.4f}" if p in sd else ""
            if model == "torque":
                lo = post["prior_lower"].sel(parameter=["A", "n"]).values
                hi = post["prior_upper"].sel(parameter=["A", "n"]).values
                row["log_volume_A_n_box"] = f"{np.sum(np.log(hi - lo)):.4f}"
            info[model] = (at["logz"], at["logzerr"], at["log_prior_volume"], row)
    (zt, et, vt, rt), (zv, ev, vv, rv) = info["torque"], info["vacuum"]
    rt["lnB_sampled"] = f"{zt - zv:.3f}"
    rt["lnB_err"] = f"{np.hypot(et, ev):.3f}"
    # shared parameters' volumes cancel; A and n take the reference prior's volume
    rt["lnB_reference_prior"] = f"{(zt + vt) - (zv + vv) - log_ref_volume:.3f}"
    rt["log_volume_A_n_reference"] = f"{log_ref_volume:.4f}"
    rows += [rt, rv]
fields = list(dict.fromkeys(k for r in rows for k in r))
with open(sm.output.table, "w", newline="") as fh:
    writer = csv.DictWriter(fh, fieldnames=fields, restval="")
    writer.writeheader()
    writer.writerows(rows)

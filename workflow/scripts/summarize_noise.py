"""Rule script: the noise study's companion table to claims.md. Per case and model, each
parameter's noise-free posterior median minus its expected value (the paper's bias) against
the spread of the medians over noise realisations (what detector noise alone moves them by),
and the fast-versus-exact checks of the noisy likelihood."""

import csv

import numpy as np
import xarray as xr

from emrigas.io import rule_logging

sm = snakemake  # noqa: F821
log = rule_logging(sm)

PARAMS = ("A", "n")
runs, models = [tuple(r) for r in sm.params.runs], list(sm.params.models)
cases = list(dict.fromkeys(c for c, _ in runs))


def medians(path):
    with xr.open_dataset(path) as ds:
        med = {p: float(np.median(ds["samples"].sel(parameter=p).values)) for p in PARAMS}
        truth = {p: float(ds["injection"].sel(parameter=p).values) for p in PARAMS}
        sd = {p: float(ds["posterior_sd"].sel(parameter=p).values) for p in PARAMS}
        return med, truth, sd, bool(ds.attrs.get("contained", True))


rows = []
for case in cases:
    seeds = [s for c, s in runs if c == case]
    for model in models:
        free, truth, sd_free, _ = medians(f"results/{case}/posterior_{model}.nc")
        noisy = [medians(f"results/{case}/noise{s}/posterior_{model}.nc") for s in seeds]
        for p in PARAMS:
            if model == "vacuum":
                continue
            meds = np.array([n[0][p] for n in noisy])
            spread = float(np.std(meds, ddof=1)) if meds.size > 1 else float("nan")
            bias = free[p] - truth[p]
            rows.append({
                "case": case, "model": model, "parameter": p, "expected": f"{truth[p]:.6g}",
                "noise_free_median": f"{free[p]:.6g}", "bias": f"{bias:.4g}",
                "posterior_sd": f"{sd_free[p]:.4g}",
                "realisations": len(seeds),
                "noisy_medians": " ".join(f"{m:.5g}" for m in meds),
                "median_of_noisy_minus_expected": f"{np.mean(meds) - truth[p]:.4g}",
                "spread_of_medians": f"{spread:.4g}",
                "bias_over_spread": f"{bias / spread:.3g}" if spread > 0 else "",
                "all_contained": all(n[3] for n in noisy)})
fields = list(rows[0]) if rows else ["case"]
with open(sm.output.table, "w", newline="") as fh:
    writer = csv.DictWriter(fh, fieldnames=fields)
    writer.writeheader()
    writer.writerows(rows)

checks = []
for case, seed in runs:
    for model in models:
        with xr.open_dataset(f"results/{case}/noise{seed}/likelihood_check_{model}.nc") as ds:
            exact, diff = ds["lnL_exact"].values, ds["difference"].values
            checks.append({"case": case, "seed": seed, "model": model,
                           "n_points": int(ds.sizes["point"]),
                           "lnL_exact_min": f"{np.min(exact):.4f}",
                           "lnL_exact_max": f"{np.max(exact):.4f}",
                           "max_abs_difference": f"{ds.attrs['max_abs_difference']:.4g}",
                           "mean_difference": f"{np.mean(diff):.4g}",
                           "difference_range": f"{np.ptp(diff):.4g}",
                           "fast_ms_per_call": f"{1e3 * ds.attrs['fast_s_per_call']:.3f}"})
with open(sm.output.checks, "w", newline="") as fh:
    writer = csv.DictWriter(fh, fieldnames=list(checks[0]) if checks else ["case"])
    writer.writeheader()
    writer.writerows(checks)

lines = ["# Noise study: is the paper's bias larger than what noise alone does?", "",
         "Bias = noise-free posterior median minus the expected value (the paper's analysis); "
         "spread = standard deviation of the posterior medians over noise realisations of the "
         "same injection (docs/physics.md section 11). |bias / spread| well above 1: the bias "
         "is a systematic of the torque model, not a noise fluctuation.", "",
         "| case | parameter | expected | noise-free median | bias | spread over "
         "realisations | bias / spread | realisations |", "|---|---|---|---|---|---|---|---|"]
for r in rows:
    lines.append(f"| {r['case']} | {r['parameter']} | {r['expected']} | "
                 f"{r['noise_free_median']} | {r['bias']} | {r['spread_of_medians']} | "
                 f"{r['bias_over_spread']} | {r['realisations']} |")
lines += ["", "Fast minus exact noisy ln L at the best fit and posterior samples "
          "(results/noise/likelihood_accuracy.csv). A difference common to all points shifts "
          "ln Z, not the posterior; its range over the points is what shapes the posterior.", "",
          "| case | seed | max abs difference | mean difference | range over points |",
          "|---|---|---|---|---|"]
lines += [f"| {c['case']} | {c['seed']} | {c['max_abs_difference']} | {c['mean_difference']} "
          f"| {c['difference_range']} |" for c in checks]
lines.append("")
with open(sm.output.markdown, "w") as fh:
    fh.write("\n".join(lines))
log.info("noise study: %d rows, %d checks", len(rows), len(checks))

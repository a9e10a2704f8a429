"""Benchmark: one posterior of a case's model on one core, with the sampler settings of the
config and with reference settings, side by side (calls, wall time, ln Z, widths).

Run: `python benchmarks/sampler.py [--case case2_analytic] [--model torque]
[--reference-slices 15]`. The case's injection, fit and first prior box are computed in
memory as the workflow's rules compute them (no results/ needed); both runs sample the same
box with the same seed, one round, no edge test. The reference is dynesty's default number of
slices for rslice (3 + ndim = 15), the setting of the first whitened-box runs. Prints JSON:
calls and wall time of each, their ratio, ln Z of each with its error, and the ratio of every
parameter's posterior sd (config / reference).
"""

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--case", default="case2_analytic")
    parser.add_argument("--model", default="torque", choices=["torque", "vacuum"])
    parser.add_argument("--reference-slices", type=int, default=15)
    args = parser.parse_args()
    os.sched_setaffinity(0, {0})

    from emrigas.fisher import fit_model
    from emrigas.injection import injection_from_config
    from emrigas.likelihood import case_likelihood
    from emrigas.parameters import PARAMETERS, physical_limits
    from emrigas.sampling import Posterior, initial_box, run, weights_of
    from emrigas.torques import expected_power_law

    cfg = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    sampler = cfg["sampler"]
    inj = injection_from_config(cfg, args.case, ROOT)
    case = inj["case"]
    like = case_likelihood(case, inj["inspiral"], inj["distance"]["D_L_Gpc"], inj["flux"],
                           cfg["trajectory"], cfg["waveform"], expected_power_law(case, inj["table"]))
    limits = physical_limits(inj["flux"].spin_range, sampler["reference_prior"])
    priors = dict(sampler["priors"], **case.get("priors", {}))
    explicit = [k for k, v in priors.items() if isinstance(v, list)]
    t0 = time.perf_counter()
    fit = fit_model(like, args.model, [("injection", like.theta_injection)], explicit, limits)
    fit_s = time.perf_counter() - t0
    basis = np.zeros((len(PARAMETERS), len(fit.free)))
    basis[fit.free] = fit.fisher.white_basis * np.maximum(fit.widths.mean(axis=1),
                                                          sampler["box_floor"])
    fixed = {10: 0.0, 11: 0.0} if args.model == "vacuum" else {}
    box = initial_box(fit.theta, basis, fit.free, priors, limits, fixed)
    settings = {k: sampler[k] for k in ("nlive", "bound", "sample", "dlogz", "walks") if k in sampler}
    runs = {}
    for label, walks in (("config", settings.get("walks")), ("reference", args.reference_slices)):
        s = dict(settings, walks=walks) if walks else {k: v for k, v in settings.items()
                                                       if k != "walks"}
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            res, info = run(Posterior(like.fast, box), s, str(Path(tmp) / "ck.pkl"),
                            seed=sampler.get("seed", 0))
            wall = time.perf_counter() - t0
        w = weights_of(res)
        theta = box.theta(res["samples"])[:, box.free]
        sd = np.sqrt(w @ (theta - w @ theta) ** 2)
        runs[label] = {"slices": walks, "calls": info["n_likelihood_calls"], "wall_s": wall,
                       "logz": float(res["logz"][-1]), "logzerr": float(res["logzerr"][-1]),
                       "sd": dict(zip(box.names, sd.tolist()))}
    c, r = runs["config"], runs["reference"]
    print(json.dumps({"case": args.case, "model": args.model, "fit_s": fit_s, "runs": runs,
                      "calls_ratio": c["calls"] / r["calls"], "wall_ratio": c["wall_s"] / r["wall_s"],
                      "logz_difference": c["logz"] - r["logz"],
                      "logz_combined_error": float(np.hypot(c["logzerr"], r["logzerr"])),
                      "sd_ratio": {k: c["sd"][k] / r["sd"][k] for k in c["sd"]}}, indent=2))


if __name__ == "__main__":
    main()

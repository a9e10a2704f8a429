"""Benchmark and convergence check: one posterior of a case's model on one core, sampled
with several (slices, seed) settings in the same box, side by side (calls, wall time, ln Z,
medians, widths).

Run: `python benchmarks/sampler.py [--case case2_analytic] [--model torque]
[--runs 8:1 15:1 unif:1:1 ...] [--nlive N] [--final-box | --edge-test] [--core 0]`. The case's
injection, fit and first prior box are computed in memory as the workflow's rules compute them
(no results/ needed); every run samples that box, one round, no edge test, with the config's
other sampler settings. `--runs` lists [method:]slices:seed entries, method a dynesty
sampling method (the config's if left out; e.g. unif:1:1), or rslice-python: dynesty's own
rslice move in Python, the baseline of the compiled one that 'rslice' runs on the fast ln L
(`emrigas.rslice`); by default the config's slices
and dynesty's default 3 + ndim = 15, both with the config's seed (with --edge-test only the
config's); `--nlive` replaces the config's live points;
`--final-box` samples instead the last box of the workflow's own run
(`results/<case>/posterior_<model>.nc`); `--edge-test` runs instead the workflow's whole
procedure from the first box (pilot, edge test, its rounds: `sampling.sample_with_edge_test`),
for every setting once with and once without `sampler.edge.pilot_rescale`. Prints JSON: per run
calls (per round with --edge-test), wall time and its us per call, ln Z with its error, ln int
L dtheta (ln Z plus the box's log volume: comparable between boxes), and every parameter's
weighted median and sd;
against the first run, the calls ratio and every parameter's sd ratio and median shift (in the
first run's sd); over all runs, the spread (max - min) of ln Z (of ln int L dtheta with
--edge-test) beside the largest quoted ln Z error. A converged sampler gives spreads within the
errors whatever the seed and the number of slices.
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


METHODS = ("unif", "rwalk", "slice", "rslice", "rslice-python")


class PythonCall:
    """The fast ln L behind a plain Python call: the sampler then takes dynesty's own rslice
    move (``sampling.Posterior.compiled`` is False), the baseline of the compiled one."""

    def __init__(self, like):
        self.like = like

    def __call__(self, theta):
        return self.like(theta)


def slices_seed(text):
    """argparse type of a --runs entry: '[method:]slices:seed', a dynesty sampling method
    (default: the config's) and two non-negative integers (slices >= 1)."""
    *method, slices, seed = text.split(":")
    try:
        if len(method) > 1:
            raise ValueError
        slices, seed = int(slices), int(seed)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: expected [method:]slices:seed, e.g. 8:1 or unif:1:1") from None
    if slices < 1 or seed < 0 or (method and method[0] not in METHODS):
        raise argparse.ArgumentTypeError(
            f"{text!r}: method one of {', '.join(METHODS)}, slices >= 1 and seed >= 0")
    return (method[0] if method else None), slices, seed


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--case", default="case2_analytic")
    parser.add_argument("--model", default="torque", choices=["torque", "vacuum"])
    parser.add_argument("--runs", nargs="+", metavar="SLICES:SEED", type=slices_seed,
                        help="settings to compare (default: the config's slices and 15)")
    parser.add_argument("--nlive", type=int, help="live points of every run (default: config)")
    parser.add_argument("--final-box", action="store_true",
                        help="sample the final box of results/<case>/posterior_<model>.nc instead")
    parser.add_argument("--edge-test", action="store_true",
                        help="run the pilot and edge test, with and without pilot_rescale")
    parser.add_argument("--core", type=int, default=0, help="the one CPU core to run on")
    args = parser.parse_args()
    if args.final_box and args.edge_test:
        parser.error("--final-box and --edge-test: the edge test starts from the first box")
    if args.case not in yaml.safe_load((ROOT / "config/config.yaml").read_text())["cases"]:
        parser.error(f"--case {args.case}: not a case of config/config.yaml")
    os.sched_setaffinity(0, {args.core})

    from dynesty.utils import quantile

    from emrigas.fisher import fit_model
    from emrigas.injection import injection_from_config
    from emrigas.likelihood import case_likelihood
    from emrigas.parameters import physical_limits
    from emrigas.sampling import (Posterior, initial_box, run, sample_with_edge_test,
                                  scaled_basis, weights_of)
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
    basis = scaled_basis(fit.free, fit.fisher.white_basis, fit.widths, sampler["box_floor"])
    fixed = {10: 0.0, 11: 0.0} if args.model == "vacuum" else {}
    box = initial_box(fit.theta, basis, fit.free, priors, limits, fixed)
    if args.final_box:
        box = final_box(box, ROOT / f"results/{args.case}/posterior_{args.model}.nc")
    settings = {k: sampler[k] for k in ("nlive", "bound", "sample", "dlogz", "walks") if k in sampler}
    if args.nlive:
        settings["nlive"] = args.nlive
    seed = sampler.get("seed", 0)
    runs = []
    default_runs = [(None, settings.get("walks", 15), seed)] + \
        ([] if args.edge_test else [(None, 15, seed)])
    for method, slices, run_seed in args.runs or default_runs:
        run_settings = dict(settings, walks=slices, sample=method or settings["sample"])
        lnl = like.fast
        if run_settings["sample"] == "rslice-python":
            lnl, run_settings["sample"] = PythonCall(like.fast), "rslice"
        for rescale in (False, True) if args.edge_test else (None,):
            with tempfile.TemporaryDirectory() as tmp:
                t0 = time.perf_counter()
                if rescale is None:
                    res, info = run(Posterior(lnl, box), run_settings,
                                    str(Path(tmp) / "ck.pkl"), seed=run_seed)
                    run_box, calls = box, info["n_likelihood_calls"]
                else:
                    res, run_box, rounds = sample_with_edge_test(
                        lnl, box, fit.theta, run_settings,
                        dict(sampler["edge"], pilot_rescale=rescale), limits, tmp,
                        {"benchmark": args.case}, seed=run_seed, checkpoint_every=1e9)
                    calls = sum(r["n_likelihood_calls"] for r in rounds)
                wall = time.perf_counter() - t0
            w = weights_of(res)
            theta = run_box.theta(res["samples"])[:, run_box.free]
            sd = np.sqrt(w @ (theta - w @ theta) ** 2)
            median = [float(quantile(col, [0.5], weights=w)[0]) for col in theta.T]
            entry = {"sample": method or settings["sample"], "slices": slices, "seed": run_seed,
                     "nlive": settings["nlive"],
                     "calls": calls, "wall_s": wall, "us_per_call": 1e6 * wall / calls,
                     "logz": float(res["logz"][-1]), "logzerr": float(res["logzerr"][-1]),
                     "ln_int_L": float(res["logz"][-1] + run_box.log_volume),
                     "median": dict(zip(box.names, median)),
                     "sd": dict(zip(box.names, sd.tolist()))}
            if rescale is not None:
                entry.update(pilot_rescale=rescale,
                             calls_per_round=[r["n_likelihood_calls"] for r in rounds],
                             touched=rounds[-1]["touched"])
            runs.append(entry)
    first = runs[0]
    key = "ln_int_L" if args.edge_test else "logz"
    against_first = [
        {"sample": r["sample"], "slices": r["slices"], "seed": r["seed"],
         "pilot_rescale": r.get("pilot_rescale"),
         "calls_ratio": r["calls"] / first["calls"],
         "wall_ratio": r["wall_s"] / first["wall_s"], "logz_difference": r[key] - first[key],
         "sd_ratio": {k: r["sd"][k] / first["sd"][k] for k in box.names},
         "median_shift_in_sd": {k: (r["median"][k] - first["median"][k]) / first["sd"][k]
                                for k in box.names}}
        for r in runs[1:]]
    logz = [r[key] for r in runs]
    print(json.dumps({"case": args.case, "model": args.model, "fit_s": fit_s, "runs": runs,
                      "against_first": against_first, "logz_spread": max(logz) - min(logz),
                      "largest_logz_error": max(r["logzerr"] for r in runs)}, indent=2))


def final_box(box, path):
    """The last round's box of a workflow posterior, with ``box``'s physical limits."""
    from dataclasses import replace

    import xarray as xr

    from emrigas.sampling import final_box as stored_box

    with xr.open_dataset(path) as ds:
        last = stored_box(ds)
    if last.free != box.free:
        raise SystemExit(f"{path}: its free parameters differ from this config's box")
    return replace(last, limits=box.limits)


if __name__ == "__main__":
    main()

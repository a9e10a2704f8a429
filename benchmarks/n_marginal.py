"""Oracle for the torque posterior's n marginal and evidence: nested sampling at fixed n on a
grid, against the workflow's 12-parameter sampler, on the same data.

The 12-parameter posterior is p(n, theta' | d) with theta' the other eleven parameters, and
p(n | d) is proportional to Z(n) = int L(n, theta') dtheta' (the prior is uniform in theta in
every box here, and uniform in n over the reference prior). At each n of the grid this script
fits theta' (n held), builds the 11-parameter box from that fit's Fisher matrix as the
workflow does and samples it with the workflow's whole procedure (pilot, edge test,
``sampling.sample_with_edge_test``), so ln Z(n) = ln int L dtheta' comes with its nested
sampling error. Then

    ln int L dtheta (12 parameters) = ln int Z(n) dn     (trapezoid rule on the grid)
    p(n | d) = Z(n) / int Z dn                          (and its 5/50/95% points)

beside the same two numbers from the 12-parameter sampler run as the ``posterior`` rule runs
it (box from the torque fit, pilot, edge test). Along the A-n ridge of a short signal that
sampler faces a thin curved ridge; at fixed n the ridge is cut across, so each grid run faces a
far easier posterior. Where the two disagree by more than the grid runs' own scatter
(``--repeat``: the middle grid point again with another seed), the 12-parameter sampler has
not converged.

Run: `python benchmarks/n_marginal.py [--case case2_analytic] [--n 0:10:0.5]
[--processes 2] [--repeat 2]`. The case's injection and fits are computed in memory (no
results/ needed). Prints JSON: per grid point the profile ln L (the fit's), ln Z(n) with its
error, the posterior mean and sd of A at that n, calls, rounds, whether the last round still
touched its box, and the coordinates in which the fit at that n lies outside the 12-parameter
sampler's final box (coordinate, value, bounds: where that box cuts the ridge); then the
grid's and the 12-parameter sampler's ln int L dtheta, n quantiles and calls, and the n range
of that box.
"""

import argparse
import json
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
STATE = {}


def grid(text):
    """argparse type of --n: 'lo:hi:step' (inclusive) or a comma-separated list."""
    try:
        if ":" in text:
            lo, hi, step = (float(v) for v in text.split(":"))
            if step <= 0 or hi < lo:
                raise ValueError
            values = np.arange(lo, hi + 0.5 * step, step)
        else:
            values = np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected lo:hi:step or n1,n2,...") from None
    if values.size < 3 or not np.all(np.isfinite(values)):
        raise argparse.ArgumentTypeError(f"{text!r}: need at least 3 finite values of n")
    return np.unique(values)


def _setup(case_name):
    """The case's likelihood, limits, priors and 12-parameter torque fit (once per process)."""
    from emrigas.fisher import fit_model
    from emrigas.injection import injection_from_config
    from emrigas.likelihood import case_likelihood
    from emrigas.parameters import physical_limits
    from emrigas.torques import expected_power_law

    cfg = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    sampler = cfg["sampler"]
    inj = injection_from_config(cfg, case_name, ROOT)
    case = inj["case"]
    like = case_likelihood(case, inj["inspiral"], inj["distance"]["D_L_Gpc"], inj["flux"],
                           cfg["trajectory"], cfg["waveform"],
                           expected_power_law(case, inj["table"]))
    limits = physical_limits(inj["flux"].spin_range, sampler["reference_prior"])
    priors = dict(sampler["priors"], **case.get("priors", {}))
    explicit = [k for k, v in priors.items() if isinstance(v, list)]
    fit = fit_model(like, "torque", [("injection", like.theta_injection)], explicit, limits)
    STATE.update(cfg=cfg, like=like, limits=limits, priors=priors, explicit=explicit, fit=fit)


def _sample(fit, fixed, seed, label):
    """The workflow's procedure (pilot, edge test) in the box of ``fit``; returns a summary."""
    from emrigas.parameters import PARAMETERS
    from emrigas.sampling import (initial_box, sample_with_edge_test, scaled_basis,
                                  weights_of)

    sampler = STATE["cfg"]["sampler"]
    basis = scaled_basis(fit.free, fit.fisher.white_basis, fit.widths, sampler["box_floor"])
    box = initial_box(fit.theta, basis, fit.free, STATE["priors"], STATE["limits"], fixed)
    settings = {k: sampler[k] for k in ("nlive", "bound", "sample", "dlogz", "walks")
                if k in sampler}
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        res, run_box, rounds = sample_with_edge_test(
            STATE["like"].fast, box, fit.theta, settings, sampler["edge"], STATE["limits"], tmp,
            {"benchmark": label}, seed=seed, checkpoint_every=1e9)
    n_index, a_index = PARAMETERS.index("n"), PARAMETERS.index("A")
    theta, w = run_box.theta(res["samples"]), weights_of(res)
    a_mean = w @ theta[:, a_index]
    return {"ln_int_L": float(res["logz"][-1] + run_box.log_volume),
            "A_mean": float(a_mean), "A_sd": float(np.sqrt(w @ (theta[:, a_index] - a_mean) ** 2)),
            "error": float(res["logzerr"][-1]),
            "calls": int(sum(r["n_likelihood_calls"] for r in rounds)), "rounds": len(rounds),
            "touched": [list(t) for t in rounds[-1]["touched"]],
            "wall_s": time.perf_counter() - t0,
            "n_samples": theta[:, n_index], "weights": w,
            "box": run_box, "theta_fit": fit.theta}


def at_fixed_n(task):
    """ln Z(n) at one grid point: the fit with n held there, then the 11-parameter box."""
    from emrigas.fisher import FisherError, fit_model
    from emrigas.parameters import PARAMETERS

    n, seed, neighbour = task
    n_index = PARAMETERS.index("n")
    starts = []
    for label, theta in (("12-parameter fit", STATE["fit"].theta), ("nearest grid fit", neighbour)):
        if theta is not None:
            start = np.array(theta, float)
            start[n_index] = n
            starts.append((label + " moved to this n", start))
    try:
        fit = fit_model(STATE["like"], "torque", starts, STATE["explicit"] + ["n"],
                        STATE["limits"])
    except FisherError as err:  # reported, and left out of the quadrature
        return {"n": float(n), "seed": seed, "failed": str(err)}
    out = _sample(fit, {n_index: float(n)}, seed, f"n={n}")
    for key in ("n_samples", "weights", "box"):
        del out[key]
    out["theta_fit"] = out["theta_fit"].tolist()
    return {"n": float(n), "seed": seed, "profile_lnL": float(fit.lnl), **out}


def at_fixed_n_retried(pool, task, first_error):
    """``at_fixed_n`` again with a second start, recording why the first attempt failed."""
    out = pool.submit(at_fixed_n, task).result()
    out["first_attempt_failed"] = first_error
    return out


def box_coordinates(box, theta):
    """The sampling coordinates x of ``theta`` in ``box`` (the inverse of ``Box.theta``)."""
    white, direct = list(box.white), list(box.direct)
    z = np.linalg.solve(box.basis[white, :], (theta - box.center)[white])
    return np.concatenate([z, theta[direct]])


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--case", default="case2_analytic")
    parser.add_argument("--n", type=grid, default=grid("0:10:0.5"),
                        help="grid of n: lo:hi:step (inclusive) or n1,n2,... "
                             "(within the reference prior)")
    parser.add_argument("--processes", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=2,
                        help="seed of a second run at the grid's middle point (0: none)")
    args = parser.parse_args()
    from emrigas.parameters import PARAMETERS
    from emrigas.sampling import marginal_on_grid

    cfg = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    if args.case not in cfg["cases"]:
        parser.error(f"--case {args.case}: not a case of config/config.yaml")
    n_lo, n_hi = cfg["sampler"]["reference_prior"]["n"]
    if args.n[0] < n_lo or args.n[-1] > n_hi:
        parser.error(f"--n: the grid [{args.n[0]}, {args.n[-1]}] leaves the reference prior "
                     f"sampler.reference_prior.n = [{n_lo}, {n_hi}]")
    if args.processes < 1:
        parser.error(f"--processes {args.processes}: need >= 1")
    seed = cfg["sampler"].get("seed", 0)
    tasks = [(float(n), seed, None) for n in args.n]
    if args.repeat:
        tasks.append((float(args.n[args.n.size // 2]), args.repeat, None))
    with ProcessPoolExecutor(args.processes, initializer=_setup, initargs=(args.case,)) as pool:
        full = pool.submit(full_posterior)
        points = list(pool.map(at_fixed_n, tasks))
        # a fit that failed from the 12-parameter fit is retried from its nearest grid
        # point's fit as well (near the prior's edges the ridge bends away from the first)
        done = [p for p in points if "failed" not in p]
        for k, p in enumerate(points):
            if "failed" in p and done:
                near = min(done, key=lambda q: abs(q["n"] - p["n"]))
                points[k] = at_fixed_n_retried(pool, (p["n"], p["seed"], near["theta_fit"]),
                                               p["failed"])
        full = full.result()
    box = full.pop("box")
    full.pop("theta_fit")
    full["box_n_range"] = [float(v[PARAMETERS.index("n")]) for v in box.extent()]
    for p in points:  # is the ridge at this n inside the box the 12-parameter sampler used?
        if "theta_fit" in p:
            x = box_coordinates(box, np.array(p.pop("theta_fit")))
            p["fit_outside_12_parameter_box"] = [
                [name, float(v), float(lo), float(hi)]
                for name, v, lo, hi in zip(box.coordinates, x, box.lower, box.upper)
                if not lo <= v <= hi]
    main_points = [p for p in points if p["seed"] == seed and "failed" not in p]
    if len(main_points) < 3:
        raise SystemExit("fewer than 3 grid points have a fit: "
                         + json.dumps([p for p in points if "failed" in p]))
    ln_int, ln_int_err, quantiles = marginal_on_grid(
        [p["n"] for p in main_points], [p["ln_int_L"] for p in main_points],
        [p["error"] for p in main_points])
    ln_z = np.array([p["ln_int_L"] for p in main_points])
    print(json.dumps({
        "case": args.case, "grid": points,
        "grid_result": {"ln_int_L": ln_int, "error": ln_int_err,
                        "n_quantiles_5_50_95": quantiles,
                        "calls": int(sum(p["calls"] for p in main_points)),
                        "edge_of_grid_lnZ_below_max": [float(ln_z.max() - ln_z[0]),
                                                       float(ln_z.max() - ln_z[-1])]},
        "twelve_parameter_sampler": full,
        "ln_int_L_grid_minus_sampler": ln_int - full["ln_int_L"]}, indent=2))


def full_posterior():
    """The 12-parameter torque posterior as the ``posterior`` rule samples it."""
    from dynesty.utils import quantile

    out = _sample(STATE["fit"], {}, STATE["cfg"]["sampler"].get("seed", 0), "12 parameters")
    out["n_quantiles_5_50_95"] = [float(v) for v in quantile(out.pop("n_samples"),
                                                              [0.05, 0.5, 0.95],
                                                              weights=out.pop("weights"))]
    return out


if __name__ == "__main__":
    main()

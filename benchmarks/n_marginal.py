"""Oracle for the torque posterior's n marginal and evidence: nested sampling at fixed n on a
grid, against the workflow's 12-parameter sampler, on the same data.

The 12-parameter posterior is p(n, theta' | d) with theta' the other eleven parameters, and
p(n | d) is proportional to Z(n) = int L(n, theta') dtheta' (the prior is uniform in theta in
every box here, and uniform in n over the reference prior). At each n of the grid this script
fits theta' (n held), builds the 11-parameter box from that fit's Fisher matrix as the
workflow does and samples it with the workflow's whole procedure (pilot, edge test:
``slices.sample_slices`` on that one node), so ln Z(n) = ln int L dtheta' comes with its nested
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
error, the posterior mean and sd of A at that n, calls, rounds, whether its last round was
contained, and the coordinates in which the fit at that n lies outside the 12-parameter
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


def _settings():
    """The sampler settings of config/config.yaml's sampler section."""
    sampler = STATE["cfg"]["sampler"]
    return {k: sampler[k] for k in ("nlive", "bound", "sample", "dlogz", "walks") if k in sampler}


def _a_moments(theta, weights):
    """(mean, sd) of A over weighted 12-vectors."""
    from emrigas.parameters import INDEX

    a = theta[:, INDEX["A"]]
    mean = weights @ a
    return float(mean), float(np.sqrt(weights @ (a - mean) ** 2))


def at_fixed_n(task):
    """ln Z(n) at one grid point: the fit with n held there, then the 11-parameter box
    (``slices.sample_slices`` on this one node)."""
    from emrigas.slices import case_fit_at, sample_slices

    n, seed, neighbour = task
    sampler = STATE["cfg"]["sampler"]
    fit_at = case_fit_at(STATE["like"], STATE["explicit"], STATE["limits"], sampler["box_floor"])
    start = STATE["fit"].theta if neighbour is None else np.asarray(neighbour, float)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        s, = sample_slices(STATE["like"].fast, fit_at, [n], start, STATE["priors"],
                           STATE["limits"], _settings(), sampler["edge"], tmp,
                           {"benchmark": f"n={n}"}, seed=seed)
    if s.status != "sampled":  # reported, and left out of the quadrature
        return {"n": float(n), "seed": seed, "failed": s.message}
    if s.missed:  # as in the coverage test's n marginal (slices.marginal_nodes)
        return {"n": float(n), "seed": seed, "failed": "the sampler missed the fit's peak",
                "ln_int_L_lower_bound": s.ln_int_l}
    a_mean, a_sd = _a_moments(s.theta, s.weights)
    return {"n": float(n), "seed": seed, "profile_lnL": s.profile_lnl, "ln_int_L": s.ln_int_l,
            "error": s.error, "A_mean": a_mean, "A_sd": a_sd, "calls": s.calls,
            "rounds": s.rounds, "contained": s.contained,
            "wall_s": time.perf_counter() - t0, "theta_fit": s.theta_fit.tolist()}


def at_fixed_n_retried(pool, task, first_error):
    """``at_fixed_n`` again with a second start, recording why the first attempt failed."""
    out = pool.submit(at_fixed_n, task).result()
    out["first_attempt_failed"] = first_error
    return out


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
    full["box_n_range"] = [float(v[PARAMETERS.index("n")]) for v in box.extent()]
    for p in points:  # is the ridge at this n inside the box the 12-parameter sampler used?
        if "theta_fit" in p:
            x = box.coordinates_of(np.array(p.pop("theta_fit")))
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
    """The 12-parameter torque posterior as the ``posterior`` rule samples it (box from the
    torque fit, pilot, edge test)."""
    from dynesty.utils import quantile

    from emrigas.parameters import INDEX
    from emrigas.sampling import (initial_box, sample_with_edge_test, scaled_basis,
                                  weights_of)

    sampler, fit = STATE["cfg"]["sampler"], STATE["fit"]
    basis = scaled_basis(fit.free, fit.fisher.white_basis, fit.widths, sampler["box_floor"])
    box = initial_box(fit.theta, basis, fit.free, STATE["priors"], STATE["limits"])
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        res, run_box, rounds = sample_with_edge_test(
            STATE["like"].fast, box, fit.theta, _settings(), sampler["edge"], STATE["limits"],
            tmp, {"benchmark": "12 parameters"}, seed=sampler.get("seed", 0),
            checkpoint_every=1e9)
    theta, w = run_box.theta(res["samples"]), weights_of(res)
    a_mean, a_sd = _a_moments(theta, w)
    return {"ln_int_L": float(res["logz"][-1] + run_box.log_volume),
            "error": float(res["logzerr"][-1]), "A_mean": a_mean, "A_sd": a_sd,
            "n_quantiles_5_50_95": [float(v) for v in quantile(theta[:, INDEX["n"]],
                                                                [0.05, 0.5, 0.95], weights=w)],
            "calls": int(sum(r["n_likelihood_calls"] for r in rounds)), "rounds": len(rounds),
            "touched": [list(t) for t in rounds[-1]["touched"]],
            "wall_s": time.perf_counter() - t0, "box": run_box}


if __name__ == "__main__":
    main()

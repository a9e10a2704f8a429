"""One coverage injection's slice at its true n, sampled again under other sampler settings:
does its ln I or the truth's quantiles depend on the slice box's width, the live points or
the slices per move (docs/history.md, the coverage test's tables)?

The injection is rebuilt from the workflow's own files: `results/coverage/injections/<i>.nc`
(its truth and noise seed) and the coverage case's fit, trajectory and distance. The rebuild
is checked against the file: the same ln L at the truth, and the same coverage box. Its slice
at the true n is then the fit with n held there and the workflow's procedure (pilot, edge
test with the coverage test's max_rounds, recentring: ``slices.sample_slices`` on that one
node, with the box as support), once per setting, in the job's pinned kernels (it restarts
itself with them). Its sampler's seed is (index + ``--seed``) x 1009, where the rule's slice
had index x 1009 + k, k its node's place on the rule's grid: another random run of the slice.

Run: `python benchmarks/coverage_slice.py --index 2 --runs 8:100:8 16:100:8 8:600:8 [--seed 0]
[--cpu 1] [--line 21] [--face-starts 100:10 1000:20] [--fits K]`. With `--fits K` it makes,
instead of any run, the fits of the injection's first K nodes in the slices' order (the coverage
rule's grid and the true n; each from the nearest fit already made and from the truth, moved to
the node) twice, node by node side by side: with the phase alignment's windows of continuation
in time and, as the coverage rule makes them, without (again with them where a fit falls
``slices.REFIT_DROP`` below the nearest one). It prints per node the seconds and ln L of each;
each variant follows its own chain of nearest fits. With `--line K` it first prints the
fit at the true n (as the slice makes it, from the truth), the optimiser's ln L at each accepted
step from the truth, ln L minus the fit's at K points on the straight line from the fit to the
truth, and the exact FFT ln L minus the fast one at both ends. A chord that dips far below both
ends while the optimiser climbs from the truth in small steps shows a curved ridge joining them
(a second maximum would stop the climb). Each run is half-width (sigma):nlive:slices per move.
Prints one JSON line per run: calls, rounds, whether the slice's last box holds the truth, ln I
and its error, the best ln L, the truth's ln L below it, and the truth's quantile in each
parameter's marginal of the slice. With `--face-starts NEAREST:STARTS ...` each face test of the
runs also prints, per face, the highest ln L (minus the samples' best) found by full searches
from the fit and the STARTS best of the NEAREST samples put on the face, with each setting's
calls, and where the workflow's own starts came from: the ranks, by distance to the face and by
ln L, of the samples whose projections start its searches. The runs themselves go on with the
workflow's face test.
"""

import argparse
import json
import logging
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

ROOT = Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--index", type=int, default=2, help="coverage injection index")
    parser.add_argument("--runs", nargs="+", default=["8:100:8"],
                        help="settings, each half-width:nlive:walks")
    parser.add_argument("--seed", type=int, default=0, help="added to the injection's seed")
    parser.add_argument("--cpu", type=int, default=None, help="pin to this CPU")
    parser.add_argument("--line", type=int, default=0,
                        help="points of ln L on the line from the true-n fit to the truth")
    parser.add_argument("--fits", type=int, default=0,
                        help="compare the first K node fits with and without windows")
    parser.add_argument("--face-starts", nargs="*", default=[],
                        help="face-search settings to compare, each nearest:starts")
    args = parser.parse_args()
    runs = []
    for spec in args.runs:
        try:
            width, nlive, walks = spec.split(":")
            runs.append((float(width), int(nlive), int(walks)))
        except ValueError:
            parser.error(f"--runs {spec!r}: expected half-width:nlive:walks, e.g. 8:100:8")
    try:
        face_settings = [tuple(int(v) for v in spec.split(":")) for spec in args.face_starts]
    except ValueError:
        parser.error(f"--face-starts {args.face_starts}: expected nearest:starts, e.g. 100:10")
    if face_settings:
        _compare_face_starts(face_settings)
    path = ROOT / f"results/coverage/injections/{args.index}.nc"
    if not path.exists():
        parser.error(f"{path} is missing: run `snakemake {path.relative_to(ROOT)}` first")
    from emrigas.numerics import pinned_environment
    # the kernels and the one BLAS thread the rule's job ran with (the Snakefile pins them;
    # otherwise a fit's last bits, and with them every slice, re-roll: README, Reproducibility)
    pins = dict(pinned_environment(), OPENBLAS_NUM_THREADS="1")
    if any(os.environ.get(k) != v for k, v in pins.items()):  # numpy is loaded: start again
        os.execve(sys.executable, [sys.executable, *sys.argv], dict(os.environ, **pins))
    if args.cpu is not None:
        os.sched_setaffinity(0, {args.cpu})

    from emrigas.coverage import (coverage_box, fit_center_sigma, injection_likelihoods,
                                  truth_quantiles)
    from emrigas.likelihood import case_likelihood_from_files
    from emrigas.parameters import INDEX, PARAMETERS, physical_limits
    from emrigas.slices import (CENTRE_DROP, REFIT_DROP, case_basis_at, case_fit_at,
                                sample_slices)

    n_index = INDEX["n"]
    cfg = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    cov = cfg["coverage"]
    with xr.open_dataset(path) as ds:
        truth = ds["injection"].values
        lower_file = ds["prior_lower"].values
        noise_seed, lnl_file = int(ds.attrs["noise_seed"]), float(ds["truth_lnl"])
    base_case = dict(cfg["cases"][cov["case"]])
    res = ROOT / "results" / cov["case"]
    base = case_likelihood_from_files(base_case, res / "injection/trajectory.nc",
                                      res / "distance.nc", cfg["flux"], cfg["trajectory"],
                                      cfg["waveform"])
    limits = physical_limits(base.flux.spin_range, cfg["sampler"]["reference_prior"])
    spec = dict(cfg["sampler"]["priors"], **base_case.get("priors", {}))
    explicit = {k: v for k, v in spec.items() if isinstance(v, list) and k != "n"}
    with xr.open_dataset(res / "fit_torque.nc") as fit:
        center, sigma = fit_center_sigma(fit)
    box = coverage_box(center, sigma, cov["half_width_sigma"], cov["n_range"], limits, explicit)
    if not np.allclose(box.extent()[0], lower_file):
        raise SystemExit(f"{path}: its box is not the one the current fit gives; rerun it")
    het = {k: cfg["noise"][k] for k in ("refine_to_s", "order", "direct_s")}
    het["n_bins"] = cov["n_bins"]
    _, _, like = injection_likelihoods(base, base_case, truth, cfg["trajectory"],
                                       cfg["waveform"], het, noise_seed)
    lnl_truth = like.fast(truth)
    if not abs(lnl_truth - lnl_file) < 1e-3:
        raise SystemExit(f"{path}: ln L(truth) {lnl_truth} here against {lnl_file} in the file")
    if args.fits:
        _compare_fits(like, explicit, limits, cfg["sampler"]["box_floor"], cov, truth,
                      args.fits, args.index)
        return
    fit_at = case_fit_at(like, list(explicit), limits, cfg["sampler"]["box_floor"],
                         refit_drop=REFIT_DROP)
    if args.line:  # the fit the slice at the true n starts from, with its trace
        fit = fit_at(truth[n_index], [("the truth", truth)])
        steps = np.linspace(0.0, 1.0, args.line)
        along = [like.fast(fit.theta + s * (truth - fit.theta)) - fit.lnl for s in steps]
        print(json.dumps({"index": args.index, "fit_lnl": fit.lnl,
                          "truth_below_fit": fit.lnl - lnl_truth,
                          "fit": dict(zip(PARAMETERS, fit.theta.tolist())),
                          "climb_from_truth": [[stage, k, round(v - fit.lnl, 3)]
                                               for stage, k, v in fit.trace],
                          "line": {f"{s:.3f}": round(v, 3) for s, v in zip(steps, along)},
                          "exact_minus_fast": {"fit": like.exact(fit.theta) - fit.lnl,
                                               "truth": like.exact(truth) - lnl_truth}}),
              flush=True)
    lower, upper = box.extent()
    priors = {k: v for k, v in spec.items() if k not in explicit and k != "n"}
    priors.update({k: [float(lower[INDEX[k]]), float(upper[INDEX[k]])] for k in explicit})
    # as workflow/scripts/coverage_injection.py calls it (the coverage test's max_rounds, a
    # slice whose fit lies outside the box recentred in the basis of the point it moves to)
    edge = dict(cfg["sampler"]["edge"], **{k: cov[k] for k in ("max_rounds",) if k in cov})
    basis_at = case_basis_at(like, limits, cfg["sampler"]["box_floor"])
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")  # to stderr
    log = logging.getLogger("coverage_slice")
    for width, nlive, walks in runs:
        settings = {k: cfg["sampler"][k] for k in ("bound", "sample", "dlogz")}
        settings.update({k: cov[k] for k in ("maxcall",) if k in cov})
        settings.update(nlive=nlive, walks=walks)
        t0 = time.perf_counter()
        with tempfile.TemporaryDirectory() as tmp:
            (s,) = sample_slices(like.fast, fit_at, np.array([truth[n_index]]), truth,
                                 dict(priors, default_width_sigma=width), limits, settings,
                                 edge, tmp, {"benchmark": args.index},
                                 seed=args.index + args.seed, support=box,
                                 centre_drop=CENTRE_DROP, basis_at=basis_at, log=log)
        out = {"index": args.index, "half_width_sigma": width, "nlive": nlive, "walks": walks,
               "seed": args.index + args.seed, "status": s.status,
               "wall_s": round(time.perf_counter() - t0, 1)}
        if s.status == "sampled":
            u = truth_quantiles(s.theta, s.weights / s.weights.sum(), truth)
            best = float(np.max(s.logl))
            out.update(calls=s.calls, rounds=s.rounds, contained=s.contained,
                       box_holds_truth=bool(s.holds_start), ln_int_l=s.ln_int_l,
                       error=s.error, best_lnl=best,
                       truth_below_best=best - lnl_truth,
                       truth_quantile={p: round(float(q), 4) for p, q in
                                       zip(PARAMETERS, u) if p != "n"})
        print(json.dumps(out), flush=True)


def _compare_fits(like, explicit, limits, box_floor, cov, truth, count, index):
    """The node fits with and without the phase alignment's windows (module docstring)."""
    from emrigas.parameters import INDEX
    from emrigas.slices import REFIT_DROP, SliceFitError, case_fit_at, node_order

    n_index = INDEX["n"]
    # the coverage rule's nodes: the grid and the true n
    nodes = np.arange(cov["n_range"][0], cov["n_range"][1] + 0.5 * cov["n_step"], cov["n_step"])
    nodes = np.union1d(nodes[nodes <= cov["n_range"][1]], [truth[n_index]])
    variants = {"windows": None, "coverage_rule": REFIT_DROP}
    fit_at = {name: case_fit_at(like, list(explicit), limits, box_floor, refit_drop=drop)
              for name, drop in variants.items()}
    made = {name: [] for name in variants}
    for k in node_order(nodes, truth[n_index])[:count]:
        n = float(nodes[k])
        out = {"index": index, "n": n}
        for name in variants:
            starts = [("the truth", truth)]
            if made[name]:
                near_n, near = min(made[name], key=lambda f: abs(f[0] - n))
                starts.insert(0, (f"the fit at n = {near_n:.4g}", near))
            moved = []
            for label, theta in starts:
                theta = np.array(theta, float)
                theta[n_index] = n
                moved.append((label, theta))
            t0 = time.perf_counter()
            try:
                fit = fit_at[name](n, moved)
            except SliceFitError as err:
                out[name] = {"s": round(time.perf_counter() - t0, 1), "failed": str(err)}
                continue
            made[name].append((n, fit.theta))
            out[name] = {"s": round(time.perf_counter() - t0, 1), "lnl": fit.lnl}
        if all("lnl" in out[name] for name in variants):
            out["lnl_coverage_rule_minus_windows"] = (out["coverage_rule"]["lnl"]
                                                      - out["windows"]["lnl"])
        print(json.dumps(out), flush=True)


def _compare_face_starts(settings):
    """Make each face test of this process also print the face maxima under ``settings``
    (full searches) and the ranks of the workflow's own projected starts (module docstring)."""
    import emrigas.sampling as sampling

    workflow_face_maxima = sampling.face_maxima

    def face_maxima(post, samples, logl, floor, *args, **kwargs):
        ref = float(np.max(logl[np.isfinite(logl)]))
        box, ok = post.box, np.isfinite(logl)
        by_lnl = np.empty(ok.sum(), int)
        by_lnl[np.argsort(-logl[ok])] = np.arange(ok.sum())
        starts = {}
        for k, name in enumerate(box.coordinates):
            for side, bound in (("lower", box.lower[k]), ("upper", box.upper[k])):
                near, _, values = sampling.nearest_on_face(post, samples[ok], k, bound)
                best = np.argsort(-values)[:sampling.FACE_STARTS]
                starts[f"{name} {side}"] = [[int(j), int(by_lnl[near[j]])] for j in best]
        out = {"workflow_start_ranks_distance_lnl": starts}
        for nearest, n_starts in settings:
            counted = sampling._Counted(post)
            found = workflow_face_maxima(counted, samples, logl, np.inf, nearest=nearest,
                                         starts=n_starts)
            out[f"{nearest}:{n_starts}"] = {"calls": counted.calls, "below_best": {
                f"{n} {s}": round(ref - v, 2) for n, s, v in found}}
        print(json.dumps({"face_test": out}), flush=True)
        return workflow_face_maxima(post, samples, logl, floor, *args, **kwargs)

    sampling.face_maxima = face_maxima


if __name__ == "__main__":
    main()

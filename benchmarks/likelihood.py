"""Benchmark: the fast ln L of case 1 (4 yr) on one core, this checkout against a baseline
revision in one process, interleaved, plus the exact FFT ln L for scale and this checkout's
fast ln L on noisy data against its noise-free one, timed interleaved on the same data: if
`results/` holds them, the workflow's own case-1 data and noise summary
(`results/case1/noise1/noise_torque.nc`, bins refined for its posterior) at its best fit moved
as below, else this benchmark's data with the config's starting bins about the injection.

Run: `python benchmarks/likelihood.py [--baseline 74ad8c9] [--blocks 30] [--block 200]`. The
baseline's package is extracted with `git archive` and imported beside this checkout's as
`emrigas_baseline`, in one process pinned to CPU 0: the two are timed in alternating blocks
of calls, so that the machine's drifts (up to 2x on the 2-core machine, over seconds to
minutes) cancel in the per-block ratio. The data are case 1 injected with the power law the
workflow expects for it (A = 1.869e-5, n = 4) at D_L = 2.286 Gpc, so no results/ are needed;
theta is off the injection (r0 + 2e-7 M1, n + 0.01) so that template and data differ. Prints
JSON with each version's best and median block median, the median and quartiles of the
per-block ratio, and both ln L values (they must agree to the quadrature error).
"""

import argparse
import json
import os
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# how a package builds case 1's likelihood: the API changed at the likelihood's split
# (``case_likelihood`` since then, ``CaseLikelihood`` before)
BUILD = {
    "case_likelihood": """
inspiral = {pkg}.trajectory.run_case(case, flux, torque, cfg["trajectory"]).dense
like = {pkg}.likelihood.case_likelihood(case, inspiral, 2.286, flux, cfg["trajectory"],
                                        cfg["waveform"], (amp, n))
theta = like.theta_injection.copy()
""",
    "CaseLikelihood": """
like = {pkg}.likelihood.CaseLikelihood(case, flux, torque, (amp, n), cfg["trajectory"],
                                      cfg["waveform"], 2.286)
theta = like.theta_expected.copy()
""",
}

DRIVER = """
import importlib, json, os, statistics, sys, time
import yaml
os.sched_setaffinity(0, {{0}})
root = {root!r}
cfg = yaml.safe_load(open(root + "/config/config.yaml"))
case, amp, n = cfg["cases"]["case1"], 1.869e-5, 4.0
versions = {{}}
for name, pkg, api in (("current", "emrigas", "case_likelihood"),
                       ("baseline", "emrigas_baseline", {baseline_api!r})):
    for mod in ("likelihood", "trajectory", "fluxes", "torques"):
        importlib.import_module(pkg + "." + mod)
    scope = {{"cfg": cfg, "case": case, "amp": amp, "n": n, pkg: sys.modules[pkg],
              "flux": sys.modules[pkg + ".fluxes"].flux_from_config(cfg["flux"], root),
              "torque": sys.modules[pkg + ".torques"].TorqueModel.power_law(amp, n)}}
    exec({build!r}[api].format(pkg=pkg), scope)
    like, theta = scope["like"], scope["theta"]
    theta[3] += 2e-7
    theta[11] += 0.01
    like.fast(theta)  # compile and warm the caches
    versions[name] = (like, theta)
    if name == "current":
        current_scope = scope
# alternating blocks: the machine's drifts cancel in each block's ratio
blocks = {{"current": [], "baseline": []}}
for _ in range({n_blocks}):
    for name, (like, theta) in versions.items():
        times = []
        for _ in range({block}):
            t0 = time.perf_counter()
            like.fast(theta)
            times.append(time.perf_counter() - t0)
        blocks[name].append(1e6 * statistics.median(times))
ratios = [b / c for b, c in zip(blocks["baseline"], blocks["current"])]
out = {{name: {{"best_block_median_us": min(blocks[name]),
               "median_block_median_us": statistics.median(blocks[name]),
               "lnL_fast": float(like.fast(theta))}}
        for name, (like, theta) in versions.items()}}
out["speedup_median"] = statistics.median(ratios)
out["speedup_quartiles"] = statistics.quantiles(ratios, n=4)
like, theta = versions["current"]
t0 = time.perf_counter()
out["current"]["lnL_exact"] = float(like.exact(theta))
out["current"]["exact_s"] = time.perf_counter() - t0
from emrigas.heterodyne import noise_dataset, noise_terms
from emrigas.likelihood import case_likelihood, case_likelihood_from_files
if {noise_file!r}:
    # the workflow's own case-1 data and summary (the points its sampler pays for), the
    # noise-free ln L on the same data: a summary made for other data puts its points
    # where this benchmark's templates do not need them
    import xarray as xr
    res = root + "/results/case1/"
    with xr.open_dataset(res + "fit_torque.nc") as fit:
        theta = fit["theta_best"].values.copy()
    args = (case, res + "injection/trajectory.nc", res + "distance.nc", cfg["flux"],
            cfg["trajectory"], cfg["waveform"])
    like = case_likelihood_from_files(*args)
    noisy = case_likelihood_from_files(*args, noise={noise_file!r})
    theta[3] += 2e-7
    theta[11] += 0.01
else:  # no results/: the starting bins about this injection
    terms = noise_terms(noise_dataset(like, 1, cfg["noise"], {{}},
                                      reference_theta=like.theta_injection))
    noisy = case_likelihood(case, current_scope["inspiral"], 2.286, current_scope["flux"],
                            cfg["trajectory"], cfg["waveform"], (amp, n), noisy=terms)
like.fast(theta)
noisy.fast(theta)
times, free = [], []
for _ in range({n_blocks} * {block} // 2):
    t0 = time.perf_counter()
    noisy.fast(theta)
    t1 = time.perf_counter()
    like.fast(theta)
    free.append(time.perf_counter() - t1)
    times.append(t1 - t0)
out["noisy"] = {{"median_us": 1e6 * statistics.median(times),
                "noise_free_interleaved_median_us": 1e6 * statistics.median(free),
                "points": int(noisy.noisy["t_points"].size),
                "summary": {noise_file!r} or "starting bins",
                "over_noise_free": statistics.median(times) / statistics.median(free)}}
print(json.dumps(out))
"""


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--baseline", default="74ad8c9", help="git revision to compare with")
    parser.add_argument("--blocks", type=int, default=30, help="blocks per version")
    parser.add_argument("--block", type=int, default=200, help="calls per block")
    parser.add_argument("--noise-file",
                        default=str(ROOT / "results/case1/noise1/noise_torque.nc"),
                        help="a workflow noise summary whose points the noisy ln L is timed "
                             "with (absent: the starting bins about this injection)")
    args = parser.parse_args()
    if args.blocks < 2 or args.block < 1:
        parser.error(f"--blocks {args.blocks} --block {args.block}: need blocks >= 2, block >= 1")
    noise_file = args.noise_file if Path(args.noise_file).exists() else ""
    with tempfile.TemporaryDirectory() as tmp:
        archive = Path(tmp) / "baseline.tar"
        subprocess.run(["git", "archive", "-o", str(archive), args.baseline, "workflow/emrigas"],
                       cwd=ROOT, check=True)
        with tarfile.open(archive) as tar:
            tar.extractall(tmp, filter="data")
        package = Path(tmp) / "emrigas_baseline"
        (Path(tmp) / "workflow" / "emrigas").rename(package)
        api = ("case_likelihood" if "def case_likelihood(" in
               (package / "likelihood.py").read_text() else "CaseLikelihood")
        code = DRIVER.format(root=str(ROOT), build=BUILD, baseline_api=api,
                             n_blocks=args.blocks, block=args.block, noise_file=noise_file)
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT / "workflow"), tmp]),
                   NUMBA_NUM_THREADS="1")
        res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             env=env, check=True, timeout=3600)
    out = json.loads(res.stdout.strip().splitlines()[-1])
    print(json.dumps({"case": "case1", "baseline_revision": args.baseline, **out,
                      "target_median_us": 50.0}, indent=2))


if __name__ == "__main__":
    main()

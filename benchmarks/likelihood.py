"""Benchmark: the fast ln L of case 1 (4 yr) on one core, this checkout against a baseline
revision measured side by side in one run, plus the exact FFT ln L for scale and this
checkout's fast ln L on noisy data against its noise-free one, timed interleaved on the same
data: if `results/` holds them, the workflow's own case-1 data and noise summary
(`results/case1/noise1/noise_torque.nc`, bins refined for its posterior) at its best fit moved
as below, else this benchmark's data with the config's starting bins about the injection.

Run: `python benchmarks/likelihood.py [--baseline 74ad8c9] [--repeat 3000]`. The baseline's
package is extracted with `git archive` into a temporary directory and timed in a subprocess
pinned to CPU 0, like this checkout's. The data are case 1 injected with the power law the
workflow expects for it (A = 1.869e-5, n = 4) at D_L = 2.286 Gpc, so no results/ are needed;
theta is off the injection (r0 + 2e-7 M1, n + 0.01) so that template and data differ. Prints
JSON with best and median per version, their ratio, and both ln L values (they must agree to
the quadrature error).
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

# how each version builds case 1's likelihood (the API changed at the likelihood's split)
BUILD = {
    "current": """
from emrigas.injection import injection_from_config
from emrigas.likelihood import case_likelihood
from emrigas.torques import TorqueModel
from emrigas.trajectory import run_case
from emrigas.fluxes import flux_from_config
flux = flux_from_config(cfg["flux"], root)
inspiral = run_case(case, flux, TorqueModel.power_law(amp, n), cfg["trajectory"]).dense
like = case_likelihood(case, inspiral, 2.286, flux, cfg["trajectory"], cfg["waveform"], (amp, n))
theta = like.theta_injection.copy()
""",
    "baseline": """
from emrigas.fluxes import flux_from_config
from emrigas.likelihood import CaseLikelihood
from emrigas.torques import TorqueModel
flux = flux_from_config(cfg["flux"], root)
like = CaseLikelihood(case, flux, TorqueModel.power_law(amp, n), (amp, n), cfg["trajectory"],
                      cfg["waveform"], 2.286)
theta = like.theta_expected.copy()
""",
}

DRIVER = """
import json, os, statistics, sys, time
import yaml
os.sched_setaffinity(0, {{0}})
root = {root!r}
cfg = yaml.safe_load(open(root + "/config/config.yaml"))
case, amp, n = cfg["cases"]["case1"], 1.869e-5, 4.0
{build}
theta[3] += 2e-7
theta[11] += 0.01
like.fast(theta)  # compile and warm the caches
times = []
for _ in range({repeat}):
    t0 = time.perf_counter()
    like.fast(theta)
    times.append(time.perf_counter() - t0)
out = {{"best_us": 1e6 * min(times), "median_us": 1e6 * statistics.median(times),
        "lnL_fast": float(like.fast(theta))}}
if {exact}:
    t0 = time.perf_counter()
    out["lnL_exact"] = float(like.exact(theta))
    out["exact_s"] = time.perf_counter() - t0
if {noisy}:
    from emrigas.heterodyne import noise_dataset, noise_terms, read_noise
    if {noise_file!r}:
        # the workflow's own case-1 data and summary (the points its sampler pays for), the
        # noise-free ln L on the same data: a summary made for other data puts its points
        # where this benchmark's templates do not need them
        import xarray as xr
        from emrigas.likelihood import case_likelihood_from_files
        res = root + "/results/case1/"
        with xr.open_dataset(res + "fit_torque.nc") as fit:
            wf_theta = fit["theta_best"].values.copy()
        args = (case, res + "injection/trajectory.nc", res + "distance.nc", cfg["flux"],
                cfg["trajectory"], cfg["waveform"])
        like = case_likelihood_from_files(*args)
        noisy = case_likelihood_from_files(*args, noise={noise_file!r})
        theta = wf_theta
        theta[3] += 2e-7
        theta[11] += 0.01
    else:  # no results/: the starting bins about this injection
        terms = noise_terms(noise_dataset(like, 1, cfg["noise"], {{}},
                                          reference_theta=like.theta_injection))
        noisy = case_likelihood(case, inspiral, 2.286, flux, cfg["trajectory"],
                                cfg["waveform"], (amp, n), noisy=terms)
    like.fast(theta)
    noisy.fast(theta)
    # interleaved with the noise-free calls, so that the machine's drifts cancel in the ratio
    times, free = [], []
    for _ in range({repeat}):
        t0 = time.perf_counter()
        noisy.fast(theta)
        t1 = time.perf_counter()
        like.fast(theta)
        free.append(time.perf_counter() - t1)
        times.append(t1 - t0)
    out["noisy_median_us"] = 1e6 * statistics.median(times)
    out["noise_free_interleaved_median_us"] = 1e6 * statistics.median(free)
    out["noisy_points"] = int(noisy.noisy["t_points"].size)
    out["noisy_summary"] = {noise_file!r} or "starting bins"
    out["noisy_over_noise_free"] = statistics.median(times) / statistics.median(free)
print(json.dumps(out))
"""


def measure(package_parent, version, repeat, noise_file=""):
    """Time ``version``'s fast ln L; for the current checkout also the exact and noisy ones."""
    extra = version == "current"
    code = DRIVER.format(root=str(ROOT), build=BUILD[version], repeat=repeat, exact=extra,
                         noisy=extra, noise_file=noise_file)
    env = dict(os.environ, PYTHONPATH=str(package_parent), NUMBA_NUM_THREADS="1")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         check=True, timeout=1800)
    return json.loads(res.stdout.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--baseline", default="74ad8c9", help="git revision to compare with")
    parser.add_argument("--repeat", type=int, default=3000)
    parser.add_argument("--noise-file",
                        default=str(ROOT / "results/case1/noise1/noise_torque.nc"),
                        help="a workflow noise summary whose points the noisy ln L is timed "
                             "with (absent: the starting bins about this injection)")
    args = parser.parse_args()
    noise_file = args.noise_file if Path(args.noise_file).exists() else ""
    with tempfile.TemporaryDirectory() as tmp:
        archive = Path(tmp) / "baseline.tar"
        subprocess.run(["git", "archive", "-o", str(archive), args.baseline, "workflow/emrigas"],
                       cwd=ROOT, check=True)
        with tarfile.open(archive) as tar:
            tar.extractall(tmp, filter="data")
        baseline = measure(Path(tmp) / "workflow", "baseline", args.repeat)
    current = measure(ROOT / "workflow", "current", args.repeat, noise_file)
    print(json.dumps({"case": "case1", "baseline_revision": args.baseline, "baseline": baseline,
                      "current": current,
                      "speedup_median": baseline["median_us"] / current["median_us"],
                      "speedup_best": baseline["best_us"] / current["best_us"],
                      "lnL_difference": current["lnL_fast"] - baseline["lnL_fast"],
                      "target_median_us": 50.0}, indent=2))


if __name__ == "__main__":
    main()

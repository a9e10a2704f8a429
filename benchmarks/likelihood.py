"""Benchmark: one ln L evaluation for case 1 (4 yr), fast envelope versus exact FFT, one core.

Run: `taskset -c 0 python benchmarks/likelihood.py`. The data are case 1 injected with the
power law the workflow expects for it (A = 1.87e-5, n = 4) at the workflow's D_L = 2.286 Gpc,
so no results/ are needed; theta is off the injection (r0 + 2e-7 M1, n + 0.01) so that the
template differs from the data. Reports best and median of repeated calls after JIT and the
exact-to-fast ratio. Target: <= 0.2 ms for the fast ln L.
"""

import json
import os
from pathlib import Path

import yaml

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from emrigas.fluxes import flux_from_config  # noqa: E402
from emrigas.likelihood import CaseLikelihood  # noqa: E402
from emrigas.torques import TorqueModel  # noqa: E402
from trajectory import timed  # noqa: E402  (benchmarks/trajectory.py, same folder)

ROOT = Path(__file__).resolve().parents[1]


def main():
    cfg = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    case = cfg["cases"]["case1"]
    flux = flux_from_config(cfg["flux"], ROOT)
    amp, n = 1.869e-5, 4.0
    like = CaseLikelihood(case, flux, TorqueModel.power_law(amp, n), (amp, n), cfg["trajectory"],
                          cfg["waveform"], 2.286)
    theta = like.theta_expected.copy()
    theta[3] += 2e-7  # r0 [M1]
    theta[11] += 0.01  # n
    fast = timed(lambda: like.fast(theta), repeat=2000)
    exact = timed(lambda: like.exact(theta), repeat=3)
    out = {"case": "case1", "T_obs_yr": case["T_obs"], "cadence_s": cfg["waveform"]["dt_s"],
           "lnL_fast": like.fast(theta), "lnL_exact": like.exact(theta),
           "fast_ms_best": 1e3 * fast[0], "fast_ms_median": 1e3 * fast[1],
           "exact_s_best": exact[0], "exact_s_median": exact[1],
           "speedup_median": exact[1] / fast[1], "target_fast_ms": 0.2}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()

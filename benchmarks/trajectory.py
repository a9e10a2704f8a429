"""Benchmark: case 1's four-year vacuum inspiral with the Teukolsky flux, after JIT.

Run: `python benchmarks/trajectory.py`. Reports the best and median of repeated calls of
`integrate_inspiral` (endpoints only, and on the trajectory rule's hourly output grid), and the
same with the 4PN flux as a baseline measured side by side. Target: <= 1 ms.
"""

import json
import statistics
import time
from pathlib import Path

import numpy as np
import yaml

from emrigas.constants import YRSID_SI
from emrigas.fluxes import FluxModel, flux_from_config
from emrigas.torques import TorqueModel
from emrigas.trajectory import integrate_inspiral, tolerances

ROOT = Path(__file__).resolve().parents[1]


def timed(fn, repeat=200):
    fn()  # JIT and warm caches
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return min(samples), statistics.median(samples)


def main():
    cfg = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    case, traj = cfg["cases"]["case1"], cfg["trajectory"]
    t_obs = case["T_obs"] * YRSID_SI
    hourly = np.arange(0.0, t_obs, traj["output_dt_s"])
    kw = tolerances(traj)
    args = (case["M1"], case["q"], case["a"], case["r0"], case["Phi0"], t_obs)
    rows = {}
    for label, flux in (("teukolsky", flux_from_config(cfg["flux"], ROOT)),
                        ("pn_baseline", FluxModel.pn())):
        for grid_label, grid in (("endpoints", None), ("hourly_grid", hourly)):
            best, med = timed(lambda: integrate_inspiral(*args, flux, TorqueModel.none(),
                                                         t_out_s=grid, **kw))
            ins = integrate_inspiral(*args, flux, TorqueModel.none(), t_out_s=grid, **kw)
            rows[f"{label}/{grid_label}"] = {"best_ms": best * 1e3, "median_ms": med * 1e3,
                                             "n_steps": ins.n_steps}
    print(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()

r"""Teukolsky GW energy fluxes for circular equatorial orbits, computed with ``pybhpt``.

This is the expensive, offline half of the flux model: it sums single (l, m) Teukolsky modes
into Edot_inf (to infinity) and Edot_hor (into the horizon) per unit (M2/M1)^2, and builds the
grid that ``fluxes.TeukolskyFlux`` interpolates. ``pybhpt`` (GPL, C++ core) has crashed whole
processes near the ISCO, so every grid point runs in its own child process
(``python -m emrigas.teukolsky A R TOL``) and a crash costs one point, not the build. Finished
points are appended to a JSON-lines cache so an interrupted build resumes where it stopped.

Convergence in l: the l-th multipole's contribution falls roughly geometrically; with ratio
rho = c_l / c_{l-1} the neglected tail is ~ c_l rho / (1 - rho). The sum stops when that
estimate, and c_l itself, are below ``rel_tol`` times the running total (default 3e-8, inside
the 1e-7 the issue asks for); the estimate is stored with every point.
"""

import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from .fluxes import r_of_x


def mode_sum_flux(a, r, rel_tol=3e-8, l_min=6, l_max=90, method="AUTO"):
    """Sum the s = -2 Teukolsky modes of a circular equatorial orbit.

    Parameters
    ----------
    a, r : float
        Spin a/M1 and Boyer-Lindquist radius r/M1 of the orbit.
    rel_tol : float
        Stop when the geometric tail estimate is below this fraction of the total.

    Returns
    -------
    dict with ``Edot_inf``, ``Edot_hor`` (per unit (M2/M1)^2, dimensionless), ``l_max`` (last
    multipole summed), ``tail_rel`` (estimated relative truncation error) and ``seconds``.
    Modes with m and -m carry equal flux and m = 0 none, so m = 1..l is summed and doubled.
    """
    from pybhpt.flux import FluxMode
    from pybhpt.geo import KerrGeodesic
    from pybhpt.teuk import TeukolskyMode

    t0 = time.perf_counter()
    geo = KerrGeodesic(a, r, 0.0, 1.0)
    e_inf = e_hor = 0.0
    prev = None
    tail = math.inf
    for ell in range(2, l_max + 1):
        c_inf = c_hor = 0.0
        for m in range(1, ell + 1):
            mode = TeukolskyMode(-2, ell, m, 0, 0, geo)
            mode.solve(geo, method=method)
            flux = FluxMode(geo, mode).Edot
            c_inf += 2.0 * flux["I"]
            c_hor += 2.0 * flux["H"]
        e_inf += c_inf
        e_hor += c_hor
        c = abs(c_inf) + abs(c_hor)
        total = abs(e_inf + e_hor)
        if prev is not None and prev > 0.0:
            rho = min(c / prev, 0.99)
            tail = c * rho / (1.0 - rho) / total
            if ell >= l_min and tail < rel_tol and c < rel_tol * total:
                break
        prev = c
    else:
        raise RuntimeError(f"l-sum not converged to {rel_tol} by l = {l_max} at a={a}, r={r}")
    return {
        "Edot_inf": e_inf,
        "Edot_hor": e_hor,
        "l_max": ell,
        "tail_rel": tail,
        "seconds": time.perf_counter() - t0,
    }


def lobatto_nodes(n, lo, hi):
    """Chebyshev-Lobatto nodes on [lo, hi], ascending; n = 2 k + 1 nests the k + 1 grid."""
    t = -np.cos(np.pi * np.arange(n) / (n - 1))
    return lo + (hi - lo) * (t + 1.0) / 2.0


def grid_nodes(n_a, n_x, a_max, r_max):
    """The table grid: spins, x-nodes and the (n_a, n_x) array of radii r(a, x) [M1]."""
    spins = lobatto_nodes(n_a, 0.0, a_max)
    xs = lobatto_nodes(n_x, 0.0, 1.0)
    radii = np.array([[r_of_x(a, x, r_max) for x in xs] for a in spins])
    return spins, xs, radii


def point_key(a, r):
    return f"{a:.15g},{r:.15g}"


def read_cache(path):
    """Finished points from a JSON-lines cache, keyed by ``point_key``."""
    done = {}
    path = Path(path)
    if path.exists():
        for line in path.read_text().splitlines():
            if line.strip():
                rec = json.loads(line)
                done[point_key(rec["a"], rec["r"])] = rec
    return done


def compute_points(points, cache_path, rel_tol, workers=2, timeout_s=3600.0, log=print):
    """Compute the (a, r) points missing from the cache, ``workers`` child processes at a time.

    Each child prints one JSON record; the parent appends it to ``cache_path``. A child that
    crashes or times out is retried once, then reported; the function raises if any point is
    still missing at the end, naming them.
    """
    cache_path = Path(cache_path)
    cache_path.parent.mkdir(parents=True, exist_ok=True)
    done = read_cache(cache_path)
    todo = [(a, r) for a, r in points if point_key(a, r) not in done]
    log(f"{len(points)} points, {len(points) - len(todo)} cached, {len(todo)} to compute")
    tries = {point_key(a, r): 0 for a, r in todo}
    running = {}
    failed = []
    while todo or running:
        while todo and len(running) < workers:
            a, r = todo.pop(0)
            cmd = [sys.executable, "-m", "emrigas.teukolsky", repr(a), repr(r), repr(rel_tol)]
            proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            running[proc] = (a, r, time.monotonic())
        time.sleep(0.2)
        for proc in list(running):
            a, r, t_start = running[proc]
            if proc.poll() is None and time.monotonic() - t_start < timeout_s:
                continue
            if proc.poll() is None:
                proc.kill()
            out, err = proc.communicate()
            del running[proc]
            key = point_key(a, r)
            if proc.returncode == 0:
                rec = json.loads(out.strip().splitlines()[-1])
                with cache_path.open("a") as fh:
                    fh.write(json.dumps(rec) + "\n")
                log(f"a={a:.6f} r={r:.6f}: l_max={rec['l_max']} tail={rec['tail_rel']:.1e} "
                    f"{rec['seconds']:.1f} s")
            else:
                tries[key] += 1
                log(f"a={a} r={r}: child exited {proc.returncode}: {err.strip()[-300:]}")
                if tries[key] < 2:
                    todo.append((a, r))
                else:
                    failed.append((a, r))
    if failed:
        raise RuntimeError(f"Teukolsky points failed twice: {failed}")
    return read_cache(cache_path)


def ordered_points(spins, radii):
    """Grid points as (a, r) pairs, the every-other-node sub-grid first.

    The sub-grid of a (2k+1)-node Lobatto grid is itself a Lobatto grid, so a partially built
    table already gives a usable coarse table and an off-grid accuracy check.
    """
    n_a, n_x = radii.shape
    coarse = [(i, j) for i in range(0, n_a, 2) for j in range(0, n_x, 2)]
    rest = [(i, j) for i in range(n_a) for j in range(n_x) if (i % 2 or j % 2)]
    return [(float(spins[i]), float(radii[i, j])) for i, j in coarse + rest]

def table_dataset(records, spins, xs, radii, r_max, rel_tol):
    """The flux table as an xarray Dataset on the (a, x) grid, from cached point records."""
    import xarray as xr

    from .fluxes import edot_newtonian

    shape = radii.shape
    e_inf, e_hor, lmax, tail, secs = (np.empty(shape) for _ in range(5))
    for i, a in enumerate(spins):
        for j in range(shape[1]):
            rec = records[point_key(float(a), float(radii[i, j]))]
            e_inf[i, j], e_hor[i, j] = rec["Edot_inf"], rec["Edot_hor"]
            lmax[i, j], tail[i, j], secs[i, j] = rec["l_max"], rec["tail_rel"], rec["seconds"]
    e_n = np.array([[edot_newtonian(a, r) for r in row] for a, row in zip(spins, radii)])
    dims = ("a", "x")
    ds = xr.Dataset(
        {
            "Edot_inf": (dims, e_inf, {"units": "(M2/M1)^2", "long_name": "energy flux to infinity"}),
            "Edot_hor": (dims, e_hor, {"units": "(M2/M1)^2", "long_name": "energy flux into the horizon"}),
            "Edot_N": (dims, e_n, {"units": "(M2/M1)^2", "long_name": "32/5 Omega^(10/3)"}),
            "r": (dims, radii, {"units": "M1", "long_name": "Boyer-Lindquist radius"}),
            "l_max": (dims, lmax.astype(np.int32), {"units": "1", "long_name": "last multipole summed"}),
            "tail_rel": (dims, tail, {"units": "1", "long_name": "estimated relative l-truncation error"}),
            "seconds": (dims, secs, {"units": "s", "long_name": "single-core cost of the point"}),
        },
        coords={
            "a": ("a", spins, {"units": "M1", "long_name": "spin a/M1 (Chebyshev-Lobatto nodes)"}),
            "x": ("x", xs, {"units": "1", "long_name":
                             "(r_isco^-1/2 - r^-1/2) / (r_isco^-1/2 - r_max^-1/2)"}),
        },
    )
    from importlib.metadata import version

    ds.attrs.update({"r_max": r_max, "rel_tol": rel_tol, "source": "pybhpt " + version("pybhpt"),
                     "method": "s=-2 Teukolsky modes, m=1..l doubled, circular equatorial prograde",
                     "description": "GW energy fluxes of circular equatorial Kerr orbits per unit (M2/M1)^2"})
    return ds

def _main(argv):
    a, r, rel_tol = (float(v) for v in argv)
    from importlib.metadata import version

    rec = {"a": a, "r": r, "rel_tol": rel_tol, "pybhpt": version("pybhpt")}
    rec.update(mode_sum_flux(a, r, rel_tol=rel_tol))
    print(json.dumps(rec), flush=True)


if __name__ == "__main__":
    _main(sys.argv[1:])

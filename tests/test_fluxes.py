"""GW fluxes: 4PN series, the Teukolsky table and its numba spline (docs/physics.md section 3)."""

import math

import numpy as np
import pytest
import xarray as xr
from scipy.interpolate import RectBivariateSpline

from conftest import TABLE
from emrigas.fluxes import edot_newtonian, edot_pn, edot_pn_ratio, r_of_x, tensor_ppoly, x_of_r
from emrigas.orbits import omega_phi, r_isco


def test_pn_newtonian_limit():
    """Edot_PN -> 32/5 r^-5 as r -> infinity (quadrupole formula)."""
    r = 1e5
    assert edot_pn(0.5, r) == pytest.approx(6.4 * r**-5, rel=1e-4)
    assert edot_pn_ratio(0.0, 1e8) == pytest.approx(1.0, abs=1e-7)


def test_x_coordinate_roundtrip():
    """x maps the ISCO to 0 and r_max to 1, and r_of_x inverts x_of_r."""
    for a in (0.0, 0.9):
        assert x_of_r(a, r_isco(a), 100.0) == pytest.approx(0.0, abs=1e-14)
        assert x_of_r(a, 100.0, 100.0) == pytest.approx(1.0)
        assert r_of_x(a, x_of_r(a, 12.3, 100.0), 100.0) == pytest.approx(12.3, rel=1e-13)


def test_piecewise_polynomial_equals_the_scipy_spline(teukolsky):
    """Exact-vs-fast: the numba piecewise polynomial the flux is evaluated with equals scipy's
    evaluation of the spline it was built from, at random points of the table (a wrong
    local coordinate, cell index or coefficient order in the conversion fails by O(1))."""
    rng = np.random.default_rng(3)
    a = rng.uniform(0.0, 0.95, 200)
    r = np.array([r_of_x(ai, xi, 100.0) for ai, xi in zip(a, rng.uniform(0, 1, 200))])
    from emrigas.fluxes import spin_coordinate

    direct = teukolsky.spline.ev(spin_coordinate(a), [x_of_r(ai, ri, 100.0) for ai, ri in zip(a, r)])
    ratio = teukolsky.edot(a, r) / np.array([edot_newtonian(ai, ri) for ai, ri in zip(a, r)])
    assert np.max(np.abs(ratio / direct - 1)) < 1e-12
    # and the conversion is exact for a spline of a known polynomial
    x = np.linspace(0, 1, 9)
    y = np.linspace(0, 2, 11)
    z = (1 + x[:, None] ** 3) * (2 - y[None, :] ** 5)
    sp = RectBivariateSpline(x, y, z, kx=5, ky=5, s=0)
    ub, xb, pp = tensor_ppoly(sp, 5)
    i, j = 3, 4
    uu, xx = 0.3, 0.7
    u = ub[i] + uu * (ub[i + 1] - ub[i])
    v = xb[j] + xx * (xb[j + 1] - xb[j])
    value = sum(pp[i, j, m, n] * uu**m * xx**n for m in range(6) for n in range(6))
    assert value == pytest.approx((1 + u**3) * (2 - v**5), rel=1e-12)


def test_table_provenance_and_convergence():
    """The committed table records its source, and every point is l-converged to < 1e-7."""
    with xr.open_dataset(TABLE) as ds:
        assert "pybhpt" in ds.attrs["source"]
        assert float(ds["tail_rel"].max()) < 1e-7
        assert float(ds["a"].min()) == 0.0 and float(ds["a"].max()) >= 0.95
        assert float(ds["r"].max()) >= 40.0
        for v in ds.variables:
            assert "units" in ds[v].attrs, v


def test_schwarzschild_isco_flux(teukolsky_inf):
    """a = 0, r = 6: Edot_inf = 9.3726e-4 (Teukolsky, e.g. Cutler, Kennefick & Poisson 1994)."""
    assert teukolsky_inf.edot(0.0, 6.0) == pytest.approx(9.3726e-4, rel=1e-4)


@pytest.mark.parametrize("a", [0.0, 0.35, 0.7, 0.9, 0.95])
@pytest.mark.parametrize("r", [50.0, 70.0, 95.0])
def test_table_matches_4pn_far_out(teukolsky, a, r):
    """At r >= 50 the table agrees with 4PN within the PN truncation error.

    The error of the O(v^8) series is bounded by the size of its last term, ~ 130 v^8 in
    Edot / Edot_N (the v^8 coefficient including the log); the difference must also shrink
    with r as the series predicts (v^9 scaling).
    """
    v = omega_phi(a, r) ** (1 / 3)
    c8 = abs(-323105549467 / 3178375200 + 232597 * 0.5772156649 / 4410 - 1369 * math.pi**2 / 126
             + 39931 * math.log(2) / 294 - 47385 * math.log(3) / 1568 + 232597 * math.log(v) / 4410)
    ratio_tab = teukolsky.edot(a, r) / edot_newtonian(a, r)
    assert abs(ratio_tab - edot_pn_ratio(a, r)) < c8 * v**8


def test_flux_continuous_and_monotone_across_table_edge(teukolsky):
    """Past r_max = 100 M1 the flux continues as 4PN plus the decaying edge offset: no jump at
    r_max, and Edot keeps falling with r."""
    r = np.linspace(60, 140, 801)
    e = teukolsky.edot(np.full_like(r, 0.9), r)
    assert np.all(np.diff(e) < 0)
    below, above = teukolsky.edot(0.9, 100.0 * (1 - 1e-12)), teukolsky.edot(0.9, 100.0 * (1 + 1e-12))
    assert above == pytest.approx(below, rel=1e-9)


# Off-grid points: midway between table nodes in a, and radii including three within 0.01 M1
# of the ISCO. Each is computed directly with pybhpt (slow: ~2-3 min on two cores in all). The
# point (0.93, 2.6) of earlier versions (~4 min alone: l up to ~60 at a high spin near the
# ISCO) is left out: at a > 0.9 the Chebyshev-Lobatto spin nodes are densest (0.914, 0.941,
# 0.95), so interpolation errors are smallest there, and (0.9, ISCO + 0.007), the cases' spin
# where their inspirals end, still probes the fastest-varying corner of the table.
# Listed slowest first (l_max 31 takes ~2.5 min at rel_tol 1e-8), so that the other nine
# share the second worker meanwhile instead of leaving it idle at the end. The mode sums stop
# at a tail of 1e-7: ten times below the 1e-6 asserted; l_max 27 instead of 31 there, and
# 25-40% less time than 1e-8.
OFFGRID = [
    (0.9, None), (0.62, None), (0.61, 4.1), (0.33, 4.9), (0.25, None),
    (0.05, 6.5), (0.83, 8.0), (0.52, 11.0), (0.2, 30.0), (0.70, 60.0),
]


@pytest.mark.slow
def test_table_against_direct_pybhpt(teukolsky, tmp_path):
    """Spline of the table vs direct mode sums at >= 10 off-grid points: |rel err| <= 1e-6."""
    from emrigas.teukolsky import compute_points, point_key

    pts = [(a, r if r is not None else r_isco(a) + 0.007) for a, r in OFFGRID]
    recs = compute_points(pts, tmp_path / "direct.jsonl", rel_tol=1e-7, workers=2)
    errs = []
    for a, r in pts:
        rec = recs[point_key(a, r)]
        direct = rec["Edot_inf"] + rec["Edot_hor"]
        errs.append(abs(teukolsky.edot(a, r) / direct - 1))
    assert max(errs) <= 1e-6, dict(zip(pts, errs))

r"""Gravitational-wave energy fluxes of circular equatorial Kerr orbits.

All fluxes are per unit (M2/M1)^2 in units of M1 (dimensionless). The orbit loses
dE/dt = -q Edot and dL/dt = -q Edot / Omega (``docs/physics.md`` sections 3-4).

Two models:

* ``edot_pn``: the infinity flux to O(v^8) (Tagoshi, Shibata, Tanaka & Sasaki 1996) plus the
  leading horizon term; a test oracle at large r and the outer fallback.
* ``FluxModel.from_table``: the table of ``resources/fluxes/`` (built by ``teukolsky.py``) as a
  tensor-product quintic B-spline in (u, x), evaluated in numba. The tabulated quantity is the
  flux normalised by its Newtonian value 32/5 v^10 (v = Omega^{1/3}), an O(1) function;
  x = (r_isco^{-1/2} - r^{-1/2}) / (r_isco^{-1/2} - r_max^{-1/2}) maps the ISCO to 0 and the
  table's outer edge r_max to 1, and the spin enters as u = (1 - a)^{1/6}: r_isco(a) contains
  (1 - a)^{1/3} and the horizon frequency (1 - a)^{1/2}, both analytic in u. Against direct
  pybhpt at off-grid points a spline in a itself errs by up to 8e-5 on the 17-node grid, in
  (1 - a)^{1/3} by 7e-7 and in u by 4e-7.
  Beyond r_max the flux is 4PN plus the table-minus-PN offset at r_max decaying as
  (r_max / r)^{9/2} (the order of the first neglected PN term), so it is continuous there.
"""

import math

import numpy as np
from numba import njit

from .orbits import omega_phi, r_isco

EULER_GAMMA = 0.5772156649015329


@njit(cache=True)
def x_of_r(a, r, r_max):
    """Table coordinate x(a, r): 0 at the ISCO, 1 at r_max."""
    si = r_isco(a) ** -0.5
    return (si - r**-0.5) / (si - r_max**-0.5)


@njit(cache=True)
def r_of_x(a, x, r_max):
    """Inverse of ``x_of_r`` [M1]."""
    si = r_isco(a) ** -0.5
    return (si - x * (si - r_max**-0.5)) ** -2


@njit(cache=True)
def edot_newtonian(a, r):
    """Quadrupole flux 32/5 v^10 with v = Omega^{1/3} (the normalisation of the table)."""
    v = np.cbrt(omega_phi(a, r))
    v2 = v * v
    v4 = v2 * v2
    return 6.4 * v4 * v4 * v2


@njit(cache=True)
def edot_pn_ratio(a, r):
    """Edot_PN / (32/5 v^10): 4PN infinity flux plus the leading horizon flux (docs/physics.md s. 3)."""
    v = omega_phi(a, r) ** (1.0 / 3.0)
    pi = math.pi
    lv = math.log(v)
    g = EULER_GAMMA
    c6 = (6643739519.0 / 69854400.0 - 1712.0 * g / 105.0 + 16.0 * pi**2 / 3.0
          - 3424.0 * math.log(2.0) / 105.0 - 1712.0 * lv / 105.0 - 65.0 * pi * a / 6.0
          + 611.0 * a * a / 504.0)
    c7 = -16285.0 * pi / 504.0 + 162035.0 * a / 3888.0 + 65.0 * pi * a * a / 8.0 - 71.0 * a**3 / 24.0
    c8 = (-323105549467.0 / 3178375200.0 + 232597.0 * g / 4410.0 - 1369.0 * pi**2 / 126.0
          + 39931.0 * math.log(2.0) / 294.0 - 47385.0 * math.log(3.0) / 1568.0
          + 232597.0 * lv / 4410.0 - 359.0 * pi * a / 14.0 + 22667.0 * a * a / 4536.0
          + 17.0 * a**4 / 16.0)
    inf = (1.0 - 1247.0 / 336.0 * v**2 + (4.0 * pi - 11.0 * a / 4.0) * v**3
           + (-44711.0 / 9072.0 + 33.0 * a * a / 16.0) * v**4
           + (-8191.0 * pi / 672.0 - 59.0 * a / 16.0) * v**5
           + c6 * v**6 + c7 * v**7 + c8 * v**8)
    hor = -0.25 * a * (1.0 + 3.0 * a * a) * v**5
    return inf + hor


@njit(cache=True)
def edot_pn(a, r):
    """Total 4PN energy flux Edot_inf + Edot_hor per unit (M2/M1)^2."""
    return edot_newtonian(a, r) * edot_pn_ratio(a, r)


# --- tabulated Teukolsky flux -------------------------------------------------------------

FLUX_PN = 0
FLUX_TEUKOLSKY = 1


@njit(cache=True)
def spin_coordinate(a):
    """Spline coordinate of the spin, u = (1 - a)^{1/6}, in which the flux is smooth."""
    return (1.0 - a) ** (1.0 / 6.0)


@njit(cache=True)
def _bspline_basis(t, k, x, work):
    """Non-zero B-spline basis values at x (Cox-de Boor) in work[:k+1]; returns the span.

    ``work`` is caller-provided scratch of length 3 (k + 1), so the hot path allocates nothing.
    """
    n = t.size - k - 1
    span = np.searchsorted(t, x, side="right") - 1
    span = min(max(span, k), n - 1)
    out = work[: k + 1]
    left = work[k + 1: 2 * k + 2]
    right = work[2 * k + 2: 3 * k + 3]
    out[0] = 1.0
    for j in range(1, k + 1):
        left[j] = x - t[span + 1 - j]
        right[j] = t[span + j] - x
        saved = 0.0
        for i in range(j):
            tmp = out[i] / (right[i + 1] + left[j - i])
            out[i] = saved + right[i + 1] * tmp
            saved = left[j - i] * tmp
        out[j] = saved
    return span


@njit(cache=True)
def bspline1d(t, c, k, x, work):
    """B-spline s(x) of degree k with knots t and coefficients c."""
    span = _bspline_basis(t, k, x, work)
    s = 0.0
    for q in range(k + 1):
        s += work[q] * c[span - k + q]
    return s


@njit(cache=True)
def spin_slice(tx, ty, c, kx, ky, u):
    """Coefficients in y of the 2-D spline at fixed x = u: s(u, y) = bspline1d(ty, out, ky, y).

    Along an inspiral the spin is constant, so the trajectory contracts the spin direction
    once and evaluates a 1-D spline per right-hand side.
    """
    work = np.empty(3 * (kx + 1))
    ix = _bspline_basis(tx, kx, u, work)
    ny = ty.size - ky - 1
    out = np.zeros(ny)
    for p in range(kx + 1):
        row = (ix - kx + p) * ny
        for q in range(ny):
            out[q] += work[p] * c[row + q]
    return out


@njit(cache=True)
def bspline2d(tx, ty, c, kx, ky, x, y):
    """Tensor-product B-spline s(x, y) with coefficients c (flattened as scipy's tck)."""
    work = np.empty(3 * (ky + 1))
    return bspline1d(ty, spin_slice(tx, ty, c, kx, ky, x), ky, y, work)


@njit(cache=True)
def flux_at_spin(a, kind, tx, ty, c, k, r_max):
    """Precompute what ``edot_at_spin`` needs for one spin: the ratio's spline coefficients in
    x, and ``pre`` = (table - 4PN offset at r_max, r_isco^-1/2, r_max^-1/2). Zeros for PN."""
    pre = np.zeros(3)
    if kind == FLUX_PN:
        return np.zeros(1), pre
    cx = spin_slice(tx, ty, c, k, k, spin_coordinate(a))
    work = np.empty(3 * (k + 1))
    pre[0] = bspline1d(ty, cx, k, 1.0, work) - edot_pn_ratio(a, r_max)
    pre[1] = 1.0 / np.sqrt(r_isco(a))
    pre[2] = 1.0 / np.sqrt(r_max)
    return cx, pre


@njit(cache=True)
def edot_at_spin(a, r, kind, ty, cx, k, r_max, pre, work):
    """Total flux Edot_inf + Edot_hor per unit (M2/M1)^2 from a ``flux_at_spin`` slice.

    For r > r_max: 4PN plus the table-minus-PN offset at r_max decaying as (r_max / r)^{9/2}.
    """
    if kind == FLUX_PN:
        return edot_pn(a, r)
    if r <= r_max:
        x = (pre[1] - 1.0 / np.sqrt(r)) / (pre[1] - pre[2])
        ratio = bspline1d(ty, cx, k, x, work)
    else:
        ratio = edot_pn_ratio(a, r) + pre[0] * (r_max / r) ** 4.5
    return edot_newtonian(a, r) * ratio


@njit(cache=True)
def edot_total(a, r, kind, tx, ty, c, k, r_max):
    """Total energy flux Edot_inf + Edot_hor per unit (M2/M1)^2 for flux model ``kind``
    (FLUX_PN or FLUX_TEUKOLSKY; (tx, ty, c, k, r_max) describe the table spline in (u, x))."""
    cx, pre = flux_at_spin(a, kind, tx, ty, c, k, r_max)
    return edot_at_spin(a, r, kind, ty, cx, k, r_max, pre, np.empty(3 * (k + 1)))


@njit(cache=True)
def _edot_array(a, r, kind, tx, ty, c, k, r_max):
    out = np.empty(r.size)
    for i in range(r.size):
        out[i] = edot_total(a[i], r[i], kind, tx, ty, c, k, r_max)
    return out


class FluxModel:
    """A GW flux model usable from numba kernels (``.args``) and from Python (``.edot``).

    ``FluxModel.pn()`` is the 4PN series. ``FluxModel.from_table(path)`` reads the Teukolsky
    table (netCDF written by the ``flux_table`` rule) and fits a quintic interpolating spline
    to Edot / Edot_N on its grid in (u, x); ``component`` picks ``total`` (what the inspiral uses)
    or ``inf`` (the flux to infinity alone, for checks against published values).
    """

    DEGREE = 5

    def __init__(self, kind, tx, ty, c, r_max, source, spin_range=(0.0, 0.9999)):
        self.kind = kind
        self.spin_range = tuple(float(s) for s in spin_range)  # where the model is valid
        self.tx, self.ty, self.c = tx, ty, c
        self.r_max = float(r_max)
        self.source = source

    @classmethod
    def pn(cls):
        dummy = np.zeros(12)
        return cls(FLUX_PN, dummy, dummy, dummy, np.inf, "4PN (Tagoshi et al. 1996)")

    @classmethod
    def from_table(cls, path, component="total"):
        import xarray as xr
        from scipy.interpolate import RectBivariateSpline

        with xr.open_dataset(path) as ds:
            spins = ds["a"].values
            xs = ds["x"].values
            edot = ds["Edot_inf"].values
            if component == "total":
                edot = edot + ds["Edot_hor"].values
            ratio = edot / ds["Edot_N"].values
            r_max = float(ds.attrs["r_max"])
        # u decreases with a: flip to ascending order
        u = spin_coordinate(spins)[::-1]
        spline = RectBivariateSpline(u, xs, ratio[::-1], kx=cls.DEGREE, ky=cls.DEGREE, s=0)
        tx, ty = spline.get_knots()  # full knot vectors, boundary knots repeated k + 1 times
        c = np.ascontiguousarray(spline.get_coeffs())
        return cls(FLUX_TEUKOLSKY, tx, ty, c, r_max, f"Teukolsky table {path}",
                   (spins.min(), spins.max()))

    @property
    def args(self):
        """Positional arguments after (a, r) of ``edot_total``."""
        return (self.kind, self.tx, self.ty, self.c, self.DEGREE, self.r_max)

    def edot(self, a, r):
        """Flux at spin(s) ``a`` and radius(-ii) ``r`` [M1]; broadcasts."""
        a, r = np.broadcast_arrays(np.asarray(a, float), np.asarray(r, float))
        out = _edot_array(a.ravel().copy(), r.ravel().copy(), *self.args)
        return out.reshape(a.shape) if a.ndim else float(out[0])


def flux_from_config(flux_cfg, root="."):
    """The FluxModel selected by the ``flux`` section of the config."""
    if flux_cfg["model"] == "pn":
        return FluxModel.pn()
    from pathlib import Path

    return FluxModel.from_table(Path(root) / flux_cfg["table"])

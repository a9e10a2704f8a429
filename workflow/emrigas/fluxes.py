r"""Gravitational-wave energy fluxes of circular equatorial Kerr orbits.

All fluxes are per unit (M2/M1)^2 in units of M1 (dimensionless). The orbit loses
dE/dt = -q Edot and dL/dt = -q Edot / Omega (``docs/physics.md`` sections 3-4).

Two models:

* ``edot_pn``: the infinity flux to O(v^8) (Tagoshi, Shibata, Tanaka & Sasaki 1996) plus the
  leading horizon term; a test oracle at large r and the outer fallback.
* ``FluxModel.from_table``: the table of ``resources/fluxes/`` (built by ``teukolsky.py``) as a
  tensor-product quintic spline in (u, x), held as a piecewise polynomial for numba. The tabulated quantity is the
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

from .orbits import omega_cbrt, omega_phi, r_isco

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


@njit(cache=True, error_model="numpy")
def _interval(breaks, x):
    """i with breaks[i] <= x < breaks[i + 1] (clamped to the first and last interval), by
    bisection (a third of numpy's searchsorted's cost in numba for ~25 breaks)."""
    lo, hi = 0, breaks.size - 2
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if breaks[mid] <= x:
            lo = mid
        else:
            hi = mid - 1
    return lo


@njit(cache=True)
def flux_at_spin(a, kind, ub, xb, pp, r_max):
    """Precompute what ``edot_at_spin`` needs for one spin: the ratio's piecewise polynomial
    in x (``pp`` contracted at this spin: per x interval the coefficients of the local
    coordinate's powers), and ``pre`` = (table - 4PN offset at r_max, r_isco^-1/2,
    r_max^-1/2). Zeros for PN."""
    pre = np.zeros(3)
    if kind == FLUX_PN:
        return np.zeros((1, 1)), pre
    u = spin_coordinate(a)
    iu = _interval(ub, u)
    uu = (u - ub[iu]) / (ub[iu + 1] - ub[iu])
    n_x, deg = pp.shape[1], pp.shape[2]
    cx = np.zeros((n_x, deg))
    w = 1.0
    for m in range(deg):  # loops, not array expressions: no temporaries (once per ln L call)
        for i in range(n_x):
            for k in range(deg):
                cx[i, k] += w * pp[iu, i, m, k]
        w *= uu
    last = 0.0
    for n in range(deg):
        last += cx[n_x - 1, n]
    pre[0] = last - edot_pn_ratio(a, r_max)
    pre[1] = 1.0 / np.sqrt(r_isco(a))
    pre[2] = 1.0 / np.sqrt(r_max)
    return cx, pre


@njit(cache=True, error_model="numpy")
def table_ratio(sr, xb, cx, pre):
    """The table's Edot / (32/5 Omega^(10/3)) at radius r <= r_max, given sqrt(r), from a
    ``flux_at_spin`` slice: small and branch-free, so that the fast ln L's node loop inlines
    it."""
    x = (pre[1] - 1.0 / sr) / (pre[1] - pre[2])
    j = _interval(xb, x)
    xx = (x - xb[j]) / (xb[j + 1] - xb[j])
    ratio = 0.0
    for n in range(cx.shape[1] - 1, -1, -1):
        ratio = ratio * xx + cx[j, n]
    return ratio


@njit(cache=True, error_model="numpy")
def edot_given_omega(a, r, sr, om, third, kind, xb, cx, r_max, pre):
    """Total flux Edot_inf + Edot_hor per unit (M2/M1)^2 at radius r from a ``flux_at_spin``
    slice, given sqrt(r), Omega [1/M1] and Omega^(1/3).

    For r > r_max: 4PN plus the table-minus-PN offset at r_max decaying as (r_max / r)^{9/2}.
    """
    if kind == FLUX_PN:
        return edot_pn(a, r)
    if r <= r_max:
        ratio = table_ratio(sr, xb, cx, pre)
    else:
        ratio = edot_pn_ratio(a, r) + pre[0] * (r_max / r) ** 4.5
    return 6.4 * om * om * om * third * ratio  # 32/5 v^10 = 32/5 Omega^(10/3)


@njit(cache=True, error_model="numpy")
def edot_and_omega(a, r, kind, xb, cx, r_max, pre):
    """(total flux Edot_inf + Edot_hor per unit (M2/M1)^2, Omega [1/M1], Omega^(1/3)) at radius
    r from a ``flux_at_spin`` slice, sharing one square root (the hot path of the inspiral,
    whose waveform amplitude needs Omega^(2/3) too)."""
    sr = math.sqrt(r)
    om = 1.0 / (r * sr + a)
    third = omega_cbrt(sr, om, a)
    return edot_given_omega(a, r, sr, om, third, kind, xb, cx, r_max, pre), om, third


@njit(cache=True)
def edot_at_spin(a, r, kind, xb, cx, r_max, pre):
    """Total flux Edot_inf + Edot_hor per unit (M2/M1)^2 from a ``flux_at_spin`` slice."""
    return edot_and_omega(a, r, kind, xb, cx, r_max, pre)[0]


@njit(cache=True)
def edot_total(a, r, kind, ub, xb, pp, r_max):
    """Total energy flux Edot_inf + Edot_hor per unit (M2/M1)^2 for flux model ``kind``
    (FLUX_PN or FLUX_TEUKOLSKY; (ub, xb, pp, r_max): the table as a piecewise polynomial)."""
    cx, pre = flux_at_spin(a, kind, ub, xb, pp, r_max)
    return edot_at_spin(a, r, kind, xb, cx, r_max, pre)


@njit(cache=True)
def _edot_array(a, r, kind, ub, xb, pp, r_max):
    out = np.empty(r.size)
    for i in range(r.size):
        out[i] = edot_total(a[i], r[i], kind, ub, xb, pp, r_max)
    return out


def tensor_ppoly(spline, degree):
    """A 2-D scipy spline as a tensor piecewise polynomial: (breaks in the first coordinate,
    breaks in the second, pp) with pp[i, j, m, n] the coefficient of uu^m xx^n on cell
    (i, j), uu and xx the local coordinates scaled to [0, 1]. Each cell's polynomial is
    recovered exactly from degree + 1 Chebyshev points per direction."""
    tx, ty = spline.get_knots()
    ub, xb = np.unique(tx), np.unique(ty)
    nodes = 0.5 * (1.0 - np.cos(np.pi * (np.arange(degree + 1) + 0.5) / (degree + 1)))
    inv = np.linalg.inv(np.vander(nodes, degree + 1, increasing=True))
    pp = np.empty((ub.size - 1, xb.size - 1, degree + 1, degree + 1))
    for i in range(ub.size - 1):
        uu = ub[i] + (ub[i + 1] - ub[i]) * nodes
        for j in range(xb.size - 1):
            xx = xb[j] + (xb[j + 1] - xb[j]) * nodes
            values = spline(uu, xx)  # (u node, x node)
            pp[i, j] = inv @ values @ inv.T
    return ub, xb, np.ascontiguousarray(pp)


class FluxModel:
    """A GW flux model usable from numba kernels (``.args``) and from Python (``.edot``).

    ``FluxModel.pn()`` is the 4PN series. ``FluxModel.from_table(path)`` reads the Teukolsky
    table (netCDF written by the ``flux_table`` rule), fits a quintic interpolating spline to
    Edot / Edot_N on its grid in (u, x) and holds it as a tensor piecewise polynomial
    (``tensor_ppoly``: the same function, evaluated with one Horner scheme per call);
    ``component`` picks ``total`` (what the inspiral uses) or ``inf`` (the flux to infinity
    alone, for checks against published values).
    """

    DEGREE = 5

    def __init__(self, kind, ub, xb, pp, r_max, source, spin_range=(0.0, 0.9999), spline=None):
        self.kind = kind
        self.spin_range = tuple(float(s) for s in spin_range)  # where the model is valid
        self.ub, self.xb, self.pp = ub, xb, pp
        self.r_max = float(r_max)
        self.source = source
        self.spline = spline  # the scipy spline the piecewise polynomial represents

    @classmethod
    def pn(cls):
        return cls(FLUX_PN, np.zeros(2), np.zeros(2), np.zeros((1, 1, 1, 1)), np.inf,
                   "4PN (Tagoshi et al. 1996)")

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
        ub, xb, pp = tensor_ppoly(spline, cls.DEGREE)
        return cls(FLUX_TEUKOLSKY, ub, xb, pp, r_max, f"Teukolsky table {path}",
                   (spins.min(), spins.max()), spline)

    @property
    def args(self):
        """Positional arguments after (a, r) of ``edot_total``."""
        return (self.kind, self.ub, self.xb, self.pp, self.r_max)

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

r"""Gas-disk torques on the secondary, per unit M2, in units G = c = M1 = 1.

Sign convention (``docs/physics.md`` section 4): a torque is dL/dt of the orbit. The Newtonian GW
torque Ldot_N(r) = -(32/5) q r^{-7/2} is negative, so the power-law template (paper Eq. 6)
Ldot_env = A (r/10)^n Ldot_N has **A > 0 for inward migration** (angular momentum removed,
faster inspiral) and **A < 0 for outward migration** (slower inspiral). The analytic Type I and
Type II torques (Eqs. 1-2) are inward: Ldot_I = -Sigma r^4 Omega^2 q Mach^2.

Models, selected by an integer kind in the numba kernel ``ldot_env``:

=============  =====================================================================
TORQUE_NONE    vacuum
POWER_LAW      params (A, n)                                         paper Eq. 6
TYPE_I         params (Sigma0 [M1^-1], Mach, alpha, s): Sigma = Sigma0 (r/10)^s, Eq. 1
TYPE_II        as TYPE_I, divided by 1 + 0.04 q^2 Mach^5 / alpha      Kanagawa, Eq. 2
TABLE          a cubic spline of Ldot_env(r) (tabulated simulation or surrogate)
=============  =====================================================================
"""

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from .constants import C_SI, G_SI, MSUN_SI
from .orbits import omega_phi

TORQUE_NONE = 0
POWER_LAW = 1
TYPE_I = 2
TYPE_II = 3
TABLE = 4


def sigma_geometric(sigma_si, m1_msun):
    """Surface density in units of 1/M1: Sigma_SI G^2 M1 / c^4 (Sigma_SI in kg m^-2)."""
    return sigma_si * G_SI**2 * m1_msun * MSUN_SI / C_SI**4


def amplitude_type_I(sigma0_si, mach, m1_msun):
    """Power-law amplitude A of the Type I torque at r = 10 M1 with Newtonian Omega.

    A_I = Sigma0 Mach^2 10^{4.5} G^2 M1 / ((32/5) c^4) for Sigma = Sigma0 (r/10)^{-1/2};
    its slope is n = 4 (docs/physics.md section 4).
    """
    return sigma_geometric(sigma0_si, m1_msun) * mach**2 * 10**4.5 / 6.4


@njit(cache=True)
def ldot_newtonian(q, r):
    """Newtonian GW torque per unit M2, -(32/5) q r^{-7/2} (the normalisation of Eq. 6)."""
    return -6.4 * q * r**-3.5


_LN10 = math.log(10.0)


@njit(cache=True, error_model="numpy")
def ldot_power_law(amp, n, q, r):
    """Power-law template torque, paper Eq. 6: A (r/10)^n Ldot_N(r) (one log, one exp)."""
    return -6.4 * q * amp * np.exp((n - 3.5) * np.log(r) - n * _LN10)


@njit(cache=True)
def ldot_type_I(a, r, q, sigma0, mach, slope):
    """Type I torque per unit M2 (Eq. 1), inward, Sigma = sigma0 (r/10)^slope [1/M1]."""
    om = omega_phi(a, r)
    return -sigma0 * (r / 10.0) ** slope * r**4 * om * om * q * mach * mach


@njit(cache=True)
def type_II_suppression(q, mach, alpha):
    """Kanagawa et al. (2018) factor 1 / (1 + 0.04 q^2 Mach^5 / alpha) of Eq. 2."""
    return 1.0 / (1.0 + 0.04 * q * q * mach**5 / alpha)


@njit(cache=True)
def cubic_spline_eval(breaks, coefs, x):
    """Piecewise cubic (scipy PPoly layout, coefs shape (4, m)); clamped to the end values."""
    m = breaks.size - 1
    if x <= breaks[0]:
        x = breaks[0]
    elif x >= breaks[m]:
        x = breaks[m]
    i = min(max(np.searchsorted(breaks, x, side="right") - 1, 0), m - 1)
    dx = x - breaks[i]
    return ((coefs[0, i] * dx + coefs[1, i]) * dx + coefs[2, i]) * dx + coefs[3, i]


@njit(cache=True, error_model="numpy")
def ldot_env(a, r, q, kind, params, breaks, coefs):
    """Environmental torque per unit M2 [dimensionless] of model ``kind`` at radius r [M1]."""
    if kind == POWER_LAW:
        return ldot_power_law(params[0], params[1], q, r)
    if kind == TYPE_I:
        return ldot_type_I(a, r, q, params[0], params[1], params[3])
    if kind == TYPE_II:
        return ldot_type_I(a, r, q, params[0], params[1], params[3]) * type_II_suppression(
            q, params[1], params[2])
    if kind == TABLE:
        return cubic_spline_eval(breaks, coefs, r)
    return 0.0


@njit(cache=True)
def _ldot_env_array(a, r, q, kind, params, breaks, coefs):
    out = np.empty(r.size)
    for i in range(r.size):
        out[i] = ldot_env(a, r[i], q, kind, params, breaks, coefs)
    return out


@dataclass(frozen=True)
class TorqueModel:
    """An environmental torque usable from numba (``.args``) and Python (``.ldot``)."""

    kind: int
    params: np.ndarray = field(default_factory=lambda: np.zeros(4))
    breaks: np.ndarray = field(default_factory=lambda: np.zeros(2))
    coefs: np.ndarray = field(default_factory=lambda: np.zeros((4, 1)))
    label: str = "none"

    @classmethod
    def none(cls):
        return cls(TORQUE_NONE, label="none")

    @classmethod
    def power_law(cls, amp, n):
        return cls(POWER_LAW, np.array([amp, n, 0.0, 0.0]), label=f"power_law A={amp:g} n={n:g}")

    @classmethod
    def type_I(cls, sigma0_si, mach, m1_msun, slope=-0.5):
        s0 = sigma_geometric(sigma0_si, m1_msun)
        return cls(TYPE_I, np.array([s0, mach, np.inf, slope]), label="type_I")

    @classmethod
    def type_II(cls, sigma0_si, mach, alpha, m1_msun, slope=-0.5):
        s0 = sigma_geometric(sigma0_si, m1_msun)
        return cls(TYPE_II, np.array([s0, mach, alpha, slope]), label="type_II")

    @classmethod
    def table(cls, r, ldot, label="table"):
        """Not-a-knot cubic spline through Ldot_env(r) per unit M2 on increasing radii r [M1]."""
        from scipy.interpolate import CubicSpline

        r = np.asarray(r, float)
        if r.ndim != 1 or r.size < 4 or np.any(np.diff(r) <= 0):
            raise ValueError("torque table radii must be a strictly increasing 1-d array (>= 4)")
        spline = CubicSpline(r, np.asarray(ldot, float))
        return cls(TABLE, np.zeros(4), spline.x.copy(), np.ascontiguousarray(spline.c), label)

    @property
    def args(self):
        """Positional arguments after (a, r, q) of ``ldot_env``."""
        return (self.kind, self.params, self.breaks, self.coefs)

    def ldot(self, a, r, q):
        r = np.atleast_1d(np.asarray(r, float))
        return _ldot_env_array(float(a), r, float(q), *self.args)


def torque_from_case(case, torque_table=None):
    """The injected TorqueModel of a validated case config (``cases.<name>``).

    ``torque_table`` is the preprocessed ``results/torques/<case>.nc`` Dataset: the torque
    itself for ``source: table``, or the case whose ``A_expected`` a power law with
    ``A: expected`` takes (``matched_to``).
    """
    tq = case["torque"]
    src = tq["source"]
    slope = case.get("sigma_slope", -0.5)
    if src == "none":
        return TorqueModel.none()
    if src == "power_law":
        amp = tq["A"]
        if amp == "expected":
            amp = float(torque_table.attrs["A_expected"])
        return TorqueModel.power_law(amp, tq["n"])
    if src == "type_I":
        return TorqueModel.type_I(case["Sigma0"], case["Mach"], case["M1"], slope)
    if src == "type_II":
        return TorqueModel.type_II(case["Sigma0"], case["Mach"], case["alpha"], case["M1"], slope)
    return TorqueModel.table(torque_table["r"].values, torque_table["ldot_env"].values,
                             label=f"table {tq['table']} ({torque_table.attrs['source']})")


def torque_table_case(cases, name):
    """The case whose preprocessed torque table (``results/torques/<case>.nc``) the injection
    of case ``name`` needs: itself for ``source: table``, the ``matched_to`` case for a power
    law with ``A: expected``, else None. The DAG and the command line both ask this."""
    tq = cases[name]["torque"]
    if tq["source"] == "table":
        return name
    if tq["source"] == "power_law" and tq.get("A") == "expected":
        return tq["matched_to"]
    return None


def injection_torque(case, torque_files):
    """The injection's TorqueModel from a case config and the rule's preprocessed torque files
    (``results/torques/<case>.nc``; empty when the torque is analytic)."""
    return torque_from_case(case, torque_table_of(torque_files))


def expected_power_law(case, torque_table=None):
    """(A, n) a power-law template should recover for a case's injection: the table's
    A_expected and n = 4 (paper Sec. III), the configured power law itself, the Type I(/II)
    amplitude at r = 10 M1 with n = 4, or (0, 0) for no torque. ``torque_table`` is the
    preprocessed table Dataset, as for ``torque_from_case``."""
    tq = case["torque"]
    if tq["source"] == "table":
        return float(torque_table.attrs["A_expected"]), float(torque_table.attrs["n_expected"])
    if tq["source"] == "power_law":
        amp = torque_table.attrs["A_expected"] if tq["A"] == "expected" else tq["A"]
        return float(amp), float(tq["n"])
    if tq["source"] in ("type_I", "type_II"):
        amp = amplitude_type_I(case["Sigma0"], case["Mach"], case["M1"])
        if tq["source"] == "type_II":
            amp *= type_II_suppression(case["q"], case["Mach"], case["alpha"])
        return amp, 4.0
    return 0.0, 0.0


def torque_table_of(torque_files):
    """The preprocessed torque Dataset among a rule's inputs, or None."""
    if not torque_files:
        return None
    import xarray as xr

    return xr.load_dataset(torque_files[0])

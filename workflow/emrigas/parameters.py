r"""The 12 template parameters (paper Sec. II B and the appendix) and the template's domain.

theta = (ln M1, ln M2, a, r0, Phi0, D_L, cos theta_S, phi_S, cos theta_K, phi_K, A, n):
natural logs of the masses in Msun, the spin a / M1, the initial radius r0 [M1] and azimuthal
phase Phi0 [rad], the luminosity distance [Gpc], the sky position and spin orientation
(cosines of the polar angles, azimuths in rad), and the power-law torque of Eq. 6.

The template is defined (ln L finite) only inside ``in_domain``: masses within
``M1_RANGE_MSUN`` and ``Q_RANGE`` (the test-particle E/IMRI regime the models support), a spin
inside the flux table, r0 outside the stopping radius r_isco(a) + stop_offset, D_L > 0 and
|cos| <= 1. Config validation (``config``) checks priors against the same limits.
"""

import math

import numpy as np
from numba import njit

from .orbits import r_isco

PARAMETERS = ("lnM1", "lnM2", "a", "r0", "Phi0", "D_L", "cos_theta_S", "phi_S",
              "cos_theta_K", "phi_K", "A", "n")
UNITS = ("ln(Msun)", "ln(Msun)", "M1", "M1", "rad", "Gpc", "1", "rad", "1", "rad", "1", "1")
INDEX = {name: i for i, name in enumerate(PARAMETERS)}
PERIODIC = ("Phi0", "phi_S", "phi_K")
TORQUE = ("A", "n")
VACUUM = tuple(p for p in PARAMETERS if p not in TORQUE)
TWO_PI = 2.0 * math.pi

M1_RANGE_MSUN = (1.0e4, 1.0e9)
Q_RANGE = (1.0e-7, 0.1)
# |A| < 1 keeps the torque below the Newtonian GW torque at r = 10 M1 (Eq. 6); the slope range
# spans the PN orders -n of plausible environmental effects (n = 4 Type I, 19/5 constant kappa).
A_RANGE = (-1.0, 1.0)
N_RANGE = (-10.0, 20.0)
# the template's regime: the disk torque stays below half the GW torque at every radius of
# the inspiral (the paper's torques are subdominant: its Fig. 1); beyond it ln L = -inf
MAX_TORQUE_RATIO = 0.5


def case_parameters(case, d_l_gpc, amp=0.0, n=0.0):
    """The 12-vector (``PARAMETERS``) of a case config at distance d_l_gpc and torque (A, n)."""
    m1 = case["M1"]
    return np.array([np.log(m1), np.log(m1 * case["q"]), case["a"], case["r0"], case["Phi0"],
                     d_l_gpc, np.cos(case["theta_S"]), case["phi_S"], np.cos(case["theta_K"]),
                     case["phi_K"], amp, n], dtype=float)


def physical(theta):
    """(M1 [Msun], q, a, r0, Phi0, D_L [Gpc], theta_S, phi_S, theta_K, phi_K, A, n)."""
    m1, m2 = np.exp(theta[0]), np.exp(theta[1])
    return (m1, m2 / m1, theta[2], theta[3], theta[4], theta[5], np.arccos(theta[6]), theta[7],
            np.arccos(theta[8]), theta[9], theta[10], theta[11])


def case_at(case, theta):
    """A copy of a case config with its binary and sky parameters set from theta."""
    m1, q, a, r0, phi0, _, th_s, ph_s, th_k, ph_k, _, _ = (float(v) for v in physical(theta))
    return dict(case, M1=m1, q=q, a=a, r0=r0, Phi0=phi0, theta_S=th_s, phi_S=ph_s,
                theta_K=th_k, phi_K=ph_k)


@njit(cache=True)
def domain_ok(theta, spin_lo, spin_hi, stop_offset):
    """``in_domain`` for numba kernels (theta: a float64 array of 12)."""
    for v in theta:
        if not math.isfinite(v):
            return False
    m1, q = math.exp(theta[0]), math.exp(theta[1] - theta[0])
    a = theta[2]
    return (M1_RANGE_MSUN[0] <= m1 <= M1_RANGE_MSUN[1] and Q_RANGE[0] <= q <= Q_RANGE[1]
            and spin_lo <= a <= spin_hi and a < 1.0 and theta[3] > r_isco(a) + stop_offset
            and theta[5] > 0.0 and abs(theta[6]) <= 1.0 and abs(theta[8]) <= 1.0)


def in_domain(theta, spin_range, stop_offset):
    """False where the template is undefined: a outside ``spin_range`` or [0, 1), r0 at or
    inside r_isco(a) + stop_offset, masses outside ``M1_RANGE_MSUN`` / ``Q_RANGE``, D_L <= 0,
    |cos theta| > 1, or non-finite values."""
    theta = np.asarray(theta, float)
    if theta.shape != (12,):
        return False
    return bool(domain_ok(theta, float(spin_range[0]), float(spin_range[1]), float(stop_offset)))


def physical_limits(spin_range, reference_prior=None):
    """Hard limits of each parameter that a prior may touch without being too narrow:
    the flux table's spins, |cos| <= 1, D_L > 0, the full circle of the azimuths, and the
    reference prior of A and n (``sampler.reference_prior``: the widest prior the Bayes
    factor is quoted for, so no box goes beyond it)."""
    limits = {"a": (float(spin_range[0]), float(min(spin_range[1], 1.0))),
              "cos_theta_S": (-1.0, 1.0), "cos_theta_K": (-1.0, 1.0), "D_L": (0.0, math.inf),
              "Phi0": (0.0, TWO_PI), "phi_S": (0.0, TWO_PI), "phi_K": (0.0, TWO_PI)}
    for name, default in (("A", A_RANGE), ("n", N_RANGE)):
        limits[name] = tuple(float(v) for v in (reference_prior or {}).get(name, default))
    return limits

r"""Circular, equatorial, prograde Kerr geodesics (Bardeen, Press & Teukolsky 1972).

Units G = c = M1 = 1: radius ``r`` is Boyer-Lindquist r / M1, the spin ``a`` is a / M1 in
[0, 1), energies and angular momenta are per unit secondary mass M2, ``Omega`` is d phi / d t.
Formulas: ``docs/physics.md`` section 2.

Scalar kernels are ``@njit`` so the trajectory right-hand side can call them; they also accept
numpy arrays (numba compiles an array specialisation on first use).
"""

import numpy as np
from numba import njit


@njit(cache=True)
def r_isco(a):
    """Radius of the prograde innermost stable circular orbit [M1] for spin ``a`` in [0, 1)."""
    z1 = 1.0 + (1.0 - a * a) ** (1.0 / 3.0) * ((1.0 + a) ** (1.0 / 3.0) + (1.0 - a) ** (1.0 / 3.0))
    z2 = np.sqrt(3.0 * a * a + z1 * z1)
    return 3.0 + z2 - np.sqrt((3.0 - z1) * (3.0 + z1 + 2.0 * z2))


@njit(cache=True)
def omega_phi(a, r):
    """Orbital angular frequency d phi / d t [1/M1]: Omega = 1 / (r^{3/2} + a)."""
    return 1.0 / (r * np.sqrt(r) + a)


@njit(cache=True, error_model="numpy")
def omega_cbrt(sr, om, a):
    """Omega^(1/3) from sqrt(r) and Omega = 1 / (r^{3/2} + a): r^{-1/2} (1 + u)^{-1/3} with
    u = a r^{-3/2} <= 0.35 for a <= 0.95 outside the ISCO, from its binomial series to u^4
    (error < 7e-4) and two Halley steps on y^3 = Omega (each cubes the error): within a few
    ulp of np.cbrt, at less than half its cost on the fast ln L's hot path."""
    z = 1.0 / sr
    u = a * z * z * z
    y = z * (1.0 + u * (-1.0 / 3.0 + u * (2.0 / 9.0 + u * (-14.0 / 81.0 + u * (35.0 / 243.0)))))
    for _ in range(2):
        y3 = y * y * y
        y = y * (y3 + 2.0 * om) / (2.0 * y3 + om)
    return y


@njit(cache=True)
def energy(a, r):
    """Specific orbital energy E [dimensionless, per unit M2]."""
    x = r**-1.5
    return (1.0 - 2.0 / r + a * x) / np.sqrt(1.0 - 3.0 / r + 2.0 * a * x)


@njit(cache=True)
def angular_momentum(a, r):
    """Specific orbital angular momentum L [M1, per unit M2]."""
    x = r**-1.5
    return np.sqrt(r) * (1.0 - 2.0 * a * x + a * a / (r * r)) / np.sqrt(1.0 - 3.0 / r + 2.0 * a * x)


@njit(cache=True, error_model="numpy")
def dL_dr(a, r):
    """Radial derivative of L [dimensionless]; it vanishes at r_isco and is positive outside."""
    sr = np.sqrt(r)
    num = -3.0 * a * a * a + a * a * (8.0 - 3.0 * r) * sr + (r - 6.0) * r * r * sr \
        + 3.0 * a * r * (3.0 * r - 2.0)
    b = 2.0 * a + (r - 3.0) * sr
    den = 2.0 * b * np.sqrt(b) * r * sr * np.sqrt(sr)
    return num / den

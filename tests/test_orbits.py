"""Kerr circular equatorial orbits (docs/physics.md section 2; Bardeen, Press & Teukolsky 1972)."""

import numpy as np
import pytest

from emrigas.orbits import angular_momentum, dL_dr, energy, omega_cbrt, omega_phi, r_isco


def test_isco_known_values():
    """r_isco(0) = 6 (Schwarzschild) and r_isco(0.9) = 2.320883; r_isco(a -> 1) -> 1."""
    assert r_isco(0.0) == pytest.approx(6.0, abs=1e-12)
    assert r_isco(0.9) == pytest.approx(2.320883, abs=5e-7)
    assert r_isco(0.999999) < 1.02


@pytest.mark.parametrize("a", [0.0, 0.3, 0.6, 0.9, 0.95])
@pytest.mark.parametrize("dr", [0.3, 4.0, 8.0, 40.0])
def test_first_law_dE_dL_equals_Omega(a, dr):
    """dE/dL = Omega along the circular-orbit sequence (first law of binary mechanics),
    at r = r_isco(a) + dr."""
    r = r_isco(a) + dr
    h = 1e-5 * r
    dE = (energy(a, r + h) - energy(a, r - h)) / (2 * h)
    dL = (angular_momentum(a, r + h) - angular_momentum(a, r - h)) / (2 * h)
    assert dE / dL == pytest.approx(omega_phi(a, r), rel=1e-8)


@pytest.mark.parametrize("a", [0.0, 0.5, 0.9])
@pytest.mark.parametrize("dr", [0.2, 1.0, 9.0, 75.0])
def test_dL_dr_matches_numerical_derivative(a, dr):
    """The closed-form dL/dr equals a 4th-order finite difference of L(r), r = r_isco + dr."""
    r = r_isco(a) + dr
    h = 1e-3
    L = lambda x: angular_momentum(a, x)  # noqa: E731
    fd = (-L(r + 2 * h) + 8 * L(r + h) - 8 * L(r - h) + L(r - 2 * h)) / (12 * h)
    assert dL_dr(a, r) == pytest.approx(fd, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("a", [0.0, 0.5, 0.9, 0.95])
def test_dL_dr_vanishes_at_isco(a):
    """The ISCO is the minimum of L(r): dL/dr = 0 there and > 0 outside."""
    assert abs(dL_dr(a, r_isco(a))) < 1e-9
    assert dL_dr(a, r_isco(a) + 0.01) > 0


def test_newtonian_limit():
    """At large r, E -> 1 - 1/(2r), L -> sqrt(r), Omega -> r^{-3/2}."""
    r = 1e6
    assert 1 - energy(0.7, r) == pytest.approx(0.5 / r, rel=1e-5)
    assert angular_momentum(0.7, r) == pytest.approx(np.sqrt(r), rel=1e-5)
    assert omega_phi(0.7, r) == pytest.approx(r**-1.5, rel=1e-8)


def test_omega_cbrt_is_the_cube_root_of_omega():
    """omega_cbrt (binomial start, two Halley steps) against numpy's cube root from the ISCO
    (where a r^{-3/2} is largest) to r = 300, for spins up to the flux table's 0.95: within a
    few ulp. A wrong series coefficient with one Halley step left is off by up to 1e-10, a
    start without the spin's correction by 1e-5 after both steps, a dropped a everywhere."""
    for a in (0.0, 0.3, 0.7, 0.9, 0.95):
        r = np.geomspace(r_isco(a) + 1e-3, 300.0, 2001)
        om = omega_phi(a, r)
        third = np.array([omega_cbrt(np.sqrt(ri), oi, a) for ri, oi in zip(r, om)])
        assert np.max(np.abs(third / np.cbrt(om) - 1.0)) < 4e-15, a

"""The template's domain, probed on both sides of each boundary."""

import math

import numpy as np
import pytest

from emrigas.orbits import r_isco
from emrigas.parameters import M1_RANGE_MSUN, Q_RANGE, in_domain, physical, case_parameters

SPINS = (0.0, 0.95)


def _theta(**changes):
    theta = np.array([math.log(1e6), math.log(1e3), 0.9, 10.0, 1.0, 2.0, 0.5, 1.0, 0.5, 1.0,
                      1e-5, 4.0])
    for name, value in changes.items():
        theta[["lnM1", "lnM2", "a", "r0", "Phi0", "D_L", "cos_theta_S", "phi_S", "cos_theta_K",
               "phi_K", "A", "n"].index(name)] = value
    return theta


@pytest.mark.parametrize("name, inside, outside", [
    ("a", 0.95, 0.95 + 1e-9), ("r0", r_isco(0.9) + 1e-3 + 1e-9, r_isco(0.9) + 1e-3),
    ("D_L", 1e-9, 0.0), ("cos_theta_S", 1.0, 1.0 + 1e-12), ("cos_theta_K", -1.0, -1.0 - 1e-12),
])
def test_each_boundary_on_both_sides(name, inside, outside):
    """Just inside a limit is in the domain, just outside is not (an off-by-the-stop-offset
    r0 or a strict/loose inequality swapped fails one side)."""
    assert in_domain(_theta(**{name: inside}), SPINS, 1e-3)
    assert not in_domain(_theta(**{name: outside}), SPINS, 1e-3)


def test_mass_and_mass_ratio_limits():
    lo, hi = (math.log(m) for m in M1_RANGE_MSUN)
    assert in_domain(_theta(lnM1=hi, lnM2=hi + math.log(1e-3)), SPINS, 1e-3)
    assert not in_domain(_theta(lnM1=hi + 1e-9, lnM2=hi + math.log(1e-3)), SPINS, 1e-3)
    q_hi = math.log(1e6 * Q_RANGE[1])
    assert in_domain(_theta(lnM2=q_hi - 1e-9), SPINS, 1e-3)
    assert not in_domain(_theta(lnM2=q_hi + 1e-9), SPINS, 1e-3)
    assert not in_domain(_theta(A=np.nan), SPINS, 1e-3)


def test_case_parameters_and_physical_are_inverse():
    """theta uses ln masses and cosines of the polar angles (paper appendix): literal values
    for case 1 (a sign or log slip in the mapping fails)."""
    case = {"M1": 2.2e6, "q": 1e-4, "a": 0.9, "r0": 15.1, "Phi0": 5.45, "theta_S": 1.88,
            "phi_S": 1.43, "theta_K": 3.059, "phi_K": 1.59}
    theta = case_parameters(case, 2.3, 2e-5, 4.0)
    assert theta[0] == pytest.approx(14.603968, abs=1e-6)  # ln 2.2e6
    assert theta[1] == pytest.approx(5.393628, abs=1e-6)  # ln 220
    assert theta[6] == pytest.approx(-0.304300, abs=1e-6)  # cos 1.88
    m1, q, *_ = physical(theta)
    assert (m1, q) == (pytest.approx(2.2e6), pytest.approx(1e-4))
    assert physical(theta)[8] == pytest.approx(3.059)

"""Gas torques: paper Eqs. 1, 2 and 6 and the tabulated torque (docs/physics.md section 4)."""

import numpy as np
import pytest

from emrigas.torques import (TorqueModel, amplitude_type_I, ldot_newtonian, ldot_power_law,
                             sigma_geometric, type_II_suppression)

Q = 1e-3


def test_power_law_sign_convention_and_values():
    """Eq. 6 at literal values (computed separately): Ldot_N(q = 1e-3, r = 10) = -2.0239e-6;
    A = 2e-5, n = 4 at r = 12 gives -4.43405e-11; A > 0 removes angular momentum (inward),
    A < 0 adds it (a flipped sign, a wrong reference radius or exponent fails)."""
    assert ldot_newtonian(Q, 10.0) == pytest.approx(-2.023857702507763e-06, rel=1e-12)
    assert ldot_power_law(2e-5, 4.0, Q, 12.0) == pytest.approx(-4.434050067376326e-11, rel=1e-12)
    assert ldot_power_law(1e-4, 4.0, Q, 12.0) < 0 < ldot_power_law(-1e-4, 4.0, Q, 12.0)


@pytest.mark.parametrize("sigma0, m1, expected", [
    (1.40e7, 2.2e6, 6.68e-5), (1.8e8, 1.0e6, 3.90e-4), (4.6e7, 2.0e7, 2.00e-3)])
def test_type_I_amplitude_of_paper_cases(sigma0, m1, expected):
    """A_I = Sigma0 Mach^2 10^4.5 G^2 M1 / ((32/5) c^4) for Table I (docs/physics.md section 4)."""
    assert amplitude_type_I(sigma0, 20.0, m1) == pytest.approx(expected, rel=5e-3)


def test_type_I_is_power_law_n4_in_newtonian_limit():
    """Eq. 1 with Sigma ~ r^-1/2 and Kepler Omega equals the n = 4 power law of amplitude A_I."""
    m1, s0 = 2.2e6, 1.4e7
    model = TorqueModel.type_I(s0, 20.0, m1)
    r = np.array([1e3, 2e3, 4e3])  # far out, where Omega -> r^-3/2 even for a != 0
    ratio = model.ldot(0.9, r, Q) / ldot_newtonian(Q, r)
    assert ratio == pytest.approx(amplitude_type_I(s0, 20.0, m1) * (r / 10) ** 4, rel=1e-3)


def test_type_II_suppression_factor():
    """Eq. 2: Ldot_II / Ldot_I = 1 / (1 + 0.04 q^2 Mach^5 / alpha); -> 1 for small q."""
    assert type_II_suppression(1e-3, 20.0, 0.03) == pytest.approx(1 / (1 + 0.04e-6 * 3.2e6 / 0.03))
    assert type_II_suppression(1e-8, 20.0, 0.03) == pytest.approx(1.0, abs=1e-9)
    m1 = 1e6
    t1 = TorqueModel.type_I(1.8e8, 20.0, m1).ldot(0.9, 10.0, Q)
    t2 = TorqueModel.type_II(1.8e8, 20.0, 0.03, m1).ldot(0.9, 10.0, Q)
    assert t2 / t1 == pytest.approx(type_II_suppression(Q, 20.0, 0.03))


def test_sigma_unit_conversion():
    """Sigma in units of M1 / r_g^2 with r_g = G M1 / c^2: Sigma_SI r_g^2 / M1 (= Sigma_SI G^2 M1 / c^4)."""
    m1_kg = 1e6 * 1.988409870698051e30
    r_g = 6.67430e-11 * m1_kg / 299792458.0**2
    assert r_g == pytest.approx(1.4767e9, rel=1e-4)  # 1e6 Msun gravitational radius [m]
    assert sigma_geometric(1e7, 1e6) == pytest.approx(1e7 * r_g**2 / m1_kg, rel=1e-12)


def test_tabulated_torque_reproduces_synthetic_power_law():
    """A torque table sampled from an exact power law is interpolated to 1e-7 between nodes."""
    r = np.linspace(2.3, 20.0, 400)
    table = TorqueModel.table(r, ldot_power_law(3e-5, 4.0, Q, r))
    r_mid = 0.5 * (r[1:] + r[:-1])
    exact = ldot_power_law(3e-5, 4.0, Q, r_mid)
    assert np.max(np.abs(table.ldot(0.9, r_mid, Q) / exact - 1)) < 1e-7
    # outside the table the torque is held at the end values
    assert table.ldot(0.9, 30.0, Q)[0] == pytest.approx(ldot_power_law(3e-5, 4.0, Q, 20.0))


def test_tabulated_torque_rejects_bad_radii():
    with pytest.raises(ValueError, match="strictly increasing"):
        TorqueModel.table([3.0, 2.0, 4.0, 5.0], [1, 2, 3, 4])

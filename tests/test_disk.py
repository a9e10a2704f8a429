"""Disk models (paper Eqs. 10-13, docs/physics.md section 8) against independent numbers,
and the inversion of an (A, n) posterior."""

import numpy as np
import pytest

from emrigas.disk import (MODELS, credible_level, disk_exponents, invert, measured_combination,
                          structure_exponents)


def test_constant_opacity_is_the_shakura_sunyaev_middle_region():
    """Gas pressure with electron scattering (kappa constant): the textbook scalings
    Sigma ~ alpha^-4/5 Mdot^3/5 M^1/5 R^-3/5 and H ~ alpha^-1/10 Mdot^1/5 M^-7/20 R^21/20
    (Shakura & Sunyaev 1973, middle region). A wrong sign or factor in any of the disk
    equations solved in ``structure_exponents`` moves at least one of these."""
    e = structure_exponents((0.0, 0.0))
    assert e["Sigma"] == pytest.approx({"alpha": -4 / 5, "Mdot": 3 / 5, "M": 1 / 5, "R": -3 / 5})
    assert e["H"] == pytest.approx({"alpha": -1 / 10, "Mdot": 1 / 5, "M": -7 / 20, "R": 21 / 20})


def test_constant_mach_disk_matches_paper_eq_10():
    """kappa ~ rho T^-1 gives the paper's Eq. 10 exponents (Sigma ~ M6^4/15 alpha^-11/15
    f^3/5 r^-1/2) and H ~ r, i.e. a constant Mach number, as the simulations assume; its H
    carries alpha^-2/15, which the printed Eq. 11 lacks."""
    e = disk_exponents((1.0, -1.0))
    assert e["Sigma"] == pytest.approx({"M": 4 / 15, "alpha": -11 / 15, "f": 3 / 5, "r": -1 / 2})
    assert e["H"] == pytest.approx({"M": 13 / 15, "alpha": -2 / 15, "f": 1 / 5, "r": 1.0})


@pytest.mark.parametrize("model, n", [("constant_mach", 4.0), ("constant_opacity", 19 / 5),
                                      ("constant_opacity_printed", 19 / 5)])
def test_torque_slope_from_the_profiles(model, n):
    """n = 9/2 + dlnSigma/dlnr - 2 (dlnH/dlnr - 1): 4 for constant Mach (paper), and
    9/2 - 3/5 - 1/10 = 19/5 for constant opacity (the paper states 22/5)."""
    assert MODELS[model].slope == pytest.approx(n)


@pytest.mark.parametrize("model, k", [("constant_mach", -2 / 7), ("constant_opacity", -1 / 3),
                                      ("constant_opacity_printed", -2 / 5)])
def test_the_combination_the_gw_data_measure(model, k):
    """The paper states that A measures Sigma_0 f^-2/7 (constant Mach) and Sigma_0 f^-1/3
    (constant opacity): the derived exponents give both; the printed Eqs. 12-13 give -2/5."""
    assert measured_combination(MODELS[model]) == pytest.approx(k)


def test_case1_disk_numbers():
    """Case 1's Sigma_0 = 1.4e7 kg/m^2 at alpha = 0.01, constant Mach: f_0.1 = 29.1 and
    Mach = 19.9 (the paper's Table I Mach is 20); the Type I amplitude at those values is the
    6.68e-5 of the torque module."""
    model = MODELS["constant_mach"]
    f = model.f_edd_from_sigma(2.2e6, 0.01, 1.4e7)
    assert f / 0.1 == pytest.approx(29.1, rel=2e-3)
    sigma0, mach, amp, n = model.forward(2.2e6, 0.01, f)
    assert sigma0 == pytest.approx(1.4e7) and mach == pytest.approx(19.9, rel=2e-3)
    assert amp == pytest.approx(6.68e-5 * (mach / 20.0) ** 2, rel=5e-3) and n == 4.0


def test_reference_normalisation_and_mach():
    """At M6 = alpha_0.01 = f_0.1 = r_10 = 1 the profiles are the paper's coefficients, and
    Mach = r / H with r = 10 G M / c^2 = 1.4767e10 m (a unit slip in Mach fails)."""
    model = MODELS["constant_opacity"]
    sigma, h = model.profiles(1e6, 0.01, 0.1)
    assert (sigma, h) == (pytest.approx(1.1e5), pytest.approx(9.6e7))
    assert model.forward(1e6, 0.01, 0.1)[1] == pytest.approx(1.4767e10 / 9.6e7, rel=1e-4)
    assert model.profiles(1e6, 0.01, 0.2)[0] == pytest.approx(1.1e5 * 2 ** 0.6)


@pytest.mark.parametrize("model", ["constant_mach", "constant_opacity"])
def test_inversion_round_trip(model):
    """An (A, n) posterior synthesised around the prediction of known (alpha, f_Edd): the truth
    lies inside the 68% highest-density region of the grid posterior, and well outside it
    (> 95%) for a posterior around a 3x larger A; the effective sample size is large."""
    m = MODELS[model]
    alpha, f_edd, m1 = 0.03, 0.5, 2.2e6
    _, _, amp, n = m.forward(m1, alpha, f_edd)
    rng = np.random.default_rng(7)
    amp_s = amp * (1 + 0.05 * rng.standard_normal(4000))
    n_s = n + 0.1 * rng.standard_normal(4000)
    for scale, inside in ((1.0, True), (3.0, False)):
        la, lf, w = invert(m, m1, scale * amp_s, n_s, (-3, 0), (-3, 3), n_grid=200)
        at = int(np.argmin((la - np.log10(alpha)) ** 2 + (lf - np.log10(f_edd)) ** 2))
        level = credible_level(w, at)
        assert (level < 0.68) if inside else (level > 0.95), level
        assert 1.0 / np.sum(w**2) > 500
    assert w.sum() == pytest.approx(1.0)


def test_inversion_refuses_a_collapsed_posterior():
    """An unconverged posterior whose equal-weight samples repeat a handful of points (what a
    run stopped by sampler.maxcall leaves) is refused with a message naming the cause, not
    handed to the KDE (which raised an opaque LinAlgError, or with 3 points would return a
    spuriously sharp grid posterior)."""
    m = MODELS["constant_mach"]
    _, _, amp, n = m.forward(2.2e6, 0.03, 0.5)
    rng = np.random.default_rng(1)
    pick = rng.integers(0, 5, 4000)  # 4000 samples of 5 distinct points
    amp_s = amp * (1 + 0.05 * rng.standard_normal(5))[pick]
    n_s = (n + 0.1 * rng.standard_normal(5))[pick]
    with pytest.raises(ValueError, match="distinct posterior samples.*maxcall"):
        invert(m, 2.2e6, amp_s, n_s, (-3, 0), (-3, 3), n_grid=50)

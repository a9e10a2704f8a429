"""Disk models of docs/physics.md section 8 and the inversion of an (A, n) posterior."""

import numpy as np
import pytest

from emrigas.disk import (amplitude_exponents, disk_forward, f_edd_from_sigma, invert,
                          weighted_interval)


def test_case1_disk_numbers():
    """Case 1's Sigma_0 = 1.4e7 kg/m^2 with alpha = 0.01, constant Mach: f_0.1 = 29.1 and
    Mach = 19.9 (the paper's Table I Mach is 20)."""
    f = f_edd_from_sigma("constant_mach", 2.2e6, 0.01, 1.4e7)
    assert f / 0.1 == pytest.approx(29.1, rel=2e-3)
    sigma0, mach, amp, n = disk_forward("constant_mach", 2.2e6, 0.01, f)
    assert sigma0 == pytest.approx(1.4e7) and mach == pytest.approx(19.9, rel=2e-3)
    assert n == 4.0 and amp > 0


@pytest.mark.parametrize("model", ["constant_mach", "constant_opacity"])
def test_forward_is_the_stated_power_law(model):
    """A = A_ref alpha^p f^s: check the exponents by finite ratios; slopes 4 and 22/5."""
    p, s = amplitude_exponents(model)
    a1, a2 = (disk_forward(model, 1e6, al, 0.5)[2] for al in (0.01, 0.1))
    f1, f2 = (disk_forward(model, 1e6, 0.05, f)[2] for f in (0.1, 1.0))
    assert np.log10(a2 / a1) == pytest.approx(p) and np.log10(f2 / f1) == pytest.approx(s)
    assert disk_forward(model, 1e6, 0.01, 0.5)[3] == {"constant_mach": 4.0,
                                                       "constant_opacity": 22 / 5}[model]


@pytest.mark.parametrize("model", ["constant_mach", "constant_opacity"])
def test_inversion_round_trip(model):
    """An (A, n) posterior synthesised around the prediction of known (alpha, f_Edd): the
    (alpha, f_Edd) samples near the true alpha bracket the true f_Edd (90%), and a posterior
    around a 3x larger A excludes it."""
    alpha, f_edd, m1 = 0.03, 0.5, 2.2e6
    _, _, amp, n = disk_forward(model, m1, alpha, f_edd)
    rng = np.random.default_rng(7)
    amp_s = amp * (1 + 0.05 * rng.standard_normal(4000))
    n_s = n + 0.1 * rng.standard_normal(4000)
    for scale, inside in ((1.0, True), (3.0, False)):
        la, lf, w = invert(model, m1, scale * amp_s, n_s, (-3, 0), (-2, 2))
        near = np.abs(la - np.log10(alpha)) < 0.05
        lo, hi = weighted_interval(lf[near], w[near])
        assert (lo <= np.log10(f_edd) <= hi) == inside
    assert np.isclose(w.sum(), 1.0)

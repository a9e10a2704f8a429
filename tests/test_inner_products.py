"""Inner products against analytic targets."""

import numpy as np
import pytest

from emrigas.inner_products import (gauss_legendre, inner_product_fft, snr_fft, tukey,
                                    tukey_weight)


class WhiteNoise:
    """A flat one-sided PSD S (the inner product then has closed forms)."""

    def __init__(self, s):
        self.s = s

    def psd(self, f):
        return np.full_like(f, self.s)


def test_white_noise_sinusoid_snr_is_analytic():
    """For flat S, <h|h> = 4 int |h~|^2 / S df = (2 / S) int h^2 dt, so a sinusoid of
    amplitude A over T has SNR^2 = A^2 T / S per channel (a missing factor 2 or 4, a
    one- vs two-sided PSD, or a wrong df fails)."""
    dt, n = 5.0, 2**16
    t = np.arange(n) * dt
    h = 3e-21 * np.sin(2 * np.pi * 0.01 * t)
    s = 1e-40
    snr2 = inner_product_fft((h, h), None, dt, WhiteNoise(s), f_min=0.0)
    assert snr2 == pytest.approx(2 * (3e-21) ** 2 * n * dt / s, rel=1e-4)  # two channels


def test_inner_product_is_bilinear_and_symmetric():
    """<a|b> = <b|a>, <a|2b> = 2<a|b>, and orthogonal phases (sin against cos over whole
    cycles) vanish (|a~| |b~| in place of Re a~* b~ keeps the first two, not the last)."""
    dt, n = 5.0, 16000  # 800 whole cycles
    t = np.arange(n) * dt
    a = np.sin(2 * np.pi * 0.01 * t)
    b = np.cos(2 * np.pi * 0.01 * t)
    noise = WhiteNoise(1.0)
    ab = inner_product_fft((a, a), (a + b, a), dt, noise)
    assert ab == pytest.approx(inner_product_fft((a + b, a), (a, a), dt, noise), rel=1e-12)
    assert inner_product_fft((a, a), (2 * a, 2 * a), dt, noise) == pytest.approx(
        2 * snr_fft((a, a), dt, noise) ** 2, rel=1e-12)
    assert abs(inner_product_fft((a,), (b,), dt, noise)) < 1e-6 * snr_fft((a,), dt, noise) ** 2


def test_continuous_tukey_matches_the_discrete_window():
    """The fast likelihood's tukey_weight(t) is the FFT reference's window sampled at its
    samples (a taper applied at a different place, or its square missing, shifts both)."""
    n, alpha, dt = 1001, 0.2, 2.0
    t = np.arange(n) * dt
    w = np.array([tukey_weight(x, (n - 1) * dt, alpha) for x in t])
    assert np.allclose(w, tukey(n, alpha), atol=1e-12)
    assert tukey_weight(-1.0, 10.0, 0.1) == 0.0 and tukey_weight(5.0, 10.0, 0.0) == 1.0


def test_gauss_legendre_cumulative_quadrature():
    """The cumulative matrix integrates a degree-11 polynomial from each node to 1 exactly."""
    x, w, jmat, coef = gauss_legendre(12)
    f = 1 + x + 3 * x**5 - 2 * x**11
    exact = [(1 + 1 / 2 + 3 / 6 - 2 / 12) - (xi + xi**2 / 2 + xi**6 / 2 - xi**12 / 6) for xi in x]
    assert np.allclose(jmat @ f, exact, atol=1e-12)
    assert w.sum() == pytest.approx(2.0)

r"""Noise-weighted inner products and SNRs of the two LISA channels (paper Sec. II B).

``inner_product_fft`` is the exact reference: <a|b> = 4 Re sum_f a~*(f) b~(f) / S_n(f) df over
the FFT of full-rate time series, summed over channels I and II, with an optional Tukey taper.
``snr_envelope`` is the fast path for a slowly chirping signal h = Re[H e^{i Psi}]:
<h|h> ~ int sum_alpha |H_alpha(t)|^2 / S_n(f_gw(t)) dt (``docs/physics.md`` section 7).
"""

import math

import numpy as np
from numba import njit


def tukey(n, alpha):
    """Tukey window of n samples with taper fraction alpha (0 = no taper)."""
    if alpha <= 0:
        return np.ones(n)
    from scipy.signal.windows import tukey as _tukey

    return _tukey(n, alpha)


@njit(cache=True, error_model="numpy")
def tukey_weight(t, t_w, alpha):
    """Value at time t [s] of the Tukey window over [0, t_w] with taper fraction alpha (the
    continuous form of ``tukey``; 0 outside [0, t_w])."""
    if t < 0.0 or t > t_w:
        return 0.0
    if alpha <= 0.0:
        return 1.0
    x = min(t, t_w - t) / t_w
    return 1.0 if x >= 0.5 * alpha else 0.5 * (1.0 - math.cos(2.0 * math.pi * x / alpha))


def channel_spectra(channels, dt_s, taper=0.0, f_min=1e-5):
    """(f [Hz], [a~_I, a~_II] [1/Hz]) of windowed series zero-padded to a fast FFT length
    (which samples the same continuous spectrum more finely), for f >= f_min."""
    import scipy.fft

    n = len(channels[0])
    window = tukey(n, taper)
    n_fft = scipy.fft.next_fast_len(n, real=True)
    f = np.fft.rfftfreq(n_fft, d=dt_s)
    keep = f >= f_min
    return f[keep], [scipy.fft.rfft(np.asarray(c, float) * window, n_fft)[keep] * dt_s
                     for c in channels]


def spectral_product(f, a_spec, b_spec, psd):
    """<a|b> = 4 Re sum a~* b~ / S_n df over channels, from ``channel_spectra`` outputs."""
    weight = 4.0 * (f[1] - f[0]) / psd
    return float(sum(np.sum(weight * (a.conj() * b).real) for a, b in zip(a_spec, b_spec)))


def inner_product_fft(a_channels, b_channels, dt_s, noise, taper=0.0, f_min=1e-5):
    """Exact <a|b> summed over channels; each argument is a tuple (h_I, h_II) sampled at dt_s;
    ``noise`` is a ``noise.NoiseModel``; ``b_channels=None`` means b = a."""
    f, a_spec = channel_spectra(a_channels, dt_s, taper, f_min)
    b_spec = a_spec if b_channels is None else channel_spectra(b_channels, dt_s, taper, f_min)[1]
    return spectral_product(f, a_spec, b_spec, noise.psd(f))


def snr_fft(channels, dt_s, noise, taper=0.0):
    """Exact SNR sqrt(<h|h>) of a two-channel time series."""
    return math.sqrt(inner_product_fft(channels, None, dt_s, noise, taper))


def snr_envelope(t_s, envelope_sq, f_gw, noise):
    """Fast SNR from the envelope: sqrt(int sum_alpha |H_alpha|^2 / S_n(f_gw) dt) (trapezoid)."""
    return float(np.sqrt(np.trapezoid(envelope_sq / noise.psd(f_gw), t_s)))


def gauss_legendre(nq):
    """Nodes x, weights w on [-1, 1], the matrix J[j, k] = int_{x_j}^1 l_k(x) dx of the
    Lagrange basis l_k (cumulative quadrature from the top of a panel) and the Legendre
    coefficients of the interpolant from node values."""
    from numpy.polynomial import legendre

    x, w = legendre.leggauss(nq)
    vander = legendre.legvander(x, nq - 1)  # P_m(x_j)
    tail = np.empty((nq, nq))  # int_{x_j}^1 P_m = (P_{m-1} - P_{m+1}) / (2m + 1), m >= 1
    tail[:, 0] = 1.0 - x
    full = legendre.legvander(x, nq)
    for m in range(1, nq):
        tail[:, m] = (full[:, m - 1] - full[:, m + 1]) / (2 * m + 1)
    coef = np.linalg.inv(vander)
    return x, w, tail @ coef, coef

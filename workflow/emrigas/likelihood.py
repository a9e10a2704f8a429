r"""Noise-weighted inner products and SNRs of the two LISA channels (``physics.md`` section 7).

``inner_product_fft`` is the exact reference: <a|b> = 4 Re sum_f a~*(f) b~(f) / S_n(f) df over
the FFT of full-rate time series, summed over channels I and II, with an optional Tukey taper.
``snr_envelope`` is the fast path for a slowly chirping signal h = Re[H e^{i Psi}]:
<h|h> ~ int sum_alpha |H_alpha(t)|^2 / S_n(f_gw(t)) dt on a coarse time grid.
"""

import numpy as np

from .noise import psd


def tukey(n, alpha):
    """Tukey window of n samples with taper fraction alpha (0 = no taper)."""
    if alpha <= 0:
        return np.ones(n)
    from scipy.signal.windows import tukey as _tukey

    return _tukey(n, alpha)


def inner_product_fft(a_channels, b_channels, dt_s, curve="scird", taper=0.0, f_min=1e-5):
    """Exact <a|b> summed over channels; each argument is a tuple (h_I, h_II) sampled at dt_s."""
    n = a_channels[0].size
    window = tukey(n, taper)
    f = np.fft.rfftfreq(n, d=dt_s)
    keep = f >= f_min
    weight = 4.0 * (f[1] - f[0]) / psd(f[keep], curve)
    total = 0.0
    for a, b in zip(a_channels, b_channels):
        a_f = np.fft.rfft(a * window)[keep] * dt_s
        b_f = np.fft.rfft(b * window)[keep] * dt_s
        total += float(np.sum(weight * (a_f.conj() * b_f).real))
    return total


def snr_fft(channels, dt_s, curve="scird", taper=0.0):
    """Exact SNR sqrt(<h|h>) of a two-channel time series."""
    return np.sqrt(inner_product_fft(channels, channels, dt_s, curve, taper))


def snr_envelope(t_s, envelope_sq, f_gw, curve="scird"):
    """Fast SNR from the envelope: sqrt(int sum_alpha |H_alpha|^2 / S_n(f_gw) dt) (trapezoid)."""
    return float(np.sqrt(np.trapezoid(envelope_sq / psd(f_gw, curve), t_s)))


def calibrated_injection(case, inspiral_fn, dt_s, curve="scird", taper=0.0, n_envelope=20001):
    """A case's injection at the distance that gives its target SNR (paper Sec. III A).

    ``inspiral_fn(t_out_s)`` returns the injected inspiral sampled at t_out_s. The waveform is
    computed at D = 1 Gpc on a ``dt_s`` grid; SNR scales as 1/D, so D_L = SNR_exact(1 Gpc) /
    target, with the exact FFT SNR as the reference. Returns a dict with ``t_s``, ``h_I``,
    ``h_II`` (at D_L), ``D_L_Gpc``, and the SNRs at D_L: ``snr_exact`` (= the target) and
    ``snr`` (the envelope SNR on ``n_envelope`` nodes).
    """
    from .constants import YRSID_SI
    from .waveform import aak_waveform, envelope_power

    t_obs = case["T_obs"] * YRSID_SI
    angles = (case["theta_S"], case["phi_S"], case["theta_K"], case["phi_K"])
    m2 = case["M1"] * case["q"]
    grid = np.arange(0.0, t_obs, dt_s)
    ins = inspiral_fn(grid)
    ok = np.isfinite(ins.r)
    h = aak_waveform(grid[ok], ins.r[ok], ins.phi_phi[ok], case["a"], case["M1"], m2, 1.0, *angles)
    snr_exact_1 = snr_fft(h, dt_s, curve, taper)
    coarse = np.linspace(0.0, t_obs, n_envelope)
    ins_c = inspiral_fn(coarse)
    ok_c = np.isfinite(ins_c.r)
    env, f = envelope_power(coarse[ok_c], ins_c.r[ok_c], case["a"], case["M1"], m2, 1.0, *angles)
    snr_env_1 = snr_envelope(coarse[ok_c], env, f, curve)
    d_l = snr_exact_1 / case["snr"]
    return {"t_s": grid[ok], "h_I": h[0] / d_l, "h_II": h[1] / d_l, "D_L_Gpc": d_l,
            "snr_exact": snr_exact_1 / d_l, "snr": snr_env_1 / d_l}

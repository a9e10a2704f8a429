r"""Augmented analytic kludge (AAK) waveform of a quasi-circular equatorial inspiral, with the
long-wavelength two-channel LISA response (``docs/physics.md`` section 6; Barack & Cutler 2004,
Chua, Moore & Gair 2017).

For e = 0 only the n = 2 harmonic survives. With Omega from r(t) and the azimuthal phase
Phi_phi(t) from the trajectory (not the polar phase: for equatorial Kerr orbits they differ):

    Amp     = (M1 Omega_SI)^{2/3} M2 / D                      (G = c = 1, times in s)
    A_+     = 2 Amp (1 + (L.n)^2) cos Psi,   A_x = -4 Amp (L.n) sin Psi,
    Psi     = 2 Phi_phi + Phi_D,  Phi_D = 2 pi f_gw AU sin(theta_S) cos(phibar - phi_S),
    h_alpha = (sqrt 3 / 2) (F+_alpha A_+ + Fx_alpha A_x),     alpha = I, II,

with LISA's orbital phase phibar = 2 pi t / yr and the detector-frame angles and pattern
functions of Cutler (1998); channel II is channel I with the detector azimuth shifted by -pi/4.
Equivalently h_alpha = Re[H_alpha e^{i Psi}] with the slowly varying complex envelope
H_alpha = (sqrt 3 / 2) Amp (2 (1 + L.n^2) F+_alpha + 4 i L.n Fx_alpha), which the fast SNR uses.
"""

import math

import numpy as np
from numba import njit

from .constants import AU_S, GPC_S, MTSUN_SI, YRSID_SI

SQRT3 = math.sqrt(3.0)


@njit(cache=True)
def pattern_functions(cos_d, phi_d, psi):
    """(F+, Fx) of one long-wavelength channel for source angles (theta_d, phi_d) in the
    detector frame and polarisation angle psi; channel II is this with phi_d - pi/4."""
    c2p, s2p = math.cos(2.0 * psi), math.sin(2.0 * psi)
    c2f, s2f = math.cos(2.0 * phi_d), math.sin(2.0 * phi_d)
    half = 0.5 * (1.0 + cos_d * cos_d)
    return half * c2f * c2p - cos_d * s2f * s2p, half * c2f * s2p + cos_d * s2f * c2p


@njit(cache=True)
def _antenna(t, theta_s, phi_s, theta_k, phi_k):
    """Pattern functions (F+_I, Fx_I, F+_II, Fx_II) at time t [s] (Cutler 1998)."""
    phibar = 2.0 * math.pi * t / YRSID_SI
    cs, ss = math.cos(theta_s), math.sin(theta_s)
    ck, sk = math.cos(theta_k), math.sin(theta_k)
    cos_d = 0.5 * cs - 0.5 * SQRT3 * ss * math.cos(phibar - phi_s)
    phi_d = phibar + math.atan2(0.5 * SQRT3 * cs + 0.5 * ss * math.cos(phibar - phi_s),
                                ss * math.sin(phibar - phi_s))
    psi_up = (0.5 * ck - 0.5 * SQRT3 * sk * math.cos(phibar - phi_k)
              - cos_d * (ck * cs + sk * ss * math.cos(phi_k - phi_s)))
    psi_dn = (0.5 * sk * ss * math.sin(phi_k - phi_s)
              - 0.5 * SQRT3 * math.cos(phibar) * (ck * ss * math.sin(phi_s) - cs * sk * math.sin(phi_k))
              - 0.5 * SQRT3 * math.sin(phibar) * (cs * sk * math.cos(phi_k) - ck * ss * math.cos(phi_s)))
    psi = math.atan2(psi_up, psi_dn)
    fp1, fx1 = pattern_functions(cos_d, phi_d, psi)
    fp2, fx2 = pattern_functions(cos_d, phi_d - 0.25 * math.pi, psi)
    return fp1, fx1, fp2, fx2


@njit(cache=True)
def inclination(theta_s, phi_s, theta_k, phi_k):
    """L.n: cosine of the angle between the orbital angular momentum (along the spin) and the
    line of sight."""
    return (math.cos(theta_s) * math.cos(theta_k)
            + math.sin(theta_s) * math.sin(theta_k) * math.cos(phi_k - phi_s))


@njit(cache=True)
def envelope_node(t, om, m1_s, m2_over_d, ln, theta_s, phi_s, theta_k, phi_k):
    """Complex envelopes H_I, H_II, the Doppler phase Phi_D [rad] and f_gw [Hz] at time t [s]
    for orbital frequency ``om`` [1/M1]; ``m2_over_d`` = M2 [s] / D [s]. The strain of channel
    alpha is Re[H_alpha e^{i (2 Phi_phi + Phi_D)}]."""
    f_gw = om / (math.pi * m1_s)
    amp = 0.5 * SQRT3 * om ** (2.0 / 3.0) * m2_over_d
    phibar = 2.0 * math.pi * t / YRSID_SI
    doppler = 2.0 * math.pi * f_gw * AU_S * math.sin(theta_s) * math.cos(phibar - phi_s)
    fp1, fx1, fp2, fx2 = _antenna(t, theta_s, phi_s, theta_k, phi_k)
    cp, cx = 2.0 * amp * (1.0 + ln * ln), 4.0 * amp * ln
    return complex(cp * fp1, cx * fx1), complex(cp * fp2, cx * fx2), doppler, f_gw


@njit(cache=True)
def _aak(t, r, phi, a, m1_msun, m2_msun, d_gpc, theta_s, phi_s, theta_k, phi_k, h1, h2):
    m1_s = m1_msun * MTSUN_SI
    m2_over_d = m2_msun * MTSUN_SI / (d_gpc * GPC_S)
    ln = inclination(theta_s, phi_s, theta_k, phi_k)
    for i in range(t.size):
        om = 1.0 / (r[i] * math.sqrt(r[i]) + a)  # Omega [1/M1]
        e1, e2, doppler, _ = envelope_node(t[i], om, m1_s, m2_over_d, ln, theta_s, phi_s,
                                           theta_k, phi_k)
        phase = complex(math.cos(2.0 * phi[i] + doppler), math.sin(2.0 * phi[i] + doppler))
        h1[i] = (e1 * phase).real
        h2[i] = (e2 * phase).real


@njit(cache=True)
def _envelope_power(t, r, a, m1_msun, m2_msun, d_gpc, theta_s, phi_s, theta_k, phi_k, out):
    """sum over channels of |H_alpha|^2 and f_gw [Hz] at each time (for the envelope SNR)."""
    m1_s = m1_msun * MTSUN_SI
    m2_over_d = m2_msun * MTSUN_SI / (d_gpc * GPC_S)
    ln = inclination(theta_s, phi_s, theta_k, phi_k)
    f = np.empty(t.size)
    for i in range(t.size):
        om = 1.0 / (r[i] * math.sqrt(r[i]) + a)
        e1, e2, _, f[i] = envelope_node(t[i], om, m1_s, m2_over_d, ln, theta_s, phi_s,
                                        theta_k, phi_k)
        out[i] = abs(e1) ** 2 + abs(e2) ** 2
    return f


def envelope_power(t_s, r, a, m1_msun, m2_msun, d_gpc, theta_s, phi_s, theta_k, phi_k):
    """(sum_alpha |H_alpha(t)|^2, f_gw(t) [Hz]) on ``t_s``: the slowly varying envelope."""
    t = np.ascontiguousarray(t_s, float)
    out = np.empty(t.size)
    f = _envelope_power(t, np.ascontiguousarray(r, float), float(a), float(m1_msun),
                        float(m2_msun), float(d_gpc), float(theta_s), float(phi_s),
                        float(theta_k), float(phi_k), out)
    return out, f


def aak_waveform(t_s, r, phi_phi, a, m1_msun, m2_msun, d_gpc, theta_s, phi_s, theta_k, phi_k):
    """Channels (h_I, h_II) [strain] on the trajectory's time grid ``t_s`` [s].

    ``r`` [M1] and ``phi_phi`` [rad] are the trajectory sampled at ``t_s``; angles in rad
    (sky position theta_S, phi_S and spin orientation theta_K, phi_K in the ecliptic frame).
    """
    t = np.ascontiguousarray(t_s, float)
    h1 = np.empty(t.size)
    h2 = np.empty(t.size)
    _aak(t, np.ascontiguousarray(r, float), np.ascontiguousarray(phi_phi, float), float(a),
         float(m1_msun), float(m2_msun), float(d_gpc), float(theta_s), float(phi_s),
         float(theta_k), float(phi_k), h1, h2)
    return h1, h2

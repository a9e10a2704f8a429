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

# cos and sin from a table of both at _TURN_STEPS angles per turn and the angle-addition
# formula, the remainder d (|d| <= pi / _TURN_STEPS) by its Taylor series to d^5: the first
# term left out, d^6 / 720, is 1.2e-18. The fast ln L takes two per node and one per plunge
# window sample, where glibc's sincos was 12% of its time (perf, 2026-12-24) and numba's pip
# build has no vectorised one. The table of the same kind in LALSuite is XLALSinCosLUT.
_TURN_STEPS = 1024
_TURN_TABLE = np.stack([np.cos(2.0 * np.pi * np.arange(_TURN_STEPS) / _TURN_STEPS),
                        np.sin(2.0 * np.pi * np.arange(_TURN_STEPS) / _TURN_STEPS)])


@njit(cache=True, error_model="numpy")
def cos_sin(x):
    """(cos x, sin x) for x [rad], within 1e-15 + 3e-16 |x| of the exact values: the
    reduction of x to a table step rounds x * steps / (2 pi) once, so its error grows like
    that of x's own last bit."""
    u = x * (_TURN_STEPS / (2.0 * math.pi))
    k = math.floor(u + 0.5)
    d = (u - k) * (2.0 * math.pi / _TURN_STEPS)
    j = int(k) & (_TURN_STEPS - 1)
    d2 = d * d
    cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0))
    sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0)))
    c0, s0 = _TURN_TABLE[0, j], _TURN_TABLE[1, j]
    return c0 * cd - s0 * sd, s0 * cd + c0 * sd


@njit(cache=True)
def pattern_functions(cos_d, phi_d, psi):
    """(F+, Fx) of one long-wavelength channel for source angles (theta_d, phi_d) in the
    detector frame and polarisation angle psi; channel II is this with phi_d - pi/4."""
    c2p, s2p = math.cos(2.0 * psi), math.sin(2.0 * psi)
    c2f, s2f = math.cos(2.0 * phi_d), math.sin(2.0 * phi_d)
    half = 0.5 * (1.0 + cos_d * cos_d)
    return half * c2f * c2p - cos_d * s2f * s2p, half * c2f * s2p + cos_d * s2f * c2p


@njit(cache=True)
def sky_frame(theta_s, phi_s, theta_k, phi_k):
    """The sky position's and spin's trigonometry that the response needs, once per source:
    (cos, sin theta_S; cos, sin theta_K; cos, sin phi_S; cos, sin phi_K;
    cos, sin (phi_K - phi_S); L.n), then the coefficients (c0, c1, c2) of the five quantities
    ``antenna`` needs as c0 + c1 cos(phibar) + c2 sin(phibar): cos theta_d, the detector-frame
    y, x (whose c0 = 0 is not stored) and the polarisation's up and dn components."""
    cs, ss = math.cos(theta_s), math.sin(theta_s)
    ck, sk = math.cos(theta_k), math.sin(theta_k)
    cps, sps = math.cos(phi_s), math.sin(phi_s)
    cpk, spk = math.cos(phi_k), math.sin(phi_k)
    c_ks, s_ks = cpk * cps + spk * sps, spk * cps - cpk * sps
    ln = cs * ck + ss * sk * c_ks
    h3 = 0.5 * SQRT3
    # cos theta_d = cs / 2 - h3 ss cos(phibar - phi_S); y = h3 cs + ss cos(phibar - phi_S) / 2;
    # x = ss sin(phibar - phi_S); up = ck / 2 - h3 sk cos(phibar - phi_K) - (L.n) cos theta_d;
    # dn = sk ss s_ks / 2 - h3 cos(phibar) (ck ss sps - cs sk spk)
    #      - h3 sin(phibar) (cs sk cpk - ck ss cps)  (Cutler 1998)
    cd = (0.5 * cs, -h3 * ss * cps, -h3 * ss * sps)
    return np.array([cs, ss, ck, sk, cps, sps, cpk, spk, c_ks, s_ks, ln,
                     cd[0], cd[1], cd[2],
                     h3 * cs, 0.5 * ss * cps, 0.5 * ss * sps,
                     -ss * sps, ss * cps,
                     0.5 * ck - ln * cd[0], -h3 * sk * cpk - ln * cd[1], -h3 * sk * spk - ln * cd[2],
                     0.5 * sk * ss * s_ks, -h3 * (ck * ss * sps - cs * sk * spk),
                     -h3 * (cs * sk * cpk - ck * ss * cps)])


@njit(cache=True, error_model="numpy")
def antenna(t, sky):
    """Pattern functions (F+_I, Fx_I, F+_II, Fx_II) at time t [s] (Cutler 1998) and
    cos(phibar - phi_S), for a ``sky_frame``.

    The detector azimuth phi_d = phibar + atan2(y, x) and the polarisation angle
    psi = atan2(up, dn) enter only as cos and sin of 2 phi_d and 2 psi, which follow from
    x, y, up, dn algebraically (cos 2 atan2(y, x) = (x^2 - y^2) / (x^2 + y^2), ...), and channel
    II's phi_d - pi/4 turns (cos, sin) 2 phi_d into (sin, -cos): one sine, one cosine and one
    division per time instead of sixteen trigonometric calls, the two normalisations
    (x^2 + y^2, up^2 + dn^2) applied once to the products.
    """
    cb, sb = cos_sin(2.0 * math.pi * t / YRSID_SI)  # phibar
    cos_d = sky[11] + sky[12] * cb + sky[13] * sb
    y = sky[14] + sky[15] * cb + sky[16] * sb
    x = sky[17] * cb + sky[18] * sb
    up = sky[19] + sky[20] * cb + sky[21] * sb
    dn = sky[22] + sky[23] * cb + sky[24] * sb
    rr, pp = x * x + y * y, up * up + dn * dn
    c2a, s2a = (x * x - y * y, 2.0 * x * y) if rr > 0.0 else (1.0, 0.0)
    c2p, s2p = (dn * dn - up * up, 2.0 * up * dn) if pp > 0.0 else (1.0, 0.0)
    norm = 1.0 / ((rr if rr > 0.0 else 1.0) * (pp if pp > 0.0 else 1.0))
    c2b, s2b = cb * cb - sb * sb, 2.0 * sb * cb
    c2f, s2f = c2b * c2a - s2b * s2a, s2b * c2a + c2b * s2a
    half = 0.5 * (1.0 + cos_d * cos_d) * norm
    cos_d_n = cos_d * norm
    return (half * c2f * c2p - cos_d_n * s2f * s2p, half * c2f * s2p + cos_d_n * s2f * c2p,
            half * s2f * c2p + cos_d_n * c2f * s2p, half * s2f * s2p - cos_d_n * c2f * c2p,
            cb * sky[4] + sb * sky[5])


@njit(cache=True)
def _antenna(t, theta_s, phi_s, theta_k, phi_k):
    """Pattern functions (F+_I, Fx_I, F+_II, Fx_II) at time t [s] for the given angles."""
    fp1, fx1, fp2, fx2, _ = antenna(t, sky_frame(theta_s, phi_s, theta_k, phi_k))
    return fp1, fx1, fp2, fx2


@njit(cache=True, error_model="numpy")
def envelope_node(t, om, m1_s, m2_over_d, sky, om_third=-1.0):
    """Complex envelopes H_I, H_II, the Doppler phase Phi_D [rad] and f_gw [Hz] at time t [s]
    for orbital frequency ``om`` [1/M1], a ``sky_frame`` and ``m2_over_d`` = M2 [s] / D [s];
    ``om_third`` = om^(1/3) where the caller has it (a cube root costs as much as the rest).
    The strain of channel alpha is Re[H_alpha e^{i (2 Phi_phi + Phi_D)}]."""
    f_gw = om / (math.pi * m1_s)
    if om_third < 0.0:
        om_third = np.cbrt(om)
    amp = 0.5 * SQRT3 * om_third * om_third * m2_over_d
    fp1, fx1, fp2, fx2, cbs = antenna(t, sky)
    doppler = 2.0 * math.pi * f_gw * AU_S * sky[1] * cbs
    ln = sky[10]
    cp, cx = 2.0 * amp * (1.0 + ln * ln), 4.0 * amp * ln
    return complex(cp * fp1, cx * fx1), complex(cp * fp2, cx * fx2), doppler, f_gw


@njit(cache=True, error_model="numpy")
def observed_frequency(t, f_gw, sky):
    """f_gw [Hz] Doppler-shifted by LISA's orbital motion at time t [s]: the frequency of
    e^{i Psi}, f_gw + (1 / 2 pi) d Phi_D / dt (the slow f_gw drift in Phi_D neglected)."""
    cb, sb = cos_sin(2.0 * math.pi * t / YRSID_SI)  # phibar
    sbs = sb * sky[4] - cb * sky[5]  # sin(phibar - phi_S)
    return f_gw * (1.0 - 2.0 * math.pi * AU_S / YRSID_SI * sky[1] * sbs)


@njit(cache=True)
def _aak(t, r, phi, a, m1_msun, m2_msun, d_gpc, theta_s, phi_s, theta_k, phi_k, h1, h2):
    m1_s = m1_msun * MTSUN_SI
    m2_over_d = m2_msun * MTSUN_SI / (d_gpc * GPC_S)
    sky = sky_frame(theta_s, phi_s, theta_k, phi_k)
    for i in range(t.size):
        om = 1.0 / (r[i] * math.sqrt(r[i]) + a)  # Omega [1/M1]
        e1, e2, doppler, _ = envelope_node(t[i], om, m1_s, m2_over_d, sky)
        phase = complex(math.cos(2.0 * phi[i] + doppler), math.sin(2.0 * phi[i] + doppler))
        h1[i] = (e1 * phase).real
        h2[i] = (e2 * phase).real


@njit(cache=True)
def _envelope_power(t, r, a, m1_msun, m2_msun, d_gpc, theta_s, phi_s, theta_k, phi_k, out):
    """sum over channels of |H_alpha|^2 and f_gw [Hz] at each time (for the envelope SNR)."""
    m1_s = m1_msun * MTSUN_SI
    m2_over_d = m2_msun * MTSUN_SI / (d_gpc * GPC_S)
    sky = sky_frame(theta_s, phi_s, theta_k, phi_k)
    f = np.empty(t.size)
    for i in range(t.size):
        om = 1.0 / (r[i] * math.sqrt(r[i]) + a)
        e1, e2, _, f[i] = envelope_node(t[i], om, m1_s, m2_over_d, sky)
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

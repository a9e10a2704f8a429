r"""LISA noise power spectral densities, per channel of the long-wavelength response.

``physics.md`` section 7. The LISA Science Requirements Document (SciRD) analytic curve

    S_n(f) = (10/3) [S_I(f) / (2 pi f)^4 + S_II] (1 + (f / 25 mHz)^2),
    S_I = 5.76e-48 (1 + (0.4 mHz / f)^2) s^-4 Hz^-1,   S_II = 3.6e-41 Hz^-1,

its "reddened" variant, which multiplies the acceleration term by (1 + (f / 8 mHz)^4) and the
optical term by (1 + (2 mHz / f)^4), and an optional Galactic confusion foreground. Curves are
chosen by name in the config (``noise.curve``) and every product records which one it used.
"""

import numpy as np

from .constants import YRSID_SI

CURVES = ("scird", "scird_reddened")

# Galactic confusion: the fit of Karnesis et al. (2021, arXiv:2103.14598) for an SNR-7
# resolution threshold, as used with the SciRD curve (Babak et al. 2021, arXiv:2108.01167):
# S_c(f) = A f^{-7/3} exp(-(f/f1)^alpha) (1/2) (1 + tanh((fk - f)/f2)) with
# log10 f1 = a1 log10(T_obs/yr) + b1 and log10 fk = ak log10(T_obs/yr) + bk, so the knee fk
# moves to lower frequency as more binaries are resolved over a longer observation.
_GAL = dict(A=1.14e-44, alpha=1.8, f2=3.1e-4, a1=-0.25, b1=-2.7, ak=-0.27, bk=-2.47)


def psd_scird(f, reddened=False):
    """SciRD analytic PSD [1/Hz] at frequency f [Hz] (reddened variant if ``reddened``)."""
    s_acc = 5.76e-48 * (1.0 + (4e-4 / f) ** 2)
    s_oms = 3.6e-41
    if reddened:
        s_acc = s_acc * (1.0 + (f / 8e-3) ** 4)
        s_oms = s_oms * (1.0 + (2e-3 / f) ** 4)
    return 10.0 / 3.0 * (s_acc / (2.0 * np.pi * f) ** 4 + s_oms) * (1.0 + (f / 25e-3) ** 2)


def galactic_confusion(f, t_obs_s):
    """Galactic white-dwarf confusion PSD [1/Hz] after an observation of t_obs_s seconds."""
    t_yr = t_obs_s / YRSID_SI
    f1 = 10 ** (_GAL["a1"] * np.log10(t_yr) + _GAL["b1"])
    fk = 10 ** (_GAL["ak"] * np.log10(t_yr) + _GAL["bk"])
    f = np.asarray(f, float)
    return (_GAL["A"] * f ** (-7.0 / 3.0) * np.exp(-((f / f1) ** _GAL["alpha"]))
            * 0.5 * (1.0 + np.tanh((fk - f) / _GAL["f2"])))


def psd(f, curve="scird", confusion=False, t_obs_s=None):
    """Per-channel noise PSD [1/Hz] at f [Hz] of the named curve, optionally with confusion."""
    if curve not in CURVES:
        raise ValueError(f"noise.curve {curve!r}: allowed {CURVES}")
    f = np.asarray(f, float)
    out = psd_scird(f, curve == "scird_reddened")
    if confusion:
        out = out + galactic_confusion(f, t_obs_s)
    return out

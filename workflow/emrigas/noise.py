r"""LISA noise power spectral densities, per channel of the long-wavelength response.

``docs/physics.md`` section 7. The LISA Science Requirements Document (SciRD) analytic curve

    S_n(f) = (10/3) [S_I(f) / (2 pi f)^4 + S_II] (1 + (f / 25 mHz)^2),
    S_I = 5.76e-48 (1 + (0.4 mHz / f)^2) s^-4 Hz^-1,   S_II = 3.6e-41 Hz^-1,

its "reddened" variant, which multiplies the acceleration term by (1 + (f / 8 mHz)^4) and the
optical term by (1 + (2 mHz / f)^4), and an optional Galactic confusion foreground. Curves are
chosen by name in the config (``noise.curve``) and every product records which one it used.
"""

from dataclasses import dataclass

import numpy as np
from numba import njit

from .constants import YRSID_SI

CURVES = ("scird", "scird_reddened")

# Galactic confusion: the fit of Karnesis et al. (2021, arXiv:2103.14598) for an SNR-7
# resolution threshold, as used with the SciRD curve (Babak et al. 2021, arXiv:2108.01167):
# S_c(f) = A f^{-7/3} exp(-(f/f1)^alpha) (1/2) (1 + tanh((fk - f)/f2)) with
# log10 f1 = a1 log10(T_obs/yr) + b1 and log10 fk = ak log10(T_obs/yr) + bk, so the knee fk
# moves to lower frequency as more binaries are resolved over a longer observation.
_GAL_AMP, _GAL_ALPHA, _GAL_F2 = 1.14e-44, 1.8, 3.1e-4
_GAL_A1, _GAL_B1, _GAL_AK, _GAL_BK = -0.25, -2.7, -0.27, -2.47


@njit(cache=True, error_model="numpy")
def psd_scird(f, reddened=False):
    """SciRD analytic PSD [1/Hz] at frequency f [Hz] (reddened variant if ``reddened``)."""
    red = 1.0 if reddened else 0.0  # one expression for scalars and arrays alike
    u = 1.0 / f  # one division: this runs twice per node of the fast ln L
    s_acc = 5.76e-48 * (1.0 + (4e-4 * u) ** 2) * (1.0 + red * (125.0 * f) ** 4)
    s_oms = 3.6e-41 * (1.0 + red * (2e-3 * u) ** 4)
    return 10.0 / 3.0 * (s_acc * (u / (2.0 * np.pi)) ** 4 + s_oms) * (1.0 + (40.0 * f) ** 2)


@njit(cache=True, error_model="numpy")
def galactic_confusion(f, t_obs_yr):
    """Galactic white-dwarf confusion PSD [1/Hz] after an observation of t_obs_yr years."""
    f1 = 10.0 ** (_GAL_A1 * np.log10(t_obs_yr) + _GAL_B1)
    fk = 10.0 ** (_GAL_AK * np.log10(t_obs_yr) + _GAL_BK)
    return (_GAL_AMP * f ** (-7.0 / 3.0) * np.exp(-((f / f1) ** _GAL_ALPHA))
            * 0.5 * (1.0 + np.tanh((fk - f) / _GAL_F2)))


@njit(cache=True, error_model="numpy")
def psd_value(f, curve_id, t_obs_yr):
    """Per-channel PSD [1/Hz] at one frequency; ``curve_id`` from ``curve_code``."""
    out = psd_scird(f, curve_id % 2 == 1)
    if curve_id >= 2:
        out += galactic_confusion(f, t_obs_yr)
    return out


@njit(cache=True)
def _psd_array(f, curve_id, t_obs_yr):
    out = np.empty(f.size)
    for i in range(f.size):
        out[i] = psd_value(f[i], curve_id, t_obs_yr)
    return out


def curve_code(curve="scird", confusion=False):
    """Integer code of a (curve, confusion) choice for the numba kernels."""
    if curve not in CURVES:
        raise ValueError(f"noise.curve {curve!r}: allowed {CURVES}")
    return CURVES.index(curve) + 2 * bool(confusion)


def psd(f, curve="scird", confusion=False, t_obs_s=None):
    """Per-channel noise PSD [1/Hz] at f [Hz] of the named curve, optionally with confusion."""
    code = curve_code(curve, confusion)
    t_yr = 1.0 if t_obs_s is None else t_obs_s / YRSID_SI
    if confusion and t_obs_s is None:
        raise ValueError("the Galactic confusion needs t_obs_s")
    f = np.asarray(f, float)
    return _psd_array(f.ravel(), code, t_yr).reshape(f.shape)


@dataclass(frozen=True)
class NoiseModel:
    """A per-channel noise PSD choice: ``curve`` in ``CURVES``, with or without the Galactic
    confusion of an observation lasting ``t_obs_s``."""

    curve: str = "scird"
    confusion: bool = False
    t_obs_s: float = YRSID_SI

    def psd(self, f):
        return psd(f, self.curve, self.confusion, self.t_obs_s)

    @property
    def kernel_args(self):
        """(curve code, T_obs [yr]) for ``psd_value`` in numba kernels."""
        return curve_code(self.curve, self.confusion), self.t_obs_s / YRSID_SI

    @property
    def label(self):
        return self.curve + (f"+confusion(T_obs={self.t_obs_s / YRSID_SI:g} yr)"
                             if self.confusion else "")


def noise_from_config(wf_cfg, t_obs_s):
    """The NoiseModel of the ``waveform`` config section for an observation of t_obs_s."""
    return NoiseModel(wf_cfg.get("noise_curve", "scird"), bool(wf_cfg.get("confusion", False)),
                      float(t_obs_s))



def noise_spectrum(f, t_s, noise, seed):
    """A seeded stationary Gaussian noise realisation of one channel in the frequency domain:
    n~(f_k) = sqrt(T S(f_k) / 4) (x + i y) at the frequencies ``f`` [Hz] of a grid of spacing
    1/T (``t_s`` = T [s]), x, y standard normal, so that E|n~|^2 = T S / 2 (one-sided PSD) and
    each bin adds x^2 + y^2 to <n|n>. ``seed`` is ``numpy.random.SeedSequence`` entropy (an
    int or a tuple of ints)."""
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    sigma = np.sqrt(t_s * noise.psd(f) / 4.0)
    return sigma * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size))

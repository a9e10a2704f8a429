r"""Seeded surrogate torque series standing in for the unpublished hydrodynamic ones.

The torque series of Derdzinski et al. (2021) that the paper injects are not public
(``docs/physics.md`` section 5). This module draws **surrogate** series with the statistics the
paper reports, so that the workflow runs end to end and can ingest the real series through the
same table format (``torque_tables``) once someone supplies them. Every file it writes says
``source = surrogate``.

Model, for the torque normalised to the Type I value (Eq. 1) as a function of the simulation
radius rho = r / r_inner in [1, rho_max] on a uniform grid of ``n_samples`` points:

    ratio(rho) = mean * (1 + drift * (2 u - 1)) + oscillation(rho) + noise(rho),
    u = (rho - 1) / (rho_max - 1),

* ``mean``: the ratio averaged over the range (paper: 0.28, -0.22, -0.015 for cases 1-3); the
  linear drift term averages to zero over the range.
* ``drift``: fractional slow change of the mean across the range (the low-wavenumber bump of
  the paper's Fig. 2 for case 1).
* ``oscillation``: quasi-periodic, Gaussian noise band-passed around ``k_peak`` (cycles per unit
  rho) with a Gaussian amplitude spectrum of standard deviation ``peak_width * k_peak`` (the
  power spectrum's is smaller by sqrt 2), normalised to rms ``osc_rms`` (case 1's small oscillations with a spectral peak near M1 k_r ~ 1e3).
* ``noise``: Gaussian noise with a flat spectrum up to ``k_max`` (a Gaussian roll-off above it),
  normalised to rms ``noise_rms`` (the stochastic torques of cases 2 and 3).

Both random components are drawn with ``numpy.random.default_rng(seed)`` and are zero-mean over
the grid (their k = 0 Fourier bin is removed), so the series' mean equals ``mean`` exactly.
The same parameters and seed give the same array bit for bit.
"""

import numpy as np

SURROGATE_KEYS = ("mean", "drift", "osc_rms", "k_peak", "peak_width", "noise_rms", "k_max",
                  "rho_max", "n_samples", "seed")


def _shaped_noise(rng, n, d_rho, weight):
    """Zero-mean Gaussian noise with spectral amplitude ``weight(k)``, unit rms."""
    k = np.fft.rfftfreq(n, d=d_rho)
    spec = (rng.standard_normal(k.size) + 1j * rng.standard_normal(k.size)) * weight(k)
    spec[0] = 0.0
    series = np.fft.irfft(spec, n=n)
    rms = np.sqrt(np.mean(series**2))
    return series / rms if rms > 0 else series


def surrogate_ratio(params):
    """(rho, ratio) arrays of one surrogate series; ``params`` holds ``SURROGATE_KEYS``."""
    n = int(params["n_samples"])
    rho = np.linspace(1.0, float(params["rho_max"]), n)
    d_rho = rho[1] - rho[0]
    u = (rho - 1.0) / (rho[-1] - 1.0)
    rng = np.random.default_rng(int(params["seed"]))
    ratio = params["mean"] * (1.0 + params["drift"] * (2.0 * u - 1.0))
    if params["osc_rms"] > 0:
        kp, width = params["k_peak"], params["peak_width"] * params["k_peak"]
        ratio = ratio + params["osc_rms"] * _shaped_noise(
            rng, n, d_rho, lambda k: np.exp(-0.5 * ((k - kp) / width) ** 2))
    if params["noise_rms"] > 0:
        kmax = params["k_max"]
        ratio = ratio + params["noise_rms"] * _shaped_noise(
            rng, n, d_rho, lambda k: np.where(k <= kmax, 1.0, np.exp(-0.5 * ((k - kmax) / (0.1 * kmax)) ** 2)))
    return rho, ratio

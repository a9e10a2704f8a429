"""Noise realisations and the heterodyned noise term of the fast likelihood
(docs/physics.md section 11), against the exact FFT on the same noisy data."""

import numpy as np
import pytest

from emrigas.heterodyne import NoiseRealisation, noise_dataset, noise_terms, whitened_series
from emrigas.inner_products import channel_spectra, spectral_product, tukey
from emrigas.likelihood import case_likelihood
from emrigas.noise import NoiseModel, noise_spectrum

from test_likelihood import case2  # noqa: F401  (module fixture: case 2 with a power law)


def test_realisations_have_the_psd():
    """Averaged over 400 realisations, |n~|^2 / (T S / 2) is 1 in each of 8 frequency bands
    within 4 sigma, channels I and II are uncorrelated, and one long realisation has
    <n|n> / n_dof = 1 within 4 sqrt(2 / n_dof). Catches a wrong sqrt(T S / 4) (a factor of 2
    is 40 sigma), the PSD taken at the wrong frequency, or one seed shared by both channels."""
    noise = NoiseModel()
    t_s = 86400.0
    f = np.arange(1, 4001) / t_s + 1e-3
    spec = np.array([noise_spectrum(f, t_s, noise, (s, 0)) for s in range(400)])
    ratio = np.abs(spec) ** 2 / (0.5 * t_s * noise.psd(f))
    for band in np.array_split(np.arange(f.size), 8):
        mean = ratio[:, band].mean()
        assert abs(mean - 1.0) < 4.0 / np.sqrt(ratio[:, band].size), mean
    other = noise_spectrum(f, t_s, noise, (0, 1))
    corr = np.abs(np.vdot(spec[0], other)) / np.sqrt(np.vdot(spec[0], spec[0]).real
                                                       * np.vdot(other, other).real)
    assert corr < 4.0 / np.sqrt(f.size)
    real = NoiseRealisation(7, noise, 10.0, 0.0, 2**18)
    n = real.spectra()
    nn, _, n_dof = real.constants(n, (np.zeros(2**18), np.zeros(2**18)))
    assert abs(nn / n_dof - 1.0) < 4.0 * np.sqrt(2.0 / n_dof)


def test_whitened_noise_gives_the_exact_product_by_parseval():
    """2 dt sum_j u_j v_j with u the whitened noise and v the exactly whitened windowed signal
    equals the FFT product <n|h> to round-off: catches a missing dt or sqrt(S), a shifted
    frequency grid or the Nyquist bin counted twice."""
    import scipy.fft

    noise, dt, n_s, taper = NoiseModel(), 10.0, 50_000, 0.05
    t = np.arange(n_s) * dt
    h = 1e-21 * np.sin(2 * np.pi * (3e-3 * t + 2e-10 * t**2))
    real = NoiseRealisation(3, noise, dt, taper, n_s)
    spec = real.spectra()
    f, hs = channel_spectra((h, h), dt, taper)
    exact = spectral_product(f, spec, hs, noise.psd(f))
    u = [whitened_series(real.f, c, dt, real.n_fft, noise) for c in spec]
    full = scipy.fft.rfft(h * tukey(n_s, taper), real.n_fft)
    freq = np.fft.rfftfreq(real.n_fft, dt)
    keep = freq >= real.f[0]
    full[keep] /= np.sqrt(noise.psd(freq[keep]))
    full[~keep] = 0.0
    full[-1] = 0.0
    v = scipy.fft.irfft(full, real.n_fft)
    assert 2 * dt * sum(np.sum(c * v) for c in u) == pytest.approx(exact, rel=1e-9)


@pytest.fixture(scope="module")
def noisy_case2(case2):  # noqa: F811
    ds = noise_dataset(case2, 11, 32, 600.0, {})
    like = case_likelihood(case2.case, case2.inspiral, case2.d_l_gpc, case2.flux,
                           case2.traj_cfg, case2.wf_cfg, (-8.58e-5, 4.0), noisy=noise_terms(ds))
    return like, ds


def test_noise_summary_records_its_statistics(noisy_case2):
    """The file's <n|n> / n_dof lies within 4 of its own sigma of 1 and every band of its
    periodogram within 4 / sqrt(bins) of 1 (a realisation with the wrong PSD fails both)."""
    _, ds = noisy_case2
    assert abs(ds.attrs["nn_over_n_dof"] - 1.0) < 4.0 * ds.attrs["nn_over_n_dof_sigma"]
    tol = 4.0 / np.sqrt(ds["band_bins"].values)
    assert np.all(np.abs(ds["periodogram_ratio"].values - 1.0) < tol)


def test_heterodyned_noise_term_matches_the_fft(case2, noisy_case2):  # noqa: F811
    """At the injection and 8 points of its 3-sigma likelihood region (``contour_points``),
    the heterodyned <n|h> (32 bins) equals the exact FFT <n|h> within 0.02 (measured 0.005 to
    0.014 over seeds), within 0.0015 after the reference's constant correction, and the
    whole noisy fast ln L the exact noisy ln L within 0.1 (the issue's tolerance). <n|h>
    varies by 0.5 or more over these points (a noise term frozen at the reference fails);
    a missing or mis-signed correction fails, and so do a conjugated or mis-signed phase, a
    missing window-ramp term (0.3 with these 5-min ramps), bins uniform in time only (0.4) or
    a misplaced interpolation point."""
    from emrigas.fisher import contour_points, fisher_matrix
    from emrigas.parameters import physical_limits

    like, ds = noisy_case2
    exact = like.exact
    basis = fisher_matrix(case2, case2.theta_injection, list(range(12)),
                          physical_limits(case2.flux.spin_range)).white_basis
    points = [case2.theta_injection] + list(contour_points(case2.fast, case2.theta_injection,
                                                           basis, 8, 3.0, seed=5))
    spec = exact.noise_spectra
    terms = []
    for theta in points:
        f, hs = channel_spectra(exact.template(theta), exact.dt_s, exact.taper)
        nh_exact = spectral_product(f, spec, hs, like.noise.psd(f))
        nh_fast = like.fast.terms(theta)[3]
        assert nh_fast == pytest.approx(nh_exact, abs=0.02)
        assert like.fast(theta) == pytest.approx(exact(theta), abs=0.1)
        # the corrected whole ln L: within 4e-4 measured; the correction left out of the fast
        # ln L's constant (0.0036 here) or added with the wrong sign (0.0072) fails
        assert like.fast(theta) == pytest.approx(exact(theta), abs=0.0015)
        terms.append((nh_exact, nh_fast))
    terms = np.array(terms)
    assert np.ptp(terms[:, 0]) > 0.5
    # the constant c calibrated at the reference takes the common whitening error out:
    # 0.003-0.004 before, within 0.0006 after (a mis-signed c doubles it to 0.007)
    residual = terms[:, 0] - terms[:, 1] - ds.attrs["nh_correction"]
    assert np.max(np.abs(residual)) < 0.0015, residual

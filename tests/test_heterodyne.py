"""Noise realisations and the heterodyned noise term of the fast likelihood
(docs/physics.md section 11), against the exact FFT on the same noisy data."""

import numpy as np
import pytest

from emrigas.heterodyne import (NoiseRealisation, interpolation_variance, noise_dataset,
                                noise_terms, strain_weights, whitened_series)
from emrigas.inner_products import channel_spectra, spectral_product, tukey
from emrigas.likelihood import case_likelihood
from emrigas.noise import NoiseModel, noise_spectrum

from test_likelihood import WAVEFORM, _fisher, _setup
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


# the starting bins only (no posterior draws), as the coverage test uses them
HETERODYNE = {"n_bins": 32, "refine_to_s": 600.0, "order": 4, "direct_s": 60.0, "templates": 0,
              "template_scale": 1.0, "target_sd": 0.03, "max_points": 1000}


@pytest.fixture(scope="module")
def noisy_case2(case2):  # noqa: F811
    ds = noise_dataset(case2, 11, HETERODYNE, {})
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


def test_strain_weights_give_the_exact_product(case2):  # noqa: F811
    """2 sum_j q_j w_j h_j with q = irfft(n~ / S) equals the exact FFT <n|h> for the windowed
    injection (Parseval, to 1e-8): a stray 1/dt or sqrt(S), or a dropped window, fails."""
    from emrigas.injection import channels

    dt = case2.wf_cfg["dt_s"]
    _, h1, h2 = channels(case2.case, case2.inspiral, case2.d_l_gpc, dt)
    real = NoiseRealisation(4, case2.noise, dt, case2.taper, h1.size)
    spec = real.spectra()
    w = tukey(h1.size, case2.taper)
    q = [strain_weights(real.f, c, real.n_fft, case2.noise)[:h1.size] for c in spec]
    exact = real.product(spec, (h1, h2))
    assert 2.0 * np.sum(w * (q[0] * h1 + q[1] * h2)) == pytest.approx(exact, rel=1e-8)
    assert abs(exact) > 1.0  # a product of zero would pass any relative test


@pytest.fixture(scope="module")
def plunging(root, teukolsky):
    """The test config's short_powerlaw case (SNR 50, plunges after 1.8 days at 14.5 mHz)."""
    import yaml

    cfg = yaml.safe_load((root / "config/test.yaml").read_text())
    return _setup(cfg["cases"]["short_powerlaw"], teukolsky, cfg["trajectory"], -8.58e-5, 4.0,
                  50.0, WAVEFORM)


def test_plunging_templates_need_the_direct_samples(plunging):
    """About a plunging reference, templates of its 3-sigma region plunge at different times;
    the summary that takes the plunge sample by sample gives <n|h> at 8 such points within
    0.06 of the exact FFT after the reference's correction (measured 0.052; 0.036 at the points
    the fast ln L picked before its plunge window: the rest is the local whitening of this
    0.02-yr case's 30-s window ramps, which ``predicted_sd`` does not include), and its
    predicted interpolation error is small (0.009). Interpolating the plunge like the rest errs
    by 0.19 at one point: a direct window dropped or misplaced, or its strain coefficients
    taken as whitened ones, fail."""
    from emrigas.fisher import contour_points

    like = plunging
    exact = like.exact
    basis = _fisher(like).white_basis
    draw = [like.reference(t).data for t in contour_points(like.fast, like.theta_injection,
                                                            basis, 8, 3.0, seed=3)]
    points = contour_points(like.fast, like.theta_injection, basis, 8, 3.0, seed=4)
    het = {"n_bins": 8, "refine_to_s": 600.0, "order": 4, "direct_s": 60.0,
           "templates": 8, "template_scale": 1.0, "target_sd": 0.01, "max_points": 200}
    errors = {}
    for direct_s in (60.0, 0.0):
        ds = noise_dataset(like, 21, dict(het, direct_s=direct_s), {}, templates=draw)
        noisy = case_likelihood(like.case, like.inspiral, like.d_l_gpc, like.flux,
                                like.traj_cfg, like.wf_cfg, (-8.58e-5, 4.0),
                                noisy=noise_terms(ds))
        spec = noisy.exact.noise_spectra
        err = []
        for theta in points:
            f, hs = channel_spectra(exact.template(theta), exact.dt_s, exact.taper)
            err.append(noisy.fast.terms(theta)[3] + ds.attrs["nh_correction"]
                       - spectral_product(f, spec, hs, like.noise.psd(f)))
        errors[direct_s] = (np.array(err), ds)
    err, ds = errors[60.0]
    assert ds.attrs["direct_samples"] > 12
    assert np.max(np.abs(err)) < 0.06, err
    assert ds.attrs["predicted_sd"] < 0.01
    assert np.max(np.abs(errors[0.0][0])) > 0.12, errors[0.0][0]


def test_interpolation_variance_is_that_of_the_residual(case2):  # noqa: F811
    """Two templates whose heterodyne error is known: the reference with a phase ramp of one
    GW cycle per half bin looks like the reference itself at every node of order 2 (ends and
    middle), so the interpolant follows none of the ramp and the predicted variance is
    int |G|^2 |e^{i dPsi} - 1|^2 dt, here by the trapezoid rule on 2 million points (within
    1e-4; 0.86 of 2 <h|h>, as case 2's power rises within a cycle); a ramp of 0.1 rad over the
    observation is followed at order 4 on the 32 starting bins, to below 1e-6 <h|h>. A
    mis-scaled quadrature or a basis on the wrong nodes fails the first, a ratio taken to the
    wrong signal the second."""
    import copy

    from emrigas.heterodyne import _sky, _whitened

    from emrigas.heterodyne import bin_edges
    from emrigas.injection import OMEGA, PHI

    ref = case2.fast.data
    edges = np.linspace(0.0, ref.t_end_s, 9)
    out = []
    for order, psi_rate, bins in ((2, 4.0 * np.pi / edges[1], edges),
                                  (4, 0.1 / ref.t_end_s, bin_edges(ref, 32, 600.0))):
        ramp = copy.copy(ref)  # Psi = 2 Phi_phi + ...
        ramp.table = ref.table.copy()
        ramp.table[:, PHI] += 0.5 * psi_rate * ref.grid
        ramp.table[:, OMEGA] += 0.5 * psi_rate
        out.append(interpolation_variance(bins, order, ref, [ramp], case2.noise).sum())
    t = np.linspace(0.0, ref.t_end_s, 2_000_001)
    power = np.sum(np.abs(_whitened(t, ref.kernel_args, _sky(ref), *case2.noise.kernel_args,
                                    False)) ** 2, axis=0)
    dpsi = 4.0 * np.pi * t / edges[1]
    assert out[0] == pytest.approx(np.trapezoid(2.0 * power * (1.0 - np.cos(dpsi)), t), rel=1e-4)
    assert 0.5 * ref.dd < out[0] < 2.5 * ref.dd
    assert out[1] < 1e-6 * ref.dd, out[1] / ref.dd

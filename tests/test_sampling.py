"""The sampler against known answers: a correlated 12-dimensional Gaussian (evidence and
widths analytic), a Gaussian cut by its box (the edge test must widen it), a periodic
parameter whose peak sits on the wrap, and the equal-weight resampling."""

import numpy as np
import pytest
import xarray as xr
from scipy.special import i0e

from emrigas.parameters import INDEX, PARAMETERS, TWO_PI
from dataclasses import replace

from emrigas.io import write_netcdf
from emrigas.sampling import (Posterior, edge_fractions, equal_weight, face_lnl_drop,
                              face_maxima, final_box, initial_box, marginal_on_grid,
                              outside_limits, pilot_scales, posterior_dataset, run,
                              sample_with_edge_test, touching, weights_of, weighted_summary)

SETTINGS = {"nlive": 200, "bound": "multi", "sample": "rslice", "dlogz": 0.1}
EDGE = {"share": 0.01, "band": 0.02, "widen": 2.0, "max_rounds": 4}
LIMITS = {"cos_theta_S": (-1.0, 1.0), "cos_theta_K": (-1.0, 1.0), "D_L": (0.0, np.inf),
          "Phi0": (0.0, TWO_PI), "phi_S": (0.0, TWO_PI), "phi_K": (0.0, TWO_PI)}


class Gaussian:
    """ln L = -(x - mu)^T C^-1 (x - mu) / 2 over the 12 parameters (maximum 0)."""

    def __init__(self, mu, cov):
        self.mu, self.icov = np.asarray(mu), np.linalg.inv(cov)
        self.log_integral = 0.5 * (len(mu) * np.log(2 * np.pi) + np.linalg.slogdet(cov)[1])

    def __call__(self, theta):
        d = theta - self.mu
        return -0.5 * d @ self.icov @ d


class WrappedPeak:
    """A Gaussian in all parameters but phi_K, a von Mises peak at phi_K = 0 in that one."""

    def __init__(self, gauss, kappa):
        self.gauss, self.kappa = gauss, kappa

    def __call__(self, theta):
        k = INDEX["phi_K"]
        return self.gauss(np.delete(theta, k)) + self.kappa * (np.cos(theta[k]) - 1.0)


def _correlated(seed=4):
    """A 12-d covariance with correlations up to ~0.9 and widths spanning 1e-3 to 1."""
    rng = np.random.default_rng(seed)
    sd = 10.0 ** rng.uniform(-3, 0, 12)
    a = rng.standard_normal((12, 12))
    corr = a @ a.T + 3 * np.eye(12)
    d = 1 / np.sqrt(np.diag(corr))
    return np.outer(sd, sd) * corr * np.outer(d, d)


def _box(mu, cov, k=8.0, spec=None, limits=None):
    """A box over z in [-k, k] with theta = mu + B z, B B^T = cov over the parameters not
    given explicit bounds in ``spec``."""
    spec = dict({"default_width_sigma": k}, **(spec or {}))
    white = [i for i, p in enumerate(PARAMETERS) if p not in spec]
    sub = cov[np.ix_(white, white)]
    vals, vecs = np.linalg.eigh(sub)
    basis = np.zeros((len(PARAMETERS), len(white)))
    basis[white] = vecs * np.sqrt(vals)
    return initial_box(mu, basis, white, spec, limits or {})


@pytest.mark.slow
def test_correlated_gaussian_evidence_and_widths(tmp_path):
    """ln Z within 3 of its errors of ln int L - ln V, each posterior sd within 10% of the
    Gaussian's, every mean within 0.2 sd: a wrong prior volume, a wrong ln Z or a sampler
    that mis-shapes the posterior (wrong weights, bad slices) fails."""
    mu = np.linspace(0.5, 1.5, 12)
    cov = _correlated()
    like = Gaussian(mu, cov)
    box = _box(mu, cov)
    res, box, rounds = sample_with_edge_test(like, box, mu, SETTINGS, EDGE, {}, tmp_path,
                                             {"test": "gauss"}, seed=2)
    assert len(rounds) == 1  # +-8 sigma contains it
    expect = like.log_integral - box.log_volume
    assert abs(res["logz"][-1] - expect) < 3 * res["logzerr"][-1], (res["logz"][-1], expect)
    w = weights_of(res)
    theta = box.theta(res["samples"])  # the samples are whitened coordinates z
    mean = w @ theta
    sd = np.sqrt(w @ (theta - mean) ** 2)
    truth_sd = np.sqrt(np.diag(cov))
    assert np.all(np.abs(sd / truth_sd - 1) < 0.1), sd / truth_sd
    assert np.all(np.abs(mean - mu) < 0.2 * truth_sd)


def _cut_box():
    """An isotropic Gaussian (sd 0.1) in a +-6 sigma box whose z3 lower bound is at -1 sigma."""
    mu = np.full(12, 1.0)
    cov = np.diag(np.full(12, 0.01))
    box = _box(mu, cov, 6.0)
    lower = box.lower.copy()
    lower[3] = -1.0
    return mu, Gaussian(mu, cov), replace(box, lower=lower)


@pytest.mark.slow
def test_gaussian_cut_by_its_box_is_widened_until_contained(tmp_path):
    """The box starts 1 sigma below the peak of one coordinate: the edge test fires on that
    bound (only it), widens it 3x to -3 sigma, and the final round does not touch; that
    coordinate's sd is then the Gaussian's (a test that never fires, or widens the wrong side,
    fails). A factor of 3 rather than 2: at -2 sigma the mass in the band (1.05%) sits on
    the 1% share, so whether a third round runs would be decided by sampling noise."""
    mu, like, box = _cut_box()
    res, box, rounds = sample_with_edge_test(like, box, mu, SETTINGS, dict(EDGE, widen=3.0), {},
                                             tmp_path, {"test": "cut"}, seed=3)
    assert [t[:2] for t in rounds[0]["touched"]] == [("z3", "lower")]
    assert not rounds[-1]["touched"] and len(rounds) >= 2
    assert box.lower[3] <= -3.0 and box.upper[3] == 6.0
    w = weights_of(res)
    x = res["samples"][:, 3]
    assert np.sqrt(w @ (x - w @ x) ** 2) == pytest.approx(1.0, rel=0.1)


@pytest.mark.slow
def test_a_widened_box_dynesty_cannot_start_in_ends_the_edge_test(tmp_path, caplog):
    """The cut box of the previous test, where ``can_run`` says dynesty could not start in any
    box reaching below z3 = -2 (a thin support, as coverage injection 4's slice at n = 6 had
    after nine rounds, when dynesty raised): the edge test stops after the first round and
    returns it, flagged as touching, with a warning. Fails if the widened box is run anyway
    or the last round's result is not the one returned."""
    mu, like, box = _cut_box()
    res, last, rounds = sample_with_edge_test(like, box, mu, SETTINGS, dict(EDGE, widen=3.0),
                                              {}, tmp_path, {"test": "cannot"}, seed=3,
                                              can_run=lambda b: b.lower[3] > -2.0)
    assert len(rounds) == 1 and [t[:2] for t in rounds[0]["touched"]] == [("z3", "lower")]
    assert last.lower[3] == -1.0 and res["logz"][-1] == rounds[0]["logz"]
    assert any("too little of the support for dynesty to start" in r.getMessage()
               for r in caplog.records)


@pytest.mark.slow
def test_pilot_moves_the_cut_bound_before_the_first_round(tmp_path):
    """The same cut box with a pilot: the pilot (in the box widened 3x) finds the mass below
    the cut and moves only that bound out, so the first full round is contained (a pilot
    that moves the wrong bound, moves hard bounds, or whose box the first round ignores would
    need the edge test's extra rounds); the sd is the Gaussian's."""
    mu, like, box = _cut_box()
    edge = dict(EDGE, pilot_nlive=60, pilot_widen=3.0)
    res, box, rounds = sample_with_edge_test(like, box, mu, SETTINGS, edge, {}, tmp_path,
                                             {"test": "pilot"}, seed=3)
    assert rounds[0]["pilot"] and len(rounds) == 2 and not rounds[-1]["touched"]
    assert box.lower[3] <= -3.0
    assert np.allclose(np.delete(box.lower, 3), -6.0) and np.allclose(box.upper, 6.0)
    w = weights_of(res)
    x = res["samples"][:, 3]
    assert np.sqrt(w @ (x - w @ x) ** 2) == pytest.approx(1.0, rel=0.1)


@pytest.mark.slow
def test_pilot_rescales_a_box_whose_fisher_widths_are_wrong(tmp_path):
    """The box is built from a Fisher matrix that has one direction 6 times too narrow and
    another 3 times too wide (the pilot found 5.3 for case2's z11). With pilot_rescale the full
    round samples y_k = z_k / sd_k: every y has unit sd (within the pilot's sampling error),
    one full round suffices, and ln Z and every sd in theta are the analytic ones. Bugs caught:
    no rescaling (sd 6 in y, extra rounds), basis / sd instead of basis x sd (sd 36), pilot
    samples left in z when the bounds are set (the too-narrow direction's bounds move out to
    its z quantiles, +-28, where in y the pilot's mass ends at +-5 and the bounds stay at
    +-8), a prior volume that misses the scales (ln Z off by ln 2)."""
    mu = np.linspace(0.5, 1.5, 12)
    cov = _correlated()
    box = _box(mu, cov)
    wrong = box.basis.copy()
    wrong[:, 2] /= 6.0
    wrong[:, 7] *= 3.0
    box = replace(box, basis=wrong)
    like = Gaussian(mu, cov)
    edge = dict(EDGE, pilot_nlive=60, pilot_widen=3.0, pilot_rescale=True)
    res, box, rounds = sample_with_edge_test(like, box, mu, SETTINGS, edge, {}, tmp_path,
                                             {"test": "rescale"}, seed=5)
    assert rounds[0]["pilot"] and len(rounds) == 2 and not rounds[-1]["touched"]
    assert np.allclose(box.lower, -8.0) and np.allclose(box.upper, 8.0)
    w = weights_of(res)
    y = res["samples"]
    sd_y = np.sqrt(w @ (y - w @ y) ** 2)
    assert np.all(np.abs(sd_y - 1) < 0.25), sd_y
    expect = like.log_integral - box.log_volume
    assert abs(res["logz"][-1] - expect) < 3 * res["logzerr"][-1], (res["logz"][-1], expect)
    theta = box.theta(y)
    sd = np.sqrt(w @ (theta - w @ theta) ** 2)
    assert np.all(np.abs(sd / np.sqrt(np.diag(cov)) - 1) < 0.1)


def test_pilot_scales_decline_a_pilot_of_too_few_samples():
    """Weights on 40 of 2000 samples of 12 coordinates (ESS 40 < 5 x 12): no scales, the
    Fisher box is kept (an inverted guard rescales by the sd of a few points); with equal
    weights the scales are the samples' sd (1, 2, 3)."""
    rng = np.random.default_rng(0)
    z = rng.standard_normal((2000, 12)) * np.r_[1.0, 2.0, 3.0, np.ones(9)]
    w = np.zeros(2000)
    w[:40] = 1 / 40
    assert pilot_scales(z, w) is None
    assert np.allclose(pilot_scales(z, np.full(2000, 1 / 2000))[:3], [1, 2, 3], rtol=0.05)


@pytest.mark.slow
def test_periodic_peak_on_the_wrap(tmp_path):
    """phi_K has a von Mises likelihood peaked at 0 = 2 pi: with its full-circle box
    periodic, the samples on both sides of the wrap form one peak: circular mean 0, the
    right circular spread, and ln Z = ln(2 pi I0(k) e^-k) - ln(2 pi) (a non-periodic
    sampler loses half the mass at the seam, biasing both)."""
    kappa = 50.0
    mu = np.full(12, 0.5)
    mu[INDEX["phi_K"]] = 0.0
    cov = np.diag(np.full(12, 0.01))
    gauss = Gaussian(np.delete(mu, INDEX["phi_K"]), np.delete(np.delete(cov, 9, 0), 9, 1))
    like = WrappedPeak(gauss, kappa)
    box = _box(mu, cov, 8.0, {"phi_K": [0.0, TWO_PI]}, LIMITS)
    assert box.periodic == [11]  # the direct coordinates follow the 11 whitened ones
    res, box, rounds = sample_with_edge_test(like, box, mu, SETTINGS, EDGE, LIMITS, tmp_path,
                                             {"test": "wrap"}, seed=5)
    phi = res["samples"][:, 11]
    w = weights_of(res)
    c, s = w @ np.cos(phi), w @ np.sin(phi)
    assert abs(np.arctan2(s, c)) < 0.03
    # mean resultant length of a von Mises: I1(k) / I0(k) ~ 1 - 1/(2k)
    assert np.hypot(c, s) == pytest.approx(1 - 1 / (2 * kappa), abs=0.004)
    expect = gauss.log_integral + np.log(TWO_PI * i0e(kappa)) - box.log_volume
    assert abs(res["logz"][-1] - expect) < 3 * res["logzerr"][-1]
    assert not rounds[-1]["touched"]


def test_whitened_azimuth_is_held_to_one_period(tmp_path):
    """A broad von Mises peak in phi_K (kappa = 1) sampled in a whitened box of +-8 rad: the
    likelihood repeats every 2 pi, so without a limit the box holds 2.5 periods and ln Z
    counts the copies (+0.94). The box must cut phi_K to one period about the best fit
    (-inf just beyond pi, finite just inside) and ln int L must be one period's."""
    kappa = 1.0
    mu = np.full(12, 0.5)
    mu[INDEX["phi_K"]] = 0.0
    cov = np.diag(np.full(12, 0.01))
    cov[INDEX["phi_K"], INDEX["phi_K"]] = 1.0
    gauss = Gaussian(np.delete(mu, INDEX["phi_K"]), np.delete(np.delete(cov, 9, 0), 9, 1))
    like = WrappedPeak(gauss, kappa)
    box = _box(mu, cov, 8.0, {}, LIMITS)
    post = Posterior(like, box)
    k = int(np.argmax(np.abs(box.basis[INDEX["phi_K"]])))
    step = np.zeros(len(box.coordinates))
    for edge_rad, finite in ((np.pi - 1e-6, True), (np.pi + 1e-6, False)):
        step[k] = edge_rad / box.basis[INDEX["phi_K"], k]
        assert np.isfinite(post.loglike(step)) == finite
    res, box, rounds = sample_with_edge_test(like, box, mu, SETTINGS, EDGE, LIMITS, tmp_path,
                                             {"test": "one period"}, seed=3)
    expect = gauss.log_integral + np.log(TWO_PI * i0e(kappa))
    assert abs(res["logz"][-1] + box.log_volume - expect) < 3 * res["logzerr"][-1]


def test_edge_test_sees_a_heavy_tail_cut_by_the_box():
    """70% N(0, 1) + 30% N(0, 10^2) cut at +-8 (13% of its mass beyond the bounds) has only
    0.3% of the mass within 2% of the box width of each bound: the mass test (share 1%)
    misses it. Its density there is 3% of the peak, so peak_share = 2% must flag both bounds;
    a N(0, 1) in the same box must not be flagged (a density compared with the wrong bin, or
    with the mean instead of the peak, fails one of the two)."""
    rng = np.random.default_rng(11)
    n = len(PARAMETERS)
    box = _box(np.zeros(n), np.eye(n), 8.0)
    m = 400_000
    broad = rng.uniform(size=m) < 0.3
    x = np.zeros((m, len(box.coordinates)))
    x[:, 0] = np.where(broad, 10.0, 1.0) * rng.standard_normal(m)
    x = x[np.abs(x[:, 0]) < 8.0]
    w = np.full(x.shape[0], 1.0 / x.shape[0])
    fr = edge_fractions(x, w, box, 0.02)
    assert max(fr[0][0], fr[1][0]) < 0.01
    assert touching(box, fr, 0.01) == []
    assert [(c, side) for c, side, _ in touching(box, fr, 0.01, 0.02)] == [("z0", "lower"),
                                                                         ("z0", "upper")]
    x[:, 0] = np.clip(rng.standard_normal(x.shape[0]), -7.9, 7.9)
    assert touching(box, edge_fractions(x, w, box, 0.02), 0.01, 0.02) == []


class Banana:
    """In z = (theta - 1) / 0.1: a unit Gaussian in z2..z11 and a thin ridge z1 = z0^2 / 2
    (width 0.1 across it, sd 1.8 along z0). In a +-8 box the ridge leaves through the face
    z1 = 8 at z0 = +-4 (2.2 sd), where ln L = -(4 / 1.8)^2 / 2 = -2.47; the other faces lie
    far below the maximum: z1 = -8 at -3200, z0 = +-8 (the ridge at z1 = 32, outside the
    box) at -0.5 (8 / 1.8)^2 - 0.5 (24 / 0.1)^2."""

    SD0, THIN = 1.8, 0.1

    def __call__(self, theta):
        z = (theta - 1.0) / 0.1
        return -0.5 * ((z[0] / self.SD0) ** 2 + ((z[1] - 0.5 * z[0] ** 2) / self.THIN) ** 2
                       + z[2:] @ z[2:])


def _banana_box():
    return _box(np.ones(12), np.diag(np.full(12, 0.01)), 8.0)


def test_face_maxima_of_a_curved_ridge():
    """The highest ln L on each face, searched from the fit and from the best of the uniform
    draws nearest the face, put on it, against the analytic values (class Banana): a search
    that only reports its starts (none is on the ridge's exit), starts off the face, or mixes
    up a coordinate or a side fails; with a floor the search stops once above it, and ln L
    above the floor is returned."""
    box = _banana_box()
    post = Posterior(Banana(), box)
    rng = np.random.default_rng(3)
    x = rng.uniform(box.lower, box.upper, (5000, 12))
    logl = np.array([post.loglike(v) for v in x])
    faces = {(n, s): v for n, s, v in face_maxima(post, x, logl, np.inf, maxiter=200)}
    assert set(faces) == {(f"z{k}", s) for k in range(12) for s in ("lower", "upper")}
    assert faces[("z1", "upper")] == pytest.approx(-0.5 * (4 / 1.8) ** 2, abs=1e-3)
    assert faces[("z1", "lower")] == pytest.approx(-0.5 * 80**2, rel=1e-3)
    assert faces[("z0", "upper")] == pytest.approx(-0.5 * ((8 / 1.8) ** 2 + 240**2), rel=1e-3)
    assert faces[("z5", "lower")] == pytest.approx(-32.0, abs=1e-3)
    near = np.abs(x[:, 1] - 8.0) < 0.32
    assert logl[near].max() < faces[("z1", "upper")] - 50  # the search climbed
    stopped = dict(((n, s), v) for n, s, v in face_maxima(post, x, logl, -30.0))
    assert -30.0 < stopped[("z1", "upper")] and stopped[("z5", "lower")] < -30.0
    # a Gaussian holds 1e-3 beyond 3.0902 sigma, 1e-2 beyond 2.3263 (normal tables)
    assert face_lnl_drop(1e-3) == pytest.approx(3.0902**2 / 2, abs=1e-3)
    assert face_lnl_drop(1e-2) == pytest.approx(2.3263**2 / 2, abs=1e-3)


class Slab:
    """In z = (theta - 1) / 0.1: a unit Gaussian, plus a thin slab e^-3 lower at z1 = 5
    (width 0.3 across it, sd 6 along z0) that reaches the faces z0 = +-8 at ln L = -3 -
    (8 / 6)^2 / 2 = -3.89, while the Gaussian is 32 below its maximum there."""

    def __call__(self, theta):
        z = (theta - 1.0) / 0.1
        rest = z[2:] @ z[2:]
        return np.logaddexp(-0.5 * (z[0] ** 2 + z[1] ** 2 + rest),
                            -3.0 - 0.5 * ((z[1] - 5.0) / 0.3) ** 2 - 0.5 * (z[0] / 6.0) ** 2
                            - 0.5 * rest)


def test_face_maxima_start_where_the_nearest_samples_meet_the_face():
    """A slab that leaves the box through the faces z0 = +-8 (class Slab), sampled only up
    to |z0| = 7.5, as a nested sampler's few points on a thin ridge stop short of the face:
    no sample lies within the band of those faces, and the search from the fit, put on the
    face, ends at the Gaussian's -32. The slab's points are among the samples nearest the
    faces, and put on them they lie on the slab: from there the search reaches -3.89 (a
    search from the fit and the best sample within the band alone, the test before
    2026-12-21, ends 28 lower). The face z1 = 8, which the slab does not reach, stays at the
    Gaussian's -32."""
    box = _banana_box()
    post = Posterior(Slab(), box)
    rng = np.random.default_rng(5)
    z = rng.standard_normal((3000, 12))
    slab = rng.standard_normal((60, 12))
    slab[:, 0] = rng.choice([-1.0, 1.0], 60) * rng.uniform(5.0, 7.5, 60)
    slab[:, 1] = 5.0 + 0.3 * slab[:, 1]
    x = np.clip(np.vstack([z, slab]), -7.9, 7.9)
    logl = np.array([post.loglike(v) for v in x])
    assert not np.any(np.abs(np.abs(x[:, 0]) - 8.0) < 0.32)
    faces = {(n, s): v for n, s, v in face_maxima(post, x, logl, np.inf, maxiter=200)}
    expected = -3.0 - 0.5 * (8.0 / 6.0) ** 2
    assert faces[("z0", "upper")] == pytest.approx(expected, abs=1e-3)
    assert faces[("z0", "lower")] == pytest.approx(expected, abs=1e-3)
    assert faces[("z1", "upper")] == pytest.approx(-32.0, abs=1e-3)


@pytest.mark.slow
def test_face_test_widens_a_face_that_ln_l_reaches(tmp_path):
    """A Gaussian 3 times wider in z1 than the box's unit: at the +-8 faces ln L is only
    (8 / 3)^2 / 2 = 3.56 below its maximum, above the level beyond which a Gaussian holds
    1e-3 of its mass (4.77 below), while each band holds 0.1% of the mass, so the mass test
    (share 1%; the density test is left out here, as it would see this Gaussian) passes the
    box. The face test must flag both z1 faces and no other (the rest are 32 below), the box
    must widen to +-24 in z1 only, and the second round's faces are clean, with z1's sd the
    Gaussian's: a face test that never fires, fires on the unit faces, or is skipped after
    the mass test passes fails. (A ridge that curves out of the box is what the face test is
    for, but dynesty's own error on a thin curved ridge in 12 dimensions is larger than what
    this test would measure: test_face_maxima_of_a_curved_ridge tests the search there
    without the sampler.)"""
    mu = np.ones(12)
    cov = np.diag(np.full(12, 0.01))
    box = _box(mu, cov)
    cov[1, 1] = 0.3**2
    edge = dict(EDGE, widen=3.0, face_tail=1e-3)
    res, box, rounds = sample_with_edge_test(Gaussian(mu, cov), box, mu, SETTINGS, edge, {},
                                             tmp_path, {"test": "face"}, seed=4)
    first = rounds[0]
    assert max(first["fractions"][0][1], first["fractions"][1][1]) < 0.01
    drop = face_lnl_drop(1e-3)
    assert sorted(f[:2] for f in first["faces"] if f[2] < drop) == [("z1", "lower"),
                                                                    ("z1", "upper")]
    assert sorted(t[:2] for t in first["touched"]) == [("z1", "lower"), ("z1", "upper")]
    assert len(rounds) == 2 and not rounds[1]["touched"]
    assert np.allclose(box.lower, np.r_[-8.0, -24.0, np.full(10, -8.0)])
    assert np.allclose(box.upper, -box.lower)
    assert min(f[2] for f in rounds[1]["faces"]) > drop
    w = weights_of(res)
    z1 = res["samples"][:, 1]
    assert np.sqrt(w @ (z1 - w @ z1) ** 2) == pytest.approx(3.0, rel=0.1)


def test_equal_weight_samples_match_the_weighted_ones(tmp_path):
    """Mean, sd and quantiles of the equal-weight resample agree with the weighted raw
    samples (a resampling with the wrong weights, e.g. unnormalised logwt or the last
    logz, shifts them), and the summary's quantiles are the weighted ones."""
    mu = np.linspace(0.2, 2.0, 12)
    cov = np.diag(np.linspace(0.01, 0.1, 12) ** 2)
    like = Gaussian(mu, cov)
    box = _box(mu, cov, 5.0)
    res, _ = run(Posterior(like, box), dict(SETTINGS, nlive=100, dlogz=0.5),
                 str(tmp_path / "ck.pkl"), seed=1)
    w = weights_of(res)
    theta = box.theta(res["samples"])
    eq = equal_weight(theta, w, seed=1)
    mean_w = w @ theta
    sd_w = np.sqrt(w @ (theta - mean_w) ** 2)
    n_eff = 1.0 / np.sum(w**2)
    assert np.all(np.abs(eq.mean(axis=0) - mean_w) < 4 * sd_w / np.sqrt(n_eff))
    assert np.allclose(eq.std(axis=0), sd_w, rtol=0.1)
    summ = weighted_summary(theta, w, PARAMETERS, mu)
    assert summ["r0"]["median"] == pytest.approx(mu[3], abs=0.2 * np.sqrt(cov[3, 3]))
    q = np.quantile(eq[:, 3], [0.05, 0.95])
    assert summ["r0"]["q05"] == pytest.approx(q[0], abs=0.15 * np.sqrt(cov[3, 3]))
    assert summ["r0"]["q95"] == pytest.approx(q[1], abs=0.15 * np.sqrt(cov[3, 3]))


def test_which_parameters_are_periodic():
    """Only azimuths sampled directly over the full circle are periodic; a full-circle box of
    a non-azimuth, or a partial box of an azimuth, is not (the sampler would otherwise wrap a
    mass or a spin around)."""
    n = len(PARAMETERS)
    spec = {"phi_S": [0.0, 7.0], "phi_K": [1.0, 2.0], "a": [0.0, TWO_PI]}
    box = _box(np.ones(n), np.eye(n) * 1e-4, 5.0, spec, LIMITS)
    coords = box.coordinates
    assert box.periodic == [coords.index("phi_S")]
    assert box.hard_lower[coords.index("phi_S")] and not box.hard_lower[coords.index("phi_K")]


def test_physical_limits_are_hard_and_never_widened():
    """A direct box clipped at cos theta = 1 marks that bound hard: mass piled there is
    physics, not a box to widen (the edge test must skip it, and report a soft bound)."""
    n = len(PARAMETERS)
    center = np.full(n, 0.5)
    center[INDEX["cos_theta_K"]] = 0.999
    box = _box(center, np.eye(n) * 1e-4, 5.0, {"cos_theta_K": [0.98, 1.5]}, LIMITS)
    k = box.coordinates.index("cos_theta_K")
    assert box.upper[k] == 1.0 and box.hard_upper[k] and not box.hard_lower[k]
    x = np.zeros((1000, len(box.coordinates)))
    x[:, k] = 1.0 - 1e-4 * np.arange(1000) / 1000  # all the mass at the physical bound
    x[:, 0] = box.lower[0] + 1e-6  # and at a soft one
    fr = edge_fractions(x, np.full(1000, 1e-3), box, 0.02)
    assert touching(box, fr, 0.01) == [("z0", "lower", pytest.approx(1.0))]


def test_box_maps_z_to_theta_and_truncates_at_limits():
    """theta = center + B z for the whitened coordinates and the direct ones as they are; a
    point beyond a physical limit (cos theta_S > 1) has ln L = -inf, and the volume is
    |det B| times the widths (a wrong Jacobian shifts every ln Z and Bayes factor)."""
    n = len(PARAMETERS)
    cov = np.diag(np.linspace(1, 2, n) ** 2) * 1e-6
    center = np.full(n, 0.5)
    center[INDEX["cos_theta_S"]] = 0.99999
    box = _box(center, cov, 4.0, {"phi_K": [1.0, 2.0]}, LIMITS)
    x = np.zeros(len(box.coordinates))
    x[-1] = 1.5
    assert np.allclose(box.theta(x)[0], np.where(np.arange(n) == INDEX["phi_K"], 1.5, center))
    post = Posterior(Gaussian(center, cov), box)
    col = int(np.argmax(np.abs(box.basis[INDEX["cos_theta_S"]])))
    x[col] = 3.0 * np.sign(box.basis[INDEX["cos_theta_S"], col])  # 3 sigma: beyond cos = 1
    assert box.theta(x)[0][INDEX["cos_theta_S"]] > 1.0
    assert post.loglike(x) == -np.inf
    x[col] *= -1.0
    assert np.isfinite(post.loglike(x))
    expect = np.sum(np.log(np.sqrt(np.diag(cov))[[i for i in range(n) if i != INDEX["phi_K"]]]))
    assert box.log_volume == pytest.approx(expect + (n - 1) * np.log(8.0) + np.log(1.0))


def test_missed_names_the_bounds_a_point_lies_beyond():
    """``Box.missed`` of a point 5 sigma out along one whitened direction and outside the
    direct phi_K range names exactly those two coordinates with their values and bounds, and
    of the centre nothing (the coverage log's reason why a slice box lacks the truth)."""
    n = len(PARAMETERS)
    cov = np.diag(np.linspace(1, 2, n) ** 2) * 1e-6
    center = np.full(n, 0.5)
    box = _box(center, cov, 4.0, {"phi_K": [1.0, 2.0]})
    assert box.missed(box.theta(np.r_[np.zeros(n - 1), 1.5])[0]) == {}
    x = np.zeros(n - 1)
    x[3] = 5.0
    theta = box.theta(np.r_[x, 2.5])[0]
    assert box.missed(theta) == {"z3": (pytest.approx(5.0), -4.0, 4.0),
                                 "phi_K": (2.5, 1.0, 2.0)}


def test_final_box_of_a_stored_posterior_is_its_last_round(tmp_path):
    """``final_box`` rebuilds the last round's box from a written posterior file (the n-profile
    check tests the ridge against it): a box with A and n fixed (as at a slice of fixed n),
    phi_K direct over its full circle, widened in z3 for round 2. A point 6 sigma out in z3
    is inside it but outside round 1's box; one 5 sigma out in z1 as well is missed in z1
    alone; phi_K is taken modulo 2 pi. Basis rows and columns swapped, free and fixed parameters mixed up,
    or round 1 read instead of the last would each fail here."""
    n = len(PARAMETERS)
    rng = np.random.default_rng(2)
    center = np.full(n, 0.5)
    center[[INDEX["A"], INDEX["n"]]] = 1e-5, 4.0
    white = [i for i in range(n) if PARAMETERS[i] not in ("phi_K", "A", "n")]
    basis = np.zeros((n, len(white)))
    basis[white] = np.linalg.qr(rng.standard_normal((len(white), len(white))))[0] * 1e-3
    spec = {"default_width_sigma": 4.0, "phi_K": [0.0, TWO_PI]}
    first = initial_box(center, basis, white, spec, {}, {INDEX["A"]: 1e-5, INDEX["n"]: 4.0})
    upper = first.upper.copy()
    upper[3] = 12.0
    last = replace(first, upper=upper)
    x = rng.uniform(-1, 1, (50, len(last.coordinates)))
    x[:, -1] = rng.uniform(0, TWO_PI, 50)
    res = {"samples": x, "logwt": np.zeros(50), "logl": np.zeros(50),
           "logz": np.array([np.log(50.0)]), "logzerr": np.array([0.1])}
    zeros = np.zeros(len(last.coordinates))
    rounds = [{"box": b, "fractions": (zeros, zeros), "touched": [], "faces": [], "logz": 0.0,
               "logzerr": 0.1, "n_likelihood_calls": 1, "wall_time_s": 1.0, "resumed": False,
               "stopped_by_maxcall": False} for b in (first, last)]
    ds = posterior_dataset(res, last, rounds, center, center, np.ones(n), SETTINGS, EDGE, {})
    write_netcdf(ds, tmp_path / "p.nc", allow_nonfinite=("round_face_lower", "round_face_upper"))
    with xr.open_dataset(tmp_path / "p.nc") as stored:
        box = final_box(stored)
    z = np.zeros(len(white))
    z[3] = 6.0
    out = last.theta(np.r_[z, 1.0])[0]
    assert box.contains(out) and not first.contains(out)
    z[1] = 5.0
    missed = box.missed(last.theta(np.r_[z, 1.0 + TWO_PI])[0])
    assert missed == {"z1": (pytest.approx(5.0), -4.0, 4.0)}
    assert box.contains(last.theta(np.r_[np.zeros(len(white)), 1.0])[0])
    np.testing.assert_array_equal(box.upper, last.upper)
    np.testing.assert_allclose(box.theta(x), last.theta(x), rtol=1e-15, atol=0)
    assert box.fixed == last.fixed and box.direct == last.direct


def test_limit_check_rejects_either_side_and_keeps_the_bounds():
    """The sampler's compiled limit test: a value below its lower or above its upper limit is
    outside, the limits themselves are inside (a strict or one-sided comparison would cut
    the prior, or pass the points the template cannot take)."""
    theta = np.array([0.5, -1.0, 2.0, 1.0])
    index = np.array([1, 3])
    lower, upper = np.array([-1.0, 0.0]), np.array([0.0, 1.0])
    assert not outside_limits(theta, index, lower, upper)  # both on a limit
    for k, value in ((1, -1.0 - 1e-12), (1, 0.1), (3, -1e-9), (3, 1.0 + 1e-12)):
        moved = theta.copy()
        moved[k] = value
        assert outside_limits(moved, index, lower, upper), (k, value)
    assert not outside_limits(theta, np.zeros(0, int), np.zeros(0), np.zeros(0))


def test_marginal_on_grid_of_analytic_densities():
    """The n-grid oracle's quadrature (benchmarks/n_marginal.py): for ln Z(x) = -x^2 / 2 the
    integral is sqrt(2 pi) and the 5/50/95% points -1.645, 0, 1.645; for Z = 2x on [0, 1]
    (exactly linear, so exact) the p-quantile is sqrt(p); equal errors e on a flat Z combine
    to e sqrt(sum w^2) / sum w. Trapezoid end weights counted twice, the other root of the
    quadratic, or errors added linearly fail it; an unsorted grid is refused."""
    x = np.linspace(-8.0, 8.0, 321)
    ln_int, _, q = marginal_on_grid(x, -0.5 * x**2 + 3.0, np.zeros_like(x))
    assert ln_int == pytest.approx(3.0 + 0.5 * np.log(2.0 * np.pi), abs=1e-4)
    assert q == pytest.approx([-1.6448536, 0.0, 1.6448536], abs=2e-3)
    probs = (0.05, 0.3, 0.5, 0.95)
    ln_int, _, q = marginal_on_grid([0.0, 0.5, 1.0], np.log([1e-300, 1.0, 2.0]), np.zeros(3),
                                    probs)
    assert ln_int == pytest.approx(0.0, abs=1e-12)
    assert q == pytest.approx(np.sqrt(probs), abs=1e-12)
    x = np.linspace(0.0, 10.0, 11)
    ln_int, err, q = marginal_on_grid(x, np.full(11, -2.0), np.full(11, 0.3))
    w = np.r_[0.5, np.ones(9), 0.5]
    assert ln_int == pytest.approx(-2.0 + np.log(10.0), abs=1e-12)
    assert err == pytest.approx(0.3 * np.sqrt(np.sum(w**2)) / 10.0, rel=1e-12)
    assert q == pytest.approx([0.5, 5.0, 9.5], abs=1e-12)
    with pytest.raises(ValueError, match="strictly increasing"):  # an unsorted grid
        marginal_on_grid([0.0, 2.0, 1.0], np.zeros(3), np.zeros(3))


def test_prior_without_fit_or_bounds_names_the_key():
    n = len(PARAMETERS)
    white = [i for i in range(n) if i != INDEX["A"]]
    with pytest.raises(ValueError, match="sampler.priors.A"):
        initial_box(np.zeros(n), np.zeros((n, n - 1)), white, {}, LIMITS)
    box = initial_box(np.zeros(n), np.zeros((n, n - 1)), white, {"A": [-1.0, 1.0]}, LIMITS)
    assert box.coordinates[-1] == "A" and (box.lower[-1], box.upper[-1]) == (-1.0, 1.0)


def test_a_job_identity_changes_with_its_code_params_and_input_contents(tmp_path):
    """The checkpoint digest of a job (``digest(job_identity(params, inputs))``) must change
    when an input file's bytes change, a list input included (a rule's package modules), or a
    param changes, and must not change when a file is rewritten with the same bytes (a resume
    after ``touch`` or a re-checkout). Fails if the identity hashes paths or mtimes instead of
    contents, skips list-valued inputs (a killed job would then resume another code's
    checkpoint), or drops the params."""
    import os

    from emrigas.sampling import digest, job_identity

    fit, module = tmp_path / "fit.nc", tmp_path / "rslice.py"
    fit.write_bytes(b"fit")
    module.write_text("def move():\n    return 1\n")
    inputs = {"fit": str(fit), "code": [str(module)]}
    params = {"sampler": {"nlive": 300}, "case": {"r0": 8.0}}
    ref = digest(job_identity(params, inputs, case="c1"))
    module.write_text("def move():\n    return 1\n")
    os.utime(module, (1, 1))
    assert digest(job_identity(params, inputs, case="c1")) == ref
    module.write_text("def move():\n    return 2\n")
    assert digest(job_identity(params, inputs, case="c1")) != ref
    module.write_text("def move():\n    return 1\n")
    fit.write_bytes(b"fit2")
    assert digest(job_identity(params, inputs, case="c1")) != ref
    fit.write_bytes(b"fit")
    assert digest(job_identity(dict(params, case={"r0": 8.2}), inputs, case="c1")) != ref
    assert digest(job_identity(params, inputs, case="c2")) != ref
    assert digest(job_identity(params, inputs, case="c1")) == ref

"""The coverage (P-P) test's statistics (emrigas.coverage), against analytic targets."""

import numpy as np
import pytest
from scipy.stats import chi2, multivariate_normal

from emrigas.coverage import truth_lnl_quantile, truth_quantiles


def _weighted_gaussian_draws(n_dim=12, n=200_000, wide=1.5, seed=3):
    """Importance-weighted draws of N(0, I): drawn from N(0, wide^2 I), weighted by the ratio,
    so that a statistic that ignores the weights (or does not normalise them) is off."""
    rng = np.random.default_rng(seed)
    z = rng.normal(scale=wide, size=(n, n_dim))
    logw = (multivariate_normal(np.zeros(n_dim)).logpdf(z)
            - multivariate_normal(np.zeros(n_dim), wide ** 2 * np.eye(n_dim)).logpdf(z))
    return z, np.exp(logw - logw.max()) * 7.0  # an arbitrary scale: weights need not sum to 1


def test_truth_lnl_quantile_of_a_gaussian_posterior_is_the_chi2_tail():
    """For the 12-d Gaussian posterior ln L = -chi^2 / 2, the posterior mass with ln L below a
    point's is the chi^2_12 survival function of the point's chi^2. Fails if the inequality is
    reversed (the mass above), if the weights are ignored or not normalised, or if ln L is
    compared with the wrong sign."""
    z, w = _weighted_gaussian_draws()
    logl = -0.5 * np.sum(z ** 2, axis=1)
    for c2 in (4.0, 11.3, 21.0):
        assert abs(truth_lnl_quantile(logl, w, -0.5 * c2) - chi2.sf(c2, 12)) < 0.01


def test_truth_quantiles_are_the_gaussian_cdf():
    """u_k of a point in each marginal of the weighted N(0, I) draws is Phi(theta_k). Fails if
    the weights are ignored (the wide proposal's cdf instead) or the comparison is reversed."""
    from scipy.stats import norm

    z, w = _weighted_gaussian_draws()
    truth = np.linspace(-2.0, 2.0, 12)
    assert np.allclose(truth_quantiles(z, w, truth), norm.cdf(truth), atol=0.01)


def test_prior_draws_below_best_measures_how_much_of_the_box_the_posterior_fills():
    """A unit Gaussian ln L in a box of +-w per coordinate: the deficit ln L(best) - ln L at
    uniform draws is sum z^2 / 2, so its mean is m w^2 / 6; -inf outside the domain is an
    infinite deficit (a sign slip or draws from the wrong box move the mean by orders of
    magnitude)."""
    from emrigas.coverage import prior_draws_below_best
    from emrigas.sampling import initial_box

    w = 3.0
    box = initial_box(np.zeros(12), np.eye(12), list(range(12)), {"default_width_sigma": w}, {})
    lnl = lambda t: -np.inf if t[0] > 2.9 else -0.5 * t @ t  # noqa: E731
    below = prior_draws_below_best(box, lnl, 0.0, np.random.default_rng(1), draws=20000)
    inside = np.isfinite(below)
    assert np.mean(~inside) == pytest.approx(0.1 / 6, abs=0.004)
    assert np.mean(below[inside]) == pytest.approx(12 * w * w / 6, rel=0.03)


def test_coverage_box_bounds_each_parameter_about_the_fit():
    """Each parameter within half_width x sigma of the fit, n over n_range, A over its
    explicit bounds; an azimuth whose fit lies below 0 keeps its interval (clipped at 0 it
    had a negative width and the draws fell outside it), one wider than the circle becomes
    the full circle, periodic (a point 2 pi away is inside, and ``wrapped`` takes it back);
    a NaN sigma is refused naming the parameter."""
    from emrigas.coverage import coverage_box
    from emrigas.parameters import INDEX, physical_limits

    limits = physical_limits((0.0, 0.99), {"A": [-1e-2, 1e-2], "n": [0.0, 10.0]})
    center = np.array([13.8, 6.9, 0.9, 15.5, 3.6, 1.4, -0.95, -0.4, 0.58, 1.84, -8e-5, 4.0])
    sigma = np.array([2e-3, 1e-3, 2e-4, 2e-2, 0.08, 0.12, 7e-3, 0.1, 0.02, 1.5, np.nan, 2.7])
    box = coverage_box(center, sigma, 5.0, [2.0, 8.0], limits, {"A": [-1e-3, 1e-3]})
    lo, hi = box.extent()
    for name in ("lnM1", "r0", "phi_S", "cos_theta_K"):
        i = INDEX[name]
        assert (lo[i], hi[i]) == pytest.approx((center[i] - 5 * sigma[i], center[i] + 5 * sigma[i]))
    assert (lo[INDEX["n"]], hi[INDEX["n"]]) == (2.0, 8.0)
    assert (lo[INDEX["A"]], hi[INDEX["A"]]) == (-1e-3, 1e-3)
    assert hi[INDEX["phi_K"]] - lo[INDEX["phi_K"]] == pytest.approx(2 * np.pi)
    draws = box.theta(box.lower + np.random.default_rng(0).uniform(size=(500, 12))
                      * (box.upper - box.lower))
    assert all(box.contains(t) for t in draws)
    shifted = draws[0].copy()
    shifted[INDEX["phi_K"]] += 2 * np.pi
    assert box.contains(shifted)
    assert box.wrapped(shifted)[INDEX["phi_K"]] == pytest.approx(draws[0][INDEX["phi_K"]])
    shifted[INDEX["phi_S"]] += 2 * np.pi  # not the full circle: outside
    assert not box.contains(shifted)
    with pytest.raises(ValueError, match="'A'"):
        coverage_box(center, sigma, 5.0, [2.0, 8.0], limits)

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

"""Sampling in slices of fixed n against a curved ridge whose every slice is known.

ln L(theta) = ln g(n) - sum_i (theta_i - m_i(n))^2 / (2 s_i(n)^2) over the eleven parameters
other than n, with m_i(n) moving 50 of its widths per unit of n along a sine (no linear box
follows it) and s_0(n) growing with n. Each slice's integral is then analytic,
I(n) = g(n) prod_i sqrt(2 pi) s_i(n), and so are the trapezoid rule's ln int L, n's CDF and
the mixture's CDF of theta_0."""

import numpy as np
import pytest
from scipy.stats import norm

from emrigas.parameters import INDEX, PARAMETERS
from emrigas.sampling import initial_box, marginal_on_grid, trapezoid_weights
from emrigas.slices import (SliceFit, SliceFitError, cdf_on_grid, combine, node_order,
                            sample_slices)

N = INDEX["n"]
OTHERS = [i for i in range(len(PARAMETERS)) if i != N]
SETTINGS = {"nlive": 100, "bound": "multi", "sample": "rslice", "walks": 11, "dlogz": 0.5}
EDGE = {"share": 0.01, "peak_share": 0.02, "band": 0.02, "widen": 2.0, "max_rounds": 3}
LIMITS = {"n": (0.0, 4.0)}


def centre(n):
    return 0.5 + 0.05 * np.sin(n + np.arange(len(OTHERS)))


def widths(n):
    s = np.full(len(OTHERS), 1e-3)
    s[0] *= 1.0 + n / 2.0
    return s


def ln_g(n):
    return -0.5 * (n - 1.5) ** 2


def lnl(theta):
    n = theta[N]
    return float(ln_g(n) - 0.5 * np.sum(((theta[OTHERS] - centre(n)) / widths(n)) ** 2))


def ln_i(n):
    return ln_g(n) + np.sum(np.log(np.sqrt(2 * np.pi) * widths(n)))


def exact_fit(n, starts):
    theta = np.zeros(len(PARAMETERS))
    theta[OTHERS], theta[N] = centre(n), n
    basis = np.zeros((len(PARAMETERS), len(OTHERS)))
    basis[OTHERS, np.arange(len(OTHERS))] = widths(n)
    return SliceFit(theta, ln_g(n), OTHERS, basis)


def test_slices_recover_the_analytic_ridge(tmp_path):
    """ln I at each node within 3 of its errors of the analytic one; ln int L, n's 5/50/95%
    and the CDF of theta_0 at its quartiles as the trapezoid rule gives them from the exact
    I(n_k), within the scatter the slices' errors cause. Fails if a slice's box volume is
    dropped (ln I off by sum ln s_i: ~ -76), if n is not held (the slices then sample a 12th
    direction), or if the mixture's weights are not I(n_k) times the trapezoid's (theta_0's
    CDF then moves by ~0.1)."""
    nodes = np.linspace(0.0, 4.0, 6)
    start = exact_fit(1.5, []).theta
    slices = sample_slices(lnl, exact_fit, nodes, start, {"default_width_sigma": 8.0}, LIMITS,
                           SETTINGS, EDGE, tmp_path, {"test": "ridge"}, seed=2)
    assert [s.status for s in slices] == ["sampled"] * nodes.size
    for s in slices:
        assert np.all(s.theta[:, N] == s.n)
        assert abs(s.ln_int_l - ln_i(s.n)) < 3 * s.error + 0.05
    exact = np.array([ln_i(n) for n in nodes])
    ln_total, err, quantiles, theta, w = combine(slices)
    want_total, _, want_q = marginal_on_grid(nodes, exact, np.zeros(nodes.size))
    assert abs(ln_total - want_total) < 3 * err + 0.05
    # n's quantiles within 3 sd of their scatter under the slices' own ln I errors
    rng = np.random.default_rng(0)
    errors = np.array([s.error for s in slices])
    scatter = np.std([marginal_on_grid(nodes, exact + errors * rng.standard_normal(nodes.size),
                                       errors)[2] for _ in range(300)], axis=0)
    assert np.all(np.abs(np.array(quantiles) - want_q) < 3 * scatter + 0.01)
    # theta_0's CDF: each slice's analytic conditional, weighted by its ln I x the trapezoid's
    share = trapezoid_weights(nodes) * np.exp([s.ln_int_l - ln_total for s in slices])
    for v in np.quantile(theta[:, 0], [0.25, 0.5, 0.75]):
        want = share @ norm.cdf([(v - centre(n)[0]) / widths(n)[0] for n in nodes])
        assert w @ (theta[:, 0] < v) == pytest.approx(want / share.sum(), abs=0.03)


def test_cdf_on_grid_of_a_linear_density_and_its_quantiles():
    """Z linear on [0, 2] (Z = x): the CDF is x^2 / 4, 0 below the grid, 1 above; and it
    inverts marginal_on_grid's quantiles (a CDF built from cell midpoints, or a wrong slope
    term, misses x^2 / 4 by up to 1/16)."""
    x = np.linspace(0.0, 2.0, 5)
    ln_z = np.log(np.maximum(x, 1e-300))
    for v in (0.3, 1.0, 1.7):
        assert cdf_on_grid(x, ln_z, v) == pytest.approx(v * v / 4, rel=1e-12)
    assert cdf_on_grid(x, ln_z, -1.0) == 0.0 and cdf_on_grid(x, ln_z, 3.0) == 1.0
    _, _, q = marginal_on_grid(x[1:], ln_z[1:], np.zeros(4), probs=(0.2, 0.7))
    assert [cdf_on_grid(x[1:], ln_z[1:], v) for v in q] == pytest.approx([0.2, 0.7], rel=1e-12)


def test_node_order_walks_out_from_the_start_and_a_failed_fit_is_left_out(tmp_path):
    """The nodes are visited outward from the start's n, so that each fit can start from its
    neighbour's; a node whose fit fails is reported and left out, and combine refuses fewer
    than two sampled slices."""
    assert node_order([0.0, 1.0, 2.0, 3.0, 4.0], 2.9) == [3, 4, 2, 1, 0]
    seen = []

    def failing(n, starts):
        seen.append((n, [label for label, _ in starts]))
        raise SliceFitError("no maximum")

    slices = sample_slices(lnl, failing, [1.0, 2.0], exact_fit(1.0, []).theta,
                           {"default_width_sigma": 8.0}, LIMITS, SETTINGS, EDGE, tmp_path,
                           {"test": "fail"})
    assert [s.status for s in slices] == ["fit failed", "fit failed"]
    assert seen[0] == (1.0, ["the start moved to this n"])
    with pytest.raises(ValueError, match="fewer than 2"):
        combine(slices)


def test_a_slice_outside_the_support_counts_as_zero(tmp_path):
    """With the support a small box about n = 1.5's ridge, the node at n = 4 (its ridge 87
    widths away, the support 30 wide) has I = 0 and no samples; the node at 1.5 is sampled
    inside the support only."""
    fit = exact_fit(1.5, [])
    white = OTHERS + [N]
    basis = np.zeros((len(PARAMETERS), len(white)))
    basis[:, :len(OTHERS)] = 3.0 * fit.basis
    basis[N, -1] = 0.3
    support = initial_box(fit.theta, basis, white, {"default_width_sigma": 10.0}, {})
    slices = sample_slices(lnl, exact_fit, [1.5, 4.0], fit.theta,
                           {"default_width_sigma": 8.0}, LIMITS, SETTINGS, EDGE, tmp_path,
                           {"test": "support"}, support=support)
    assert [s.status for s in slices] == ["sampled", "outside the support"]
    assert slices[1].ln_int_l == -np.inf and slices[1].theta is None
    assert all(support.contains(t) for t in slices[0].theta)

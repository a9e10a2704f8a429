"""Sampling in slices of fixed n against a curved ridge whose every slice is known.

ln L(theta) = ln g(n) - sum_i (theta_i - m_i(n))^2 / (2 s_i(n)^2) over the eleven parameters
other than n, with m_i(n) moving 50 of its widths per unit of n along a sine (no linear box
follows it) and s_0(n) growing with n. Each slice's integral is then analytic,
I(n) = g(n) prod_i sqrt(2 pi) s_i(n), and so are the trapezoid rule's ln int L, n's CDF and
the mixture's CDF of theta_0."""

import logging
import re
from dataclasses import replace

import numpy as np
import pytest
from scipy.stats import norm

from emrigas.parameters import INDEX, PARAMETERS
from emrigas.sampling import initial_box, marginal_on_grid, trapezoid_weights
from emrigas.slices import (CENTRE_DROP, GRID, Slice, SliceFit, SliceFitError, can_start,
                            cdf_on_grid, cell_spread, cells_in_doubt, combine, node_order,
                            sample_slices, start_need)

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


def test_a_slice_fit_off_the_ridge_is_made_again_with_the_windows(monkeypatch, caplog):
    """``case_fit_at`` with a ``refit_drop``: fits without the phase alignment's windows, again
    with them (the better kept) where that fit lies more than refit_drop below the fit made
    nearest in n or failed, and not otherwise. A fake ``fit_model`` whose fit without windows
    sticks 9000 below the ridge at n = 6 (as coverage injection 4's did) and fails at n = 7.
    Fails if the stuck fit is kept, if every fit is made twice (no saving), if the worse of
    the two is kept, if a failed fit is not retried, or if the log does not name exactly the
    refitted nodes and which fit was kept (the job log is the only trace of a refit)."""
    import logging

    import emrigas.fisher as fisher_module
    from emrigas.fisher import FisherError
    from emrigas.slices import case_fit_at

    calls = []

    class Fake:
        def __init__(self, n, lnl):
            self.theta = np.full(len(PARAMETERS), n)
            self.lnl, self.free, self.trace = lnl, OTHERS, []
            self.fisher = type("F", (), {"white_basis": np.eye(len(OTHERS))})
            self.widths = np.ones((len(OTHERS), 2))

    def fit_model(like, model, starts, exclude, limits, windows=True):
        n = starts[0][1][N]
        calls.append((n, windows))
        if n == 7 and not windows:
            raise FisherError("no positive curvature")
        ridge = -10.0 - 150.0 * abs(n - 5)  # the profile ln L: 150 per unit of n
        return Fake(n, ridge - (9000.0 if n == 6 and not windows else 0.0))

    monkeypatch.setattr(fisher_module, "fit_model", fit_model)
    log = logging.getLogger("refit-test")
    fit_at = case_fit_at(None, [], {}, 1e-3, refit_drop=1000.0, log=log)
    got = {}
    with caplog.at_level(logging.INFO, logger="refit-test"):
        for n in (5.0, 4.0, 6.0, 7.0):
            start = np.zeros(len(PARAMETERS))
            start[N] = n
            got[n] = fit_at(n, [("start", start)]).lnl
    assert calls == [(5.0, False), (4.0, False), (6.0, False), (6.0, True), (7.0, False),
                     (7.0, True)]
    assert got == {5.0: -10.0, 4.0: -160.0, 6.0: -160.0, 7.0: -310.0}
    refits = [r.getMessage() for r in caplog.records if r.name == "refit-test"]
    assert len(refits) == 2, refits
    assert refits[0].startswith("fit at n = 6 ") and "ln L -9160.000" in refits[0]
    assert "made again with them: ln L -160.000; kept: second" in refits[0]
    assert refits[1].startswith("fit at n = 7 ") and "failed (no positive curvature)" in refits[1]
    assert refits[1].endswith("kept: second")


def test_slices_recover_the_analytic_ridge(tmp_path):
    """ln I at each node within 3 of its errors of the analytic one; ln int L, n's 5/50/95%
    and the CDF of theta_0 at its quartiles as the trapezoid rule gives them from the exact
    I(n_k), within the scatter the slices' errors cause. Fails if a slice's box volume is
    dropped (ln I off by sum ln s_i: ~ -76), if n is not held (the slices then sample a 12th
    direction), or if the mixture's weights are not I(n_k) times the trapezoid's (theta_0's
    CDF then moves by ~0.1). Each node's record of whether its box (+-8 widths about the
    ridge, never widened here) holds the start moved to its n is that condition computed
    from the ridge: it fails if the box is tested against the node's fit instead."""
    nodes = np.linspace(0.0, 4.0, 6)
    start = exact_fit(1.5, []).theta
    # 300 live points: at 100 each node's ln I came out 0.7-1.2 high (2-3 of its errors), the
    # low-nlive bias of the coverage notes, and the total 0.94 high (4.5 errors)
    slices = sample_slices(lnl, exact_fit, nodes, start, {"default_width_sigma": 8.0}, LIMITS,
                           dict(SETTINGS, nlive=300), EDGE, tmp_path, {"test": "ridge"}, seed=2)
    assert [s.status for s in slices] == ["sampled"] * nodes.size
    holds = [int(np.all(np.abs(start[OTHERS] - centre(n)) <= 8.0 * widths(n))) for n in nodes]
    assert 0 in holds and 1 in holds and [s.holds_start for s in slices] == holds
    for s in slices:
        assert np.all(s.theta[:, N] == s.n)
        assert abs(s.ln_int_l - ln_i(s.n)) < 3 * s.error + 0.05
    exact = np.array([ln_i(n) for n in nodes])
    mix = combine(slices)
    ln_total, err, quantiles, theta, w = (mix.ln_int_l, mix.error, mix.n_quantiles, mix.theta,
                                          mix.weights)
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


def test_samples_moved_along_the_ridge_have_the_continuous_marginals():
    """Exact draws of each node's conditional at 6 nodes over [0, 4], moved along the ridge:
    their n marginal is the trapezoid rule's continuous one (``cdf_on_grid``) and theta_0's
    CDF is within 0.02 of int p(n) Phi((v - m_0(n)) / s_0(n)) dn (p linear between the
    nodes) at every v, where the unmoved mixture, a staircase of node masses, is 0.16 off.
    Fails if the hat function is not the trapezoid rule's (n's CDF), if the samples are not
    moved by the fits' change or are moved by it with the wrong sign (theta_0)."""
    nodes = np.linspace(0.0, 4.0, 6)
    rng = np.random.default_rng(1)
    slices = []
    for n in nodes:
        theta = np.zeros((4000, len(PARAMETERS)))
        theta[:, OTHERS] = centre(n) + widths(n) * rng.standard_normal((4000, len(OTHERS)))
        theta[:, N] = n
        slices.append(Slice(n, "sampled", ln_int_l=ln_i(n), theta=theta,
                            weights=np.full(4000, 1 / 4000), logl=np.zeros(4000),
                            theta_fit=exact_fit(n, []).theta))
    moved, plain = combine(slices, rng=np.random.default_rng(2)), combine(slices)
    ln_nodes = [ln_i(n) for n in nodes]
    for v in np.linspace(0.1, 3.9, 20):
        assert moved.weights @ (moved.theta[:, N] < v) == pytest.approx(
            cdf_on_grid(nodes, ln_nodes, v), abs=0.01)
    fine = np.linspace(0.0, 4.0, 4001)
    p_n = np.interp(fine, nodes, np.exp(ln_nodes))
    p_n /= np.trapezoid(p_n, fine)
    m0 = np.array([centre(n)[0] for n in fine])
    s0 = np.array([widths(n)[0] for n in fine])

    def off(mix):
        return max(abs(mix.weights @ (mix.theta[:, 0] < v)
                       - np.trapezoid(p_n * norm.cdf((v - m0) / s0), fine))
                   for v in np.linspace(0.44, 0.56, 120))
    assert off(moved) < 0.02
    assert off(plain) > 0.1  # the staircase this test must tell from a continuous marginal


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


def test_cell_spread_is_the_trapezoid_rule_s_error_on_an_exponential_fall():
    """On an I(n) exponential in each cell (ln I linear: the log-linear rule exact) the
    spread of each cell is |its trapezoid integral - its integral by quadrature| / the
    trapezoid rule's whole integral; a cell with I = 0 at one node is all in doubt, one with
    I = 0 at both none, and a flat I none. Fails if the log-linear integral divides by the
    wrong fall, or takes the lower node's I for the higher's, if the shares are not of the
    whole grid's mass, or if a node with I = 0 gives NaN."""
    from scipy.integrate import quad

    x = np.array([0.0, 0.5, 1.5, 1.75])
    ln_i = np.array([-3.0, 0.0, -9.0, -9.2])
    z = np.exp(ln_i)
    trap = 0.5 * np.diff(x) * (z[1:] + z[:-1])
    exact = [quad(lambda t: np.exp(np.interp(t, x, ln_i)), a, b)[0] for a, b in zip(x, x[1:])]
    assert cell_spread(x, ln_i) == pytest.approx(np.abs(trap - exact) / trap.sum(), rel=1e-9)
    assert cell_spread(x - 7.0, ln_i + 700.0) == pytest.approx(cell_spread(x, ln_i), rel=1e-9)
    edge = cell_spread([0.0, 1.0, 2.0, 3.0], [0.0, -0.5, -np.inf, -np.inf])
    assert edge[1] == pytest.approx(0.5 * np.exp(-0.5) / (0.5 * (1 + np.exp(-0.5)) + 0.5
                                                          * np.exp(-0.5)), rel=1e-12)
    assert edge[2] == 0.0 and np.all(np.isfinite(edge))
    assert np.all(cell_spread([0.0, 1.0, 3.0], [2.0, 2.0, 2.0]) == 0.0)


def test_cells_in_doubt_come_in_most_doubt_first_flagged_beside_a_touching_slice():
    """``cells_in_doubt`` on a grid of sampled slices, one still touching its box (its ln I
    1e4 below its neighbours', as coverage injection 4's at n = 4.49 was), and a node
    outside the support: the cells on either side of the touching slice are returned flagged
    as not measured (the fall across them rests on a lower bound), the steep cell between two
    contained slices as measured, in most doubt first; a cell within max_spread, and the cell
    at the support's edge (the edge bisections' business), are not returned. Fails if a
    touching slice's cells are flagged as measured, if the order is not by doubt, or if cells
    are not those of the grid in n order."""
    def node(n, ln_i, contained=True, status="sampled"):
        return Slice(n, status, ln_int_l=ln_i, contained=contained)

    outside = "outside the support"
    grid = [node(4.8, 0.0), node(4.2, -1.0), node(4.5, -1e4, contained=False),
            node(5.0, -0.3), node(6.0, -1.1e4), node(7.0, -np.inf, status=outside),
            node(3.9, -np.inf, status=outside), node(3.0, -0.9, status="fit failed")]
    grid.sort(key=lambda s: s.n)
    # trapezoid masses 0.055 (the edge cell), 0.055, 0.15, 0.174, 0.37 and 0 (of 0.805): the
    # log-linear rule gives the 5th cell ~0 (doubt 0.46), the 3rd and 2nd too (0.19, 0.069),
    # the 4th 0.173 (0.002)
    got = [(a.n, b.n, m, round(v, 2)) for v, a, b, m in cells_in_doubt(grid, 0.02)]
    assert got == [(5.0, 6.0, True, 0.46), (4.5, 4.8, False, 0.19), (4.2, 4.5, False, 0.07)]


def ln_g_steep(n):  # n's marginal a Gaussian of sd 0.12 about 1.5: I falls by 35 over a unit
    return -0.5 * ((n - 1.5) / 0.12) ** 2


def lnl_steep(theta):
    return lnl(theta) - ln_g(theta[N]) + ln_g_steep(theta[N])


def steep_fit(n, starts):
    return replace(exact_fit(n, starts), lnl=ln_g_steep(n))


def test_a_steep_fall_of_i_between_nodes_is_sampled_down_to_the_finest_spacing(tmp_path,
                                                                               caplog):
    """The ridge with an n marginal of sd 0.12 about 1.5 on nodes 0.5, 1.5, 2.5: the
    trapezoid rule's ramp from 1.5 to each neighbour puts ~0.4 of the mass more than 0.5
    away. With three bisections and max_spread 0.02, each cell next to the peak gets sampled
    nodes at its middle down to 1/8 and the cells whose I is ~0 at both nodes (ln I < -8)
    none; the CDF of n with I exact at the nodes is then within 0.04 of the Gaussian's (0.031
    measured: nodes ~1 sd apart at the peak), and each added node's ln I within 3 of its
    errors of the analytic one; the cells still above max_spread at the finest spacing (at
    the peak, where neither rule is exact) are named in a warning. Fails if cells are not
    bisected (CDF 0.3 off), bisected where no mass is in doubt, below the finest spacing, if
    a bisection's node is not merged into the grid, or if the cells left in doubt go
    unreported."""
    slices = sample_slices(lnl_steep, steep_fit, [0.5, 1.5, 2.5], steep_fit(1.5, []).theta,
                           {"default_width_sigma": 8.0}, LIMITS, SETTINGS, EDGE, tmp_path,
                           {"test": "steep"}, refine=3, max_spread=0.02)
    ns = np.array([s.n for s in slices])
    assert {s.status for s in slices} == {"sampled"}
    assert np.all(np.diff(ns) >= 1 / 8 - 1e-12)
    assert set(ns) >= {1.0, 1.25, 1.375, 1.625, 1.75, 2.0}
    assert not np.any((ns > 0.5) & (ns < 1.0)) and not np.any((ns > 2.0) & (ns < 2.5))
    for s in slices:
        assert abs(s.ln_int_l - (ln_i(s.n) - ln_g(s.n) + ln_g_steep(s.n))) < 3 * s.error + 0.05
    exact = [ln_i(n) - ln_g(n) + ln_g_steep(n) for n in ns]
    check = np.linspace(1.0, 2.0, 21)
    assert max(abs(cdf_on_grid(ns, exact, v) - norm.cdf(v, 1.5, 0.12)) for v in check) < 0.04
    coarse = [0.5, 1.5, 2.5]
    assert max(abs(cdf_on_grid(coarse, [exact[list(ns).index(n)] for n in coarse], v)
                   - norm.cdf(v, 1.5, 0.12)) for v in check) > 0.2
    spread = cell_spread(ns, [s.ln_int_l for s in slices])
    named = {f"[{a:.5g}, {b:.5g}]" for a, b, v in zip(ns, ns[1:], spread) if v > 0.02}
    left, = [r.getMessage() for r in caplog.records if r.levelname == "WARNING"]
    assert left.startswith("cells of n at the finest spacing (0.125)") and named
    assert set(re.findall(r"\[[^]]*\]", left)) == named


def test_a_steep_cell_beside_a_slice_still_touching_its_box_is_sampled_too(tmp_path, caplog):
    """The ridge of the steep test with the fit at n = 2.5 misjudging one width 20 times
    (its box +-0.4 sd there: ln I 1.17 low) and one edge-test run per slice, so that the slice at 2.5 ends
    touching its box with an ln I cut below the analytic one (a lower bound). The cell
    [1.5, 2.5] beside it holds ~0.4 of the n mass in doubt and gets sampled nodes at 2 and
    1.75, which are contained; the CDF of n then comes within 0.06 of the Gaussian's up to 2
    (coarse nodes: 0.2 off). Fails if a cell beside a touching slice is not refined (as
    before this test: nodes 0.5, 1.0, 1.25, 1.5 and 2.5 only)."""
    def fit(n, starts):
        made = steep_fit(n, starts)
        if n != 2.5:
            return made
        basis = made.basis.copy()
        basis[:, 1] *= 0.05
        return replace(made, basis=basis)

    with caplog.at_level(logging.INFO):
        slices = sample_slices(lnl_steep, fit, [0.5, 1.5, 2.5], steep_fit(1.5, []).theta,
                               {"default_width_sigma": 8.0}, LIMITS, SETTINGS,
                               dict(EDGE, max_rounds=1), tmp_path, {"test": "touching"},
                               refine=3, max_spread=0.02)
    by_n = {s.n: s for s in slices}
    assert not by_n[2.5].contained
    exact = {n: ln_i(n) - ln_g(n) + ln_g_steep(n) for n in by_n}
    assert exact[2.5] - by_n[2.5].ln_int_l > 0.0  # the cut box's ln I, a lower bound
    assert {2.0, 1.75} <= set(by_n) and by_n[2.0].contained and by_n[1.75].contained
    ns = sorted(by_n)
    check = np.linspace(1.5, 2.0, 11)
    assert max(abs(cdf_on_grid(ns, [exact[n] for n in ns], v) - norm.cdf(v, 1.5, 0.12))
               for v in check) < 0.06
    assert any("1.5 to 2.5" in r.getMessage() and "a node at n = 2" in r.getMessage()
               for r in caplog.records)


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
    with pytest.raises(ValueError, match="no n marginal"):
        combine(slices)


def ridge_support():
    """(the fit at n = 1.5, a support box +-30 widths about it in each of the eleven, n in
    1.5 +- 3)."""
    fit = exact_fit(1.5, [])
    white = OTHERS + [N]
    basis = np.zeros((len(PARAMETERS), len(white)))
    basis[:, :len(OTHERS)] = 3.0 * fit.basis
    basis[N, -1] = 0.3
    return fit, initial_box(fit.theta, basis, white, {"default_width_sigma": 10.0}, {})


def test_a_slice_outside_the_support_counts_as_zero(tmp_path):
    """With the support a small box about n = 1.5's ridge, the node at n = 4 (its ridge 87
    widths away, the support 30 wide) has I = 0 and no samples; the node at 1.5 is sampled
    inside the support only; with stop_outside = 1 the node at 4.2 beyond is not computed
    (no fit) and is left out of the grid."""
    fit, support = ridge_support()
    fits = []

    def counted_fit(n, starts):
        fits.append(n)
        return exact_fit(n, starts)

    slices = sample_slices(lnl, counted_fit, [1.5, 4.0, 4.2], fit.theta,
                           {"default_width_sigma": 8.0}, LIMITS, SETTINGS, EDGE, tmp_path,
                           {"test": "support"}, support=support, stop_outside=1)
    assert [s.status for s in slices] == ["sampled", "outside the support", "not computed"]
    assert fits == [1.5, 4.0]
    assert [s.n for s in slices if s.status in GRID] == [1.5, 4.0]
    assert slices[1].ln_int_l == -np.inf and slices[1].theta is None
    assert all(support.contains(t) for t in slices[0].theta)


def test_the_support_edge_is_located_by_bisection(tmp_path):
    """The support of the previous test, whose boundary the ridge crosses near n = 2: between
    n = 1.5 (sampled) and 4 (outside) five bisections add the last node whose fit is inside
    the support and the first outside it, 2.5 / 32 apart, and then the last node with I > 0
    and the first with I = 0, at most as far apart (every sampled ln I within 3 of its error of
    the analytic I(n) of L truncated to the support). With I exact at the
    grid's nodes the trapezoid rule's CDF of n is then within 0.05 of the truncated I(n)'s
    continuous one on [1.5, 4], where the two nodes alone (a ramp from n = 1.5 to 4) are more
    than 0.2 off. Fails if the bisection keeps
    the wrong half, or if the new nodes are not merged into the grid in order."""
    fit, support = ridge_support()

    def ln_i_support(n):  # each coordinate's Gaussian mass inside the support's +-30 widths
        lo, hi = centre(1.5) - 30 * widths(1.5), centre(1.5) + 30 * widths(1.5)
        mass = norm.cdf((hi - centre(n)) / widths(n)) - norm.cdf((lo - centre(n)) / widths(n))
        return ln_i(n) + np.sum(np.log(np.maximum(mass, 1e-300)))

    slices = sample_slices(lnl, exact_fit, [1.5, 4.0], fit.theta, {"default_width_sigma": 8.0},
                           LIMITS, SETTINGS, EDGE, tmp_path, {"test": "edge"}, support=support,
                           refine=5)
    ns, status = [s.n for s in slices], [s.status for s in slices]
    fit_in = [support.contains(s.theta_fit) for s in slices]
    k, j = fit_in.index(False), status.index("outside the support")
    assert all(fit_in[:k]) and not any(fit_in[k:]) and ns[k] - ns[k - 1] == pytest.approx(2.5 / 32)
    assert set(status[:j]) == {"sampled"} and set(status[j:]) == {"outside the support"}
    assert ns[j] - ns[j - 1] <= 2.5 / 32
    for s in slices[:j]:
        assert abs(s.ln_int_l - ln_i_support(s.n)) < 3 * s.error + 0.05
    fine = np.linspace(1.5, 4.0, 5001)
    density = np.exp([ln_i_support(n) for n in fine])
    cdf = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(fine) * (density[1:] + density[:-1]))])
    cdf /= cdf[-1]
    nodes = [s.n for s in slices]
    exact = [ln_i_support(n) if s.status == "sampled" else -np.inf for n, s in zip(nodes, slices)]
    check = np.linspace(1.6, 3.9, 24)
    want = np.interp(check, fine, cdf)
    refined = [cdf_on_grid(nodes, exact, v) for v in check]
    ramp = [cdf_on_grid([1.5, 4.0], [exact[0], -np.inf], v) for v in check]
    assert np.max(np.abs(np.array(refined) - want)) < 0.05
    assert np.max(np.abs(np.array(ramp) - want)) > 0.2


def test_a_weak_slice_is_sampled_in_the_prior_cross_section(tmp_path):
    """A support of direct coordinates (the coverage test's kind) only +-3 widths about the
    ridge at n = 1.5, inside the fit's box of +-8: the slice is sampled in the support's
    cross-section at n (hard bounds, the support's volume), and ln I is the analytic
    integral of L over it (a box 1/(8/3)^11 of whose volume is the support has no test point
    there: the slice would be sampled in the wrong box or declared empty)."""
    from emrigas.slices import cross_section

    fit = exact_fit(1.5, [])
    spec = {PARAMETERS[i]: [float(c - 3 * w), float(c + 3 * w)]
            for i, c, w in zip(OTHERS, centre(1.5), widths(1.5))}
    spec["n"] = [1.0, 2.0]
    support = initial_box(fit.theta, np.zeros((len(PARAMETERS), 0)), [], spec, {})
    cross = cross_section(support, 1.5)
    assert cross.log_volume == pytest.approx(support.log_volume - np.log(1.0))
    assert np.all(cross.hard_lower & cross.hard_upper) and cross.fixed == ((N, 1.5),)
    slices = sample_slices(lnl, exact_fit, [1.5], fit.theta, {"default_width_sigma": 8.0},
                           LIMITS, SETTINGS, EDGE, tmp_path, {"test": "weak"}, support=support)
    s, = slices
    want = ln_i(1.5) + len(OTHERS) * np.log(norm.cdf(3.0) - norm.cdf(-3.0))
    assert s.status == "sampled" and abs(s.ln_int_l - want) < 3 * s.error + 0.05
    assert all(support.contains(t) for t in s.theta)


def test_a_slice_whose_box_lies_mostly_outside_the_support_is_sampled_in_its_cross_section(
        tmp_path):
    """A support (direct coordinates, the coverage test's kind) 1e-6 widths thin in theta_0
    about the ridge at n = 1.5 and +-60 widths in the other ten: larger in volume than the
    fit's box (+-8 widths), so the volume rule keeps the box, but only ~1e-7 of the box, and
    less of the pilot's 3x wider one, lies inside it (coverage injection 4's slice at n = 5
    had none of dynesty's 60000 starting draws inside and stopped the injection). The slice
    is sampled in the support's cross-section, and ln I is the analytic integral of L over it.
    Fails if the shares of the pilot's box and the slice's box inside the support are not
    tested: dynesty then raises, as it did in that injection."""
    fit = exact_fit(1.5, [])
    c, w = centre(1.5), widths(1.5)
    half = np.full(len(OTHERS), 60.0)
    half[0] = 1e-6
    spec = {PARAMETERS[i]: [float(ci - h * wi), float(ci + h * wi)]
            for i, ci, wi, h in zip(OTHERS, c, w, half)}
    spec["n"] = [1.0, 2.0]
    support = initial_box(fit.theta, np.zeros((len(PARAMETERS), 0)), [], spec, {})
    edge = dict(EDGE, pilot_nlive=60, pilot_widen=3.0, pilot_rescale=True)
    slices = sample_slices(lnl, exact_fit, [1.5], fit.theta, {"default_width_sigma": 8.0},
                           LIMITS, SETTINGS, edge, tmp_path, {"test": "thin"}, support=support)
    s, = slices
    want = ln_i(1.5) + np.sum(np.log(norm.cdf(half) - norm.cdf(-half)))
    assert s.status == "sampled" and abs(s.ln_int_l - want) < 3 * s.error + 0.05
    assert all(support.contains(t) for t in s.theta)


class Gaussian:
    """ln L = -(theta' - c)^T P (theta' - c) / 2 over the parameters other than n (picklable,
    as the sampler's checkpoints need)."""

    def __init__(self, c, prec):
        self.c, self.prec = c, prec

    def __call__(self, theta):
        x = theta[OTHERS] - self.c
        return float(-0.5 * x @ self.prec @ x)


def fixed_fit(c, chol):
    """A ``fit_at`` whose fit at every n is theta' = c with the box basis chol (theta' = c +
    chol z over the eleven), ln L 0 there."""
    def fit_at(n, starts):
        theta = np.zeros(len(PARAMETERS))
        theta[OTHERS], theta[N] = c, n
        basis = np.zeros((len(PARAMETERS), len(OTHERS)))
        basis[OTHERS] = chol
        return SliceFit(theta, 0.0, OTHERS, basis)
    return fit_at


def test_a_slice_cut_through_its_centre_by_the_support_integrates_the_orthant(tmp_path):
    """A Gaussian L over the eleven parameters with correlations (a random rotation, widths
    over three decades) and a support whose faces pass through its centre in theta_0 and
    theta_1 (+-60 marginal widths in the rest): the integral over the support is the
    untruncated one times the bivariate orthant probability 1/4 + arcsin(rho) / (2 pi)
    (here 0.099). Sampled in the fit's box, pilot included, about a quarter of which lies
    inside the support, ln I is within 3 of its error of that. Fails if the support is not
    applied to ln L (ln I is then the untruncated integral, 2.3 too high)."""
    rng = np.random.default_rng(5)
    d = len(OTHERS)
    rot, _ = np.linalg.qr(rng.standard_normal((d, d)))
    chol = rot * (1e-3 * np.logspace(-3, 0, d))  # theta' = c + chol u, u ~ N(0, I)
    cov = chol @ chol.T
    marg, c = np.sqrt(np.diag(cov)), np.full(d, 0.5)
    gauss = Gaussian(c, np.linalg.inv(cov))
    rho = cov[0, 1] / (marg[0] * marg[1])

    fit_at = fixed_fit(c, chol)

    spec = {PARAMETERS[i]: [float(ci - 60 * m), float(ci + 60 * m)]
            for i, ci, m in zip(OTHERS, c, marg)}
    for k in (0, 1):
        spec[PARAMETERS[OTHERS[k]]][0] = float(c[k])
    spec["n"] = [1.0, 2.0]
    fit = fit_at(1.5, [])
    support = initial_box(fit.theta, np.zeros((len(PARAMETERS), 0)), [], spec, {})
    edge = dict(EDGE, pilot_nlive=60, pilot_widen=3.0, pilot_rescale=True)
    s, = sample_slices(gauss, fit_at, [1.5], fit.theta, {"default_width_sigma": 8.0}, LIMITS,
                       dict(SETTINGS, nlive=300), edge, tmp_path, {"test": "orthant"},
                       support=support)
    want = (0.5 * d * np.log(2 * np.pi) + np.sum(np.log(1e-3 * np.logspace(-3, 0, d)))
            + np.log(0.25 + np.arcsin(rho) / (2 * np.pi)))
    assert 0.05 < 0.25 + np.arcsin(rho) / (2 * np.pi) < 0.2  # the cut matters
    assert s.status == "sampled" and abs(s.ln_int_l - want) < 3 * s.error + 0.05
    assert all(support.contains(t) for t, w in zip(s.theta, s.weights) if w > 0)


def test_dynesty_can_start_where_its_first_draws_find_enough_points_in_the_support():
    """dynesty draws at most 1000 x nlive points to start and needs min(nlive - 20, 100) (at
    least ndim + 1) of them inside: with 6e-4 of the box inside, coverage injection 4's pilot
    (60 live points) expects 36 of its 40, and 1.2e-4 of a 600-point run's box holds 72, enough
    to start (10 asked). Fails if the points needed or the draws are taken from the wrong
    nlive."""
    assert start_need(60, 11) == 40 and start_need(600, 11) == 100 and start_need(12, 11) == 12
    assert not can_start(6e-4, 60, 3 * start_need(60, 11))
    assert can_start(2.1e-3, 60, 3 * start_need(60, 11))
    assert can_start(1.2e-4, 600, 10) and not can_start(1.2e-5, 600, 10)


def test_the_support_reach_of_a_rotated_box_is_its_analytic_extent():
    """A slice box whose z0, z1 are rotated 45 degrees against theta_0, theta_1 (widths s_0,
    s_1), with z1 in [1, 2], inside a support of direct coordinates |theta_0 - c_0| <= 3 s_0,
    |theta_1 - c_1| <= 5 s_1: z0 ranges over [1 - 3 sqrt 2, 4 sqrt 2] (|z0 - z1| <= 3 sqrt 2,
    |z0 + z1| <= 5 sqrt 2, at z1 = 1 and sqrt 2). phi_S, whitened, is held by the box's own
    window of pi about the fit, pi / s its reach in its z; n, fixed, outside the support's
    range leaves no point (NaN). Fails on a transposed or unscaled basis, a dropped direct
    coordinate or box limit, or the two ends swapped."""
    from emrigas.slices import support_reach

    c = np.full(len(PARAMETERS), 0.5)
    s = np.full(len(PARAMETERS), 1e-3)
    white = [i for i in range(len(PARAMETERS)) if i not in (N, INDEX["phi_K"])]
    basis = np.zeros((len(PARAMETERS), len(white)))
    basis[white, np.arange(len(white))] = s[white]
    r = np.sqrt(0.5)
    basis[:2, :2] = [[s[0] * r, -s[0] * r], [s[1] * r, s[1] * r]]
    k_phi = white.index(INDEX["phi_S"])
    basis[INDEX["phi_S"], k_phi] = 0.25
    box = initial_box(c, basis, white, {"default_width_sigma": 8.0, "phi_K": [0.0, 1.0]}, {},
                      {N: 1.5})
    lower = box.lower.copy()
    lower[1], upper = 1.0, box.upper.copy()
    upper[1] = 2.0
    box = replace(box, lower=lower, upper=upper)
    spec = {p: [float(c[i] - 60 * s[i]), float(c[i] + 60 * s[i])] for i, p in
            enumerate(PARAMETERS)}
    spec.update(lnM1=[float(c[0] - 3 * s[0]), float(c[0] + 3 * s[0])],
                lnM2=[float(c[1] - 5 * s[1]), float(c[1] + 5 * s[1])], phi_S=[0.0, 2 * np.pi],
                n=[1.0, 2.0], phi_K=[0.2, 0.7])
    support = initial_box(c, np.zeros((len(PARAMETERS), 0)), [], spec, {})
    reach = support_reach(support)
    assert reach(box, 0) == pytest.approx((1 - 3 * np.sqrt(2), 4 * np.sqrt(2)), abs=1e-6)
    assert reach(box, k_phi) == pytest.approx((-np.pi / 0.25, np.pi / 0.25), rel=1e-6)
    assert reach(box, box.lower.size - 1) == pytest.approx((0.2, 0.7), abs=1e-9)  # phi_K
    outside = replace(box, center=np.where(np.arange(len(PARAMETERS)) == N, 2.5, box.center),
                      fixed=((N, 2.5),))
    assert np.all(np.isnan(reach(outside, 0)))


def test_a_slice_pressed_on_the_support_s_end_stops_widening_there(tmp_path, caplog):
    """The fit's box misjudges z1 (L's sd along it is 100, the box's 1), and the support, a
    slab 3 <= z0 + 0.1 z1 <= 4 with theta_1 <= c_1 + 30 s_1 (z1 <= 30), leaves the fit
    outside: inside it ln L rises along z1 up to the support's end, so the mass presses on
    the box's z1 upper bound round after round. Widened 3x to 24 and then clipped at 30 (not
    72), that bound sits where the support ends, cuts nothing and is not widened again: the
    slice is contained and ln I is the slab's analytic integral. Fails if widening overshoots
    the support's end, if a bound at the end keeps being touched (the slice is then flagged
    after max_rounds), or if the clip lands inside the support (ln I too low)."""
    from scipy.integrate import quad

    c, d = np.full(len(OTHERS), 0.5), len(OTHERS)
    s = 1e-3 * np.logspace(0, 1, d)
    chol = np.diag(s)  # the fit's box basis over the eleven: theta' = c + chol z
    chol[0, 1] = 0.1 * s[0]
    sd_z = np.ones(d)
    sd_z[1] = 100.0
    cov = chol @ np.diag(sd_z**2) @ chol.T
    gauss = Gaussian(c, np.linalg.inv(cov))

    fit_at = fixed_fit(c, chol)

    spec = {PARAMETERS[i]: [float(ci - 60 * si), float(ci + 60 * si)]
            for i, ci, si in zip(OTHERS, c, s)}
    spec[PARAMETERS[OTHERS[0]]] = [float(c[0] + 3 * s[0]), float(c[0] + 4 * s[0])]
    spec[PARAMETERS[OTHERS[1]]] = [float(c[1] - 60 * s[1]), float(c[1] + 30 * s[1])]
    spec["n"] = [1.0, 2.0]
    fit = fit_at(1.5, [])
    support = initial_box(fit.theta, np.zeros((len(PARAMETERS), 0)), [], spec, {})
    caplog.set_level(logging.INFO)
    s1, = sample_slices(gauss, fit_at, [1.5], fit.theta, {"default_width_sigma": 8.0}, LIMITS,
                        dict(SETTINGS, nlive=200), dict(EDGE, widen=3.0, max_rounds=5),
                        tmp_path, {"test": "slab"}, support=support)

    def slab(z1):  # the mass of z0 ~ N(0, 1) in the slab at z1, times z1's density
        return (norm.cdf(4 - 0.1 * z1) - norm.cdf(3 - 0.1 * z1)) * norm.pdf(z1, scale=100.0)

    mass = quad(slab, -60.0, 30.0, points=[0.0, 30.0])[0]
    want = 0.5 * d * np.log(2 * np.pi) + np.sum(np.log(s * sd_z)) + np.log(mass)
    assert s1.status == "sampled" and s1.contained and s1.rounds == 3
    assert abs(s1.ln_int_l - want) < 3 * s1.error + 0.05, (s1.ln_int_l, want, s1.error)
    assert all(support.contains(t) for t, w in zip(s1.theta, s1.weights) if w > 0)
    z1_bounds = [r.getMessage() for r in caplog.records if " prior z1: " in r.getMessage()]
    assert z1_bounds == ["round 1 prior z1: [-8, 8]", "round 2 prior z1: [-8, 24]",
                         "round 3 prior z1: [-8, 30]"]
    assert any("round 3:" in r.getMessage() and "at the support's end, so cutting nothing: "
               "[('z1', 'upper'" in r.getMessage() for r in caplog.records)


# A valley that bends: theta_0 is 40 times wider than the ridge's other widths and theta_1's
# centre moves with it by VALLEY_BEND (theta_0 - c_0)^2, 10 widths of theta_1 at theta_0 one of
# its widths from c_0.
VALLEY_WIDTH = 0.04
VALLEY_BEND = 10 * 1e-3 / VALLEY_WIDTH ** 2


def valley_widths(n):
    s = widths(n)
    s[0] = VALLEY_WIDTH
    return s


def lnl_valley(theta):
    n = theta[N]
    d = theta[OTHERS] - centre(n)
    d[1] -= VALLEY_BEND * d[0] ** 2
    return float(ln_g(n) - 0.5 * np.sum((d / valley_widths(n)) ** 2))


def valley_fit(n, starts):
    fit = exact_fit(n, starts)
    fit.basis[OTHERS, np.arange(len(OTHERS))] = valley_widths(n)
    return fit


def valley_support(n):
    """A support of direct coordinates whose theta_0 runs from 2 to 2.2 of the valley's
    widths above its centre (the fit outside it), theta_1 +-60 widths about the ridge (the
    valley 40-48.4 above it there), the rest +-30, n in [1, 2]."""
    c, s = centre(n), valley_widths(n)
    spec = {PARAMETERS[i]: [float(c[k] - 30 * s[k]), float(c[k] + 30 * s[k])]
            for k, i in enumerate(OTHERS)}
    spec[PARAMETERS[OTHERS[0]]] = [float(c[0] + 2.0 * s[0]), float(c[0] + 2.2 * s[0])]
    spec[PARAMETERS[OTHERS[1]]] = [float(c[1] - 60 * s[1]), float(c[1] + 60 * s[1])]
    spec["n"] = [1.0, 2.0]
    return initial_box(valley_fit(n, []).theta, np.zeros((len(PARAMETERS), 0)), [], spec, {})


def test_the_support_s_highest_point_is_the_analytic_constrained_maximum():
    """``fit_in_support`` from the fit, outside the support: theta_0 on the support's face
    (2 widths from c_0: ln L 2 below the fit) and theta_1 on the valley there, 40 of its
    widths from the fit. Fails if a constraint's offset is wrong, or if the search stops at
    the support's point nearest its start (on the face but 40 widths off the valley: ln L
    800 below)."""
    from emrigas.slices import fit_in_support

    fit, support = valley_fit(1.5, []), valley_support(1.5)
    assert not support.contains(fit.theta)
    theta, value = fit_in_support(lnl_valley, fit, support, [fit.theta])
    c, s = centre(1.5), valley_widths(1.5)
    assert support.contains(theta)
    assert (theta[OTHERS[0]] - c[0]) / s[0] == pytest.approx(2.0, abs=1e-5)
    assert (theta[OTHERS[1]] - c[1]) / s[1] == pytest.approx(40.0, abs=1e-2)
    assert value == pytest.approx(ln_g(1.5) - 2.0, abs=1e-4)


def test_a_walk_in_n_ends_on_the_support_s_highest_point_at_the_fit_s_n():
    """``walk_in_support`` to the valley's n = 1.5 from the support's highest point found at
    n = 1.1 (the support's box is fixed in theta, so the valley crosses it differently there):
    in 7 steps it ends at the analytic constrained maximum at n = 1.5 (theta_0 on the face,
    theta_1 on the valley 40 widths off the fit, ln L 2 below it). Fails if the last step's n
    is not the fit's, if an earlier step's point is returned, or if the steps stop short."""
    from emrigas.slices import fit_in_support, walk_in_support

    support = valley_support(1.5)
    fit_from, fit = valley_fit(1.1, []), valley_fit(1.5, [])
    point, _ = fit_in_support(lnl_valley, fit_from, support, [fit_from.theta])
    calls = []

    def counted(theta):
        calls.append(theta[N])
        return lnl_valley(theta)

    theta, value = walk_in_support(counted, fit, support, (1.1, fit_from.theta, point),
                                   0.0625)
    c, s = centre(1.5), valley_widths(1.5)
    assert theta[N] == 1.5 and support.contains(theta)
    assert sorted(set(np.round(calls, 12))) == pytest.approx(1.1 + 0.4 * np.arange(1, 8) / 7)
    assert (theta[OTHERS[0]] - c[0]) / s[0] == pytest.approx(2.0, abs=1e-5)
    assert (theta[OTHERS[1]] - c[1]) / s[1] == pytest.approx(40.0, abs=1e-2)
    assert value == pytest.approx(ln_g(1.5) - 2.0, abs=1e-4)


def test_a_slice_whose_fit_lies_outside_the_support_is_sampled_about_its_highest_point(
        tmp_path, caplog):
    """The valley's slice at n = 1.5 with its fit outside the support (coverage injection 4's
    case: its fits at n = 4.49-5.13 lay outside the prior's box, a point inside 0.25-0.7 below
    them): ln I is the analytic integral over the support (theta_0's Gaussian from 2 to 2.2
    widths, the rest whole). A box about the fit reaches theta_1 only +-8 widths about the
    ridge, 32 short of the valley inside the support, and its ln I lies hundreds below: the
    test fails without the recentring, or if the slice's fit is not the point inside."""
    support = valley_support(1.5)
    start = valley_fit(1.5, []).theta
    start[OTHERS[0]] += 2.1 * VALLEY_WIDTH  # a truth inside the support, off the valley
    with caplog.at_level(logging.INFO, logger="emrigas.slices"):
        s, = sample_slices(lnl_valley, valley_fit, [1.5], start, {"default_width_sigma": 8.0},
                           LIMITS, dict(SETTINGS, nlive=200), EDGE, tmp_path, {"test": "valley"},
                           support=support, centre_drop=CENTRE_DROP)
    want = (ln_g(1.5) + np.sum(np.log(np.sqrt(2 * np.pi) * valley_widths(1.5)))
            + np.log(norm.cdf(2.2) - norm.cdf(2.0)))
    assert s.status == "sampled" and s.contained
    assert abs(s.ln_int_l - want) < 3 * s.error + 0.3
    assert support.contains(s.theta_fit) and s.profile_lnl == pytest.approx(ln_g(1.5) - 2.0,
                                                                             abs=1e-4)
    assert "centred on the highest point found inside, 2 below" in caplog.text


def lnl_tilted(theta):  # module level: dynesty's checkpoints pickle it
    return lnl_valley(theta) - 3.0 * (1.5 - theta[N])


def tilted_fit(n, starts):
    return replace(valley_fit(n, starts), lnl=ln_g(n) - 3.0 * (1.5 - n))


def test_a_node_whose_direct_search_fails_is_walked_to_from_the_nearest_recentred_one(
        tmp_path, caplog, monkeypatch):
    """Coverage injection 4: at c203d14 a node added between two recentred slices, whose search
    from its fit, the start and the nearest recentred point found nothing near the fit, kept a
    box about its fit and put a dip of 1e4 into I(n); at cfdb887 nodes beyond the last
    recentred one did so and the edge bisections put the ridge's end 0.25 in n too early.
    Here the valley (ln L tilted by 3 (n - 1.5), so that ln I falls by 3.3 from n = 1.5 to
    1.1 and that cell is in doubt) has nodes at n = 1.5 (the start's, recentred) and 1.1, and
    the cell's middle, 1.3, is refined; the direct searches at 1.1 and 1.3 are made to find
    nothing. n = 1.1 must be walked to from 1.5 (the only recentred node) and 1.3 from 1.1
    (the nearest below), each in steps of the finest spacing, 0.1, and of 0.05; both slices
    must get the analytic constrained maximum as their fit, and 1.3 the support's analytic ln I
    (a 2-d quadrature of theta_0 and theta_1 over the support). (At 1.1, where the support
    cuts theta_1's valley too, 100 live points put ln I 1.7 above the quadrature, 4.5 errors:
    the bias at few live points of docs/physics.md section 14, not checked here.) Fails (each
    checked) if the walks are not tried, or only between recentred nodes, if the finest
    spacing is taken as twice what it is (no neighbour of 1.3 lies beyond it), if the node
    above is walked from first, or if a walk's point is not kept."""
    from scipy.integrate import quad

    from emrigas import slices

    search = slices.fit_in_support

    def failing(lnl, fit, support, starts, **kw):  # the direct search has several starts
        if len(starts) > 1 and float(fit.theta[N]) in (pytest.approx(1.1), pytest.approx(1.3)):
            return None
        return search(lnl, fit, support, starts, **kw)

    monkeypatch.setattr(slices, "fit_in_support", failing)
    support = valley_support(1.5)
    start = valley_fit(1.5, []).theta
    start[OTHERS[0]] += 2.1 * VALLEY_WIDTH
    with caplog.at_level(logging.INFO, logger="emrigas.slices"):
        done = sample_slices(lnl_tilted, tilted_fit, [1.1, 1.5], start,
                             {"default_width_sigma": 8.0}, LIMITS, SETTINGS, EDGE, tmp_path,
                             {"test": "walk"}, support=support, refine=2, max_spread=0.2,
                             centre_drop=CENTRE_DROP)
    assert [s.n for s in done] == pytest.approx([1.1, 1.3, 1.5])
    lower, upper = support.extent()

    def face(n):  # theta_0's lower and upper bound in the support, in its widths from c_0(n)
        c, s = centre(n)[0], valley_widths(n)[0]
        return (lower[OTHERS[0]] - c) / s, (upper[OTHERS[0]] - c) / s

    for walked in done[:2]:
        n, tilt = walked.n, -3.0 * (1.5 - walked.n)
        assert walked.status == "sampled" and walked.contained, n
        assert support.contains(walked.theta_fit), n
        assert walked.profile_lnl == pytest.approx(ln_g(n) + tilt - 0.5 * face(n)[0] ** 2,
                                                   abs=1e-4)
    c, s = centre(1.3), valley_widths(1.3)
    a1, b1 = (lower[OTHERS[1]] - c[1]) / s[1], (upper[OTHERS[1]] - c[1]) / s[1]

    def theta_1_inside(x):  # the valley's theta_1 lies VALLEY_BEND (x s_0)^2 above c_1
        off = VALLEY_BEND * (x * s[0]) ** 2 / s[1]
        return norm.pdf(x) * (norm.cdf(b1 - off) - norm.cdf(a1 - off))

    want = (ln_g(1.3) - 0.6 + np.sum(np.log(np.sqrt(2 * np.pi) * s))
            + np.log(quad(theta_1_inside, *face(1.3))[0]))
    assert abs(done[1].ln_int_l - want) < 3 * done[1].error + 0.3, (done[1].ln_int_l, want)
    walks = re.findall(r"slice n = ([\d.]+): walking from n = ([\d.]+) in steps of ([\d.]+)",
                       caplog.text)
    assert walks == [("1.1", "1.5", "0.1"), ("1.1", "1.5", "0.05"),
                     ("1.3", "1.1", "0.1"), ("1.3", "1.1", "0.05")]


def lnl_spiked(theta):  # module level: dynesty's checkpoints pickle it
    """The ridge's ln L, but at n = 1.5 its peak a spike 1e-3 of its widths wide in each of
    the eleven (e^-33 of the slice's box), beside a mode 600 lower 4 widths off in theta_0:
    from draws of the box a sampler finds the mode and never the spike (ln L > the mode's
    within 35 of the spike's widths only, about e^-67 of the box)."""
    n = theta[N]
    if abs(n - 1.5) > 1e-9:
        return lnl(theta)
    x = (theta[OTHERS] - centre(n)) / widths(n)
    off = x.copy()
    off[0] -= 4.0
    return float(ln_g(n) + np.logaddexp(-0.5e6 * x @ x, -600.0 - 0.5 * off @ off))


def test_a_slice_whose_sampler_misses_its_fit_s_peak_is_left_out_of_the_n_marginal(
        tmp_path, caplog):
    """Coverage injection 4's slice at n = 4.197 (cfdb887): sampled in the prior's
    cross-section, it ended with its best sample 585 below its fit inside the prior and an
    ln I 592 below its neighbours', a dip in I(n) that was the sampler's, not the
    likelihood's. Here the slice at n = 1.5 hides its peak (the fit) in a spike the sampler
    cannot find (``lnl_spiked``): that slice must be flagged as missed (and as a lower bound),
    and the n marginal must be the trapezoid rule's over the other two nodes, whose slices
    find their peaks and must not be flagged (their best samples within MISS_DROP of their
    fits). Fails (each checked) if the best sample is not compared with the fit, if the
    threshold is so tight that slices which find their peaks are flagged (at 100 live points
    their best samples lie about 0.9 below their fits: a threshold of 0.5 fails), or if
    ``combine`` keeps the missed node (ln int L then 0.69 lower: the dip), or if a run
    stopped by the call cap is flagged too."""
    from emrigas.slices import MISS_DROP, slices_dataset

    start = exact_fit(1.5, []).theta
    with caplog.at_level(logging.INFO, logger="emrigas.slices"):
        done = sample_slices(lnl_spiked, exact_fit, [1.0, 1.5, 2.0], start,
                             {"default_width_sigma": 8.0}, LIMITS, SETTINGS, EDGE, tmp_path,
                             {"test": "spike"})
    assert [s.status for s in done] == ["sampled"] * 3
    assert [s.missed for s in done] == [False, True, False]
    assert [s.contained for s in done] == [True, False, True]
    for s in done[::2]:
        assert abs(s.ln_int_l - ln_i(s.n)) < 3 * s.error + 0.05, s.n
    # the mode 600 below: its ln I (the box holds it whole), far below the slice's true ln I
    assert abs(done[1].ln_int_l - (ln_i(1.5) - 600.0)) < 3 * done[1].error + 0.05
    assert "slice n = 1.5: its best sample lies" in caplog.text
    mix = combine(done)
    want = marginal_on_grid([1.0, 2.0], [done[0].ln_int_l, done[2].ln_int_l],
                            [done[0].error, done[2].error])
    assert mix.ln_int_l == pytest.approx(want[0], abs=1e-9)
    assert mix.n_quantiles == pytest.approx(want[2], abs=1e-9)
    assert np.all(mix.theta[:, N] != 1.5)
    ds = slices_dataset(done, mix, {}, draws=10)
    assert ds["node_missed"].values.tolist() == [0, 1, 0]
    # a run stopped by the call cap is not converged (and warns so), missed or not: the DAG
    # smoke test's 20000-call slices fell below their fits by 119 and left no n marginal
    capped, = sample_slices(lnl_spiked, exact_fit, [1.0], start, {"default_width_sigma": 8.0},
                            LIMITS, dict(SETTINGS, maxcall=2000), EDGE, tmp_path / "capped",
                            {"test": "capped"})
    assert capped.profile_lnl - np.max(capped.logl) > MISS_DROP and not capped.missed


def misjudged_valley_fit(n, starts):  # module level: dynesty's checkpoints pickle it
    """``valley_fit`` whose box basis takes theta_2's width 100 times too narrow (the fit's
    Fisher matrix misjudging L far from the fit)."""
    fit = valley_fit(n, starts)
    fit.basis[OTHERS[2], 2] *= 0.01
    return fit


def test_a_recentred_slice_takes_its_box_basis_at_the_support_s_point(tmp_path, caplog):
    """The valley's slice at n = 1.5, its fit outside the support, with a fit whose box basis
    has theta_2 100 times too narrow: about the support's point, a box in that basis holds
    +-0.08 of theta_2's widths, and widened twice per run for 3 runs it still cuts theta_2's
    Gaussian (measured: ln I 1.0 low, still touching). Given
    ``basis_at`` (the valley's widths at the point, as ``case_basis_at`` gives the Fisher
    matrix's there), the slice must be sampled in that basis: contained, and ln I the
    analytic integral over the support. Fails (each checked) if the recentred slice keeps
    the fit's basis, or if basis_at is asked at the fit instead of the point."""
    support = valley_support(1.5)
    start = valley_fit(1.5, []).theta
    start[OTHERS[0]] += 2.1 * VALLEY_WIDTH
    asked = []

    def basis_at(theta, free):
        asked.append(np.array(theta))
        return valley_fit(1.5, []).basis[:, :len(free)]

    with caplog.at_level(logging.INFO, logger="emrigas.slices"):
        s, = sample_slices(lnl_valley, misjudged_valley_fit, [1.5], start,
                           {"default_width_sigma": 8.0}, LIMITS, dict(SETTINGS, nlive=200), EDGE,
                           tmp_path, {"test": "basis"}, support=support,
                           centre_drop=CENTRE_DROP, basis_at=basis_at)
    want = (ln_g(1.5) + np.sum(np.log(np.sqrt(2 * np.pi) * valley_widths(1.5)))
            + np.log(norm.cdf(2.2) - norm.cdf(2.0)))
    assert len(asked) == 1 and support.contains(asked[0])
    assert np.array_equal(asked[0], s.theta_fit)
    assert s.status == "sampled" and s.contained
    assert abs(s.ln_int_l - want) < 3 * s.error + 0.3
    assert "2 below, in that point's basis" in caplog.text

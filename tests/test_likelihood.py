"""The 12-parameter likelihood: the fast envelope ln L against the exact FFT ln L
(docs/physics.md section 7), identities of ln L and the Fisher matrix, and its physical domain."""

import numpy as np
import pytest
from scipy.stats import kendalltau

from emrigas.constants import YRSID_SI
from emrigas.fisher import contour_points, fisher_matrix
from emrigas.injection import InjectionData
from emrigas.inner_products import gauss_legendre
from emrigas.likelihood import ExactLikelihood, FastLikelihood, case_likelihood
from emrigas.noise import NoiseModel
from emrigas.orbits import r_isco
from emrigas.parameters import physical, physical_limits
from emrigas.torques import TorqueModel
from emrigas.trajectory import integrate_inspiral, tolerances

WAVEFORM = {"dt_s": 10.0, "noise_curve": "scird", "taper": 1.0e-4, "plunge_window_s": 100.0,
            "plunge_ramp_s": 200.0}


def _setup(case, flux, traj, amp, n, snr, waveform=WAVEFORM):
    """case_likelihood for a power-law injection at the distance of the given fast SNR."""
    torque = TorqueModel.power_law(amp, n)
    inspiral = integrate_inspiral(case["M1"], case["q"], case["a"], case["r0"], case["Phi0"],
                                  case["T_obs"] * YRSID_SI, flux, torque,
                                  **tolerances(traj)).dense
    unit = case_likelihood(case, inspiral, 1.0, flux, traj, waveform, (amp, n))
    like = case_likelihood(case, inspiral, np.sqrt(unit.fast.data.dd) / snr, flux, traj,
                           waveform, (amp, n))
    like.torque = torque
    return like


def _fisher(like):
    return fisher_matrix(like, like.theta_injection, list(range(12)),
                         physical_limits(like.flux.spin_range))


@pytest.fixture(scope="module")
def case2(paper_config, teukolsky):
    """Paper case 2 (0.2 yr, SNR 200) injected with its expected power law (case2_analytic)."""
    return _setup(paper_config["cases"]["case2"], teukolsky, paper_config["trajectory"],
                  -8.58e-5, 4.0, 200.0)


@pytest.fixture(scope="module")
def short(root, teukolsky):
    """The test config's short_powerlaw case (SNR 50): from r0 = 6 it plunges after 1.8 days,
    ending abruptly at f_gw = 14.5 mHz. The broadband leakage of that end aliases in a 10 s
    FFT reference, whose ln L moves by up to 0.05 at 2 s; the reference here uses 2 s."""
    import yaml

    cfg = yaml.safe_load((root / "config/test.yaml").read_text())
    return _setup(cfg["cases"]["short_powerlaw"], teukolsky, cfg["trajectory"], -8.58e-5, 4.0,
                  50.0, dict(WAVEFORM, dt_s=2.0))


@pytest.mark.parametrize("name", ["case2", "short"])
def test_fast_matches_exact_across_the_posterior_region(name, request):
    """At 20 random points inside the 3-sigma likelihood region (fisher.contour_points) the
    fast ln L is within 0.1 of the exact FFT ln L, and both order the points identically (a
    wrong sign of the Doppler phase, of the cross polarisation, or a missing taper term
    breaks the agreement by far more). The plunging short case is held to 0.02: there
    template and data plunge seconds apart, and without the exact sums over the plunge
    window (or with a wrong lag kernel) the envelope alone misses by 0.05-0.31, fast below
    exact, following the offset of the plunge times."""
    like = request.getfixturevalue(name)
    points = contour_points(like.fast, like.theta_injection, _fisher(like).white_basis, 20,
                            3.0, seed=2)
    fast = np.array([like.fast(p) for p in points])
    exact = np.array([like.exact(p) for p in points])
    assert np.all(np.isfinite(exact))
    err = np.abs(fast - exact)
    assert np.max(err) <= (0.1 if name == "case2" else 0.02), np.c_[exact, err]
    assert kendalltau(fast, exact).statistic == pytest.approx(1.0)
    assert exact.min() < -1.0  # the points probe the region, not just its centre


def test_lag_kernel_sums_are_the_fft_inner_product():
    """sum_jk a_j K(|j - k|) b_k equals inner_product_fft for series that vanish outside 64
    consecutive samples of a long grid (odd and even FFT lengths): a missing factor on the
    zero or Nyquist term, a wrong df dt^2 scale or a wrap-around breaks it."""
    from scipy.linalg import toeplitz

    from emrigas.inner_products import inner_product_fft
    from emrigas.injection import lag_kernel

    noise = NoiseModel("scird", False, 0.01 * YRSID_SI)
    rng = np.random.default_rng(5)
    for n in (30000, 30001):  # FFT lengths 30000 (with a Nyquist term) and 30375
        a, b = np.zeros((2, n)), np.zeros((2, n))
        j0 = n - 200
        a[:, j0:j0 + 64], b[:, j0:j0 + 64] = rng.normal(size=(2, 2, 64))
        kern = toeplitz(lag_kernel(noise, 10.0, n, 64))
        fast = sum(a[c, j0:j0 + 64] @ kern @ b[c, j0:j0 + 64] for c in range(2))
        exact = inner_product_fft(a, b, 10.0, noise)
        assert fast == pytest.approx(exact, rel=1e-10)


def test_likelihood_vanishes_at_the_injection(case2):
    """Noise-free data equal to the template: ln L = 0 at the injection, exactly for the FFT
    reference and to the quadrature error for the fast one (<d|d> by Gauss-Legendre in t,
    <d|h> and <h|h> over Gauss nodes in r: three independent quadratures)."""
    theta = case2.theta_injection
    dd, dh, hh, nh = case2.fast.terms(theta)
    assert nh == 0.0
    assert dh == pytest.approx(dd, rel=1e-9) and hh == pytest.approx(dd, rel=1e-9)
    assert abs(case2.fast(theta)) < 1e-4
    assert abs(case2.exact(theta)) < 1e-10  # exp(ln M) round-off only


def test_fisher_distance_element_is_snr_over_distance(case2):
    """h is proportional to 1/D_L, so <dh/dD|dh/dD> = SNR^2 / D_L^2 exactly: a check of the
    finite-difference Fisher matrix, which is also symmetric positive definite."""
    fisher = _fisher(case2).fisher
    snr2 = case2.fast.data.dd
    assert fisher[5, 5] == pytest.approx(snr2 / case2.d_l_gpc**2, rel=1e-3)
    assert np.allclose(fisher, fisher.T)
    assert np.all(np.linalg.eigvalsh(fisher) > 0)


def test_fast_likelihood_converges_with_quadrature_order(case2, teukolsky, paper_config):
    """12 Gauss nodes per panel (the default) against 20 nodes on twice as many panels and a
    4x finer data grid: ln L agrees to 1e-3 across the ellipse."""
    data = case2.fast.data
    fine = FastLikelihood(InjectionData(case2.case, case2.inspiral, case2.d_l_gpc, case2.noise,
                                        10.0, case2.taper, n_grid=2**19, panel_yr=0.05,
                                        refine_ratio=2),
                          teukolsky, 1e-3, nq=20)
    assert fine.data.bounds.size > data.bounds.size
    rng = np.random.default_rng(3)
    for _ in range(8):
        theta = case2.theta_injection + _fisher(case2).white_basis @ rng.uniform(-0.3, 0.3, 12)
        assert case2.fast(theta) == pytest.approx(fine(theta), abs=1e-3)


def test_data_interpolation_matches_the_integrator(case2, teukolsky, paper_config):
    """The data's Hermite interpolants of r(t) and Phi_phi(t) against the DOP853 dense output
    at random times (r to 1e-9 M1; Phi_phi, evaluated inside the kernel, to 1e-5 rad)."""
    from emrigas.injection import hermite, locate

    data, case = case2.fast.data, case2.case
    t = np.sort(np.random.default_rng(4).uniform(0, data.t_end_s, 200))
    ins = integrate_inspiral(case["M1"], case["q"], case["a"], case["r0"], case["Phi0"],
                             data.t_obs_s, teukolsky, case2.torque, t_out_s=t)
    r = np.array([hermite(data.r, data.rdot, *locate(data.grid, x, data.t_end_s)) for x in t])
    phi = np.array([hermite(data.phi, data.omega, *locate(data.grid, x, data.t_end_s))
                    for x in t])
    assert np.max(np.abs(r - ins.r)) < 1e-9
    assert np.max(np.abs(phi - ins.phi_phi)) < 1e-5


@pytest.mark.parametrize("index, value", [
    (2, 1.0), (2, 0.99), (2, -0.1),  # a >= 1, beyond the flux table, negative
    (3, 2.0),  # r0 inside the ISCO
    (0, np.log(1e10)), (1, np.log(1e6) + np.log(0.5)),  # M1 too heavy, q = 0.5
    (5, 0.0), (6, 1.5), (8, -1.2), (4, np.nan),
    (10, -50.0),  # an outward torque stronger than the GW flux: the orbit grows
])
def test_outside_the_domain_is_minus_infinity(case2, index, value):
    theta = case2.theta_injection.copy()
    theta[index] = value
    assert case2.fast(theta) == -np.inf
    assert case2.exact(theta) == -np.inf  # the exact reference checks the same domain


def test_physical_parameters_roundtrip(case2):
    """theta uses ln masses and cosines of the polar angles (paper Sec. IV)."""
    m1, q, a, r0, *_ = physical(case2.theta_injection)
    case = case2.case
    assert m1 == pytest.approx(case["M1"]) and q == pytest.approx(case["q"])
    assert (a, r0) == (case["a"], case["r0"])


def test_exact_likelihood_with_noise_model_choice(case2, teukolsky, paper_config):
    """The reference records its noise curve: the reddened SciRD curve changes ln L."""
    theta = case2.theta_injection.copy()
    theta[11] += 0.5
    other = ExactLikelihood(case2.case, case2.inspiral, teukolsky, paper_config["trajectory"],
                            case2.d_l_gpc, NoiseModel("scird_reddened"), 10.0, 1e-4)
    assert other(theta) != pytest.approx(case2.exact(theta), rel=1e-3)


def test_time_to_x_inverts_the_panel_series_and_survives_a_zero_length_panel():
    """t(x) = t_top + half int_x^1 p for a Legendre series p: the Newton inversion returns the
    x of a chosen time (checked against the series' closed form), and a panel of zero
    duration (half = 0, where a cut meets a panel edge) returns a point of [-1, 1] instead of
    dividing by zero (which crashed coverage jobs in the compiled kernel)."""
    from emrigas.likelihood import _time_to_x

    a = np.array([2.0, 0.5, 0.0, 0.0])  # -dt/dr = 2 + 0.5 x on the panel
    p = np.empty(a.size + 1)
    half, t_top = 3.0, 10.0
    # int_x^1 (2 + 0.5 y) dy = 2 (1 - x) + 0.25 (1 - x^2)
    x_true = -0.3
    tau = t_top + half * (2 * (1 - x_true) + 0.25 * (1 - x_true**2))
    assert _time_to_x(a, half, t_top, tau, 0.9, p) == pytest.approx(x_true, abs=1e-12)
    x0 = _time_to_x(a, 0.0, t_top, t_top, 0.5, p)
    assert -1.0 <= x0 <= 1.0


def test_panel_bottom_skips_only_slivers():
    """The panel edges from the data: an edge within 1e-3 of a panel width of the template's
    top or of its end is skipped (a sliver panel costs as much as a full one), every other edge
    is kept in order. An off-by-one in the returned index repeats or drops a panel, an
    inverted test keeps the slivers."""
    from emrigas.likelihood import _panel_bottom

    bounds = np.array([10.0, 8.0, 6.0, 4.0])
    assert _panel_bottom(bounds, 0, 10.5, 3.0) == (10.0, 1)
    assert _panel_bottom(bounds, 0, 10.0 + 1e-6, 3.0) == (8.0, 2)  # sliver at the top
    assert _panel_bottom(bounds, 1, 9.0, 3.0) == (8.0, 2)
    assert _panel_bottom(bounds, 3, 4.5, 4.0 - 1e-6) == (4.0 - 1e-6, 4)  # sliver at the end
    assert _panel_bottom(bounds, 3, 4.5, 3.9) == (4.0, 4)
    assert _panel_bottom(bounds, 4, 3.5, 3.0) == (3.0, 4)


def test_likelihood_is_continuous_where_r0_crosses_the_first_edge(case2):
    """The data's first panel edge is the injection's r0: a template starting 1e-9 M1 above it
    has a sliver first panel (skipped), one 1e-9 below has none. ln L there is within 1e-4 of
    0 on both sides (the data are noise-free). A sliver rule that ends the template at the
    skipped edge (returns r_stop) gives ln L = -702 above it (mutant run); which edges are
    skipped is the unit test's above."""
    theta = case2.theta_injection.copy()
    assert case2.fast.data.bounds[0] == pytest.approx(theta[3], abs=1e-12)
    values = []
    for step in (1e-9, -1e-9):
        moved = theta.copy()
        moved[3] += step
        values.append(case2.fast(moved))
    assert values[0] == pytest.approx(0.0, abs=1e-4)
    assert values[1] == pytest.approx(0.0, abs=1e-4)


def test_node_values_are_the_inspiral_equations_for_both_flux_models(teukolsky):
    """The fast ln L's node kernel (_panel_nodes: the power-law torque multiplied through,
    the table inlined, PN and r > r_max through the general flux) against the template
    integrator's right-hand side (trajectory.rhs): -dt/dr = -1 / (dr/dt), Omega and
    Omega^(1/3) on a panel across the table's r_max = 100 and on one near the ISCO, for the
    table and for 4PN. A sign error where Ldot_GW is multiplied through, the r > r_max branch
    dropped (the table's last polynomial extrapolated) or the two mixed up fail by far more
    than the 1e-12 allowed; and the torque-regime test must refuse a torque 2x the GW one."""
    from emrigas.fluxes import FluxModel, flux_at_spin
    from emrigas.likelihood import MAX_TORQUE_RATIO, _panel_nodes
    from emrigas.torques import POWER_LAW
    from emrigas.trajectory import rhs

    x = gauss_legendre(12)[0]
    a, q, amp, n = 0.9, 1e-4, 1e-6, 4.0  # the torque 3% of the GW one at r = 130
    tp, tb, tc = np.array([amp, n, 0.0, 0.0]), np.zeros(2), np.zeros((4, 1))
    for flux in (teukolsky, FluxModel.pn()):
        cx, pre = flux_at_spin(a, *flux.args)
        fk, _, xb, _, r_max = flux.args
        for r_top, r_bot in ((130.0, 80.0), (3.0, r_isco(a) + 1e-3)):
            g1, om, third = np.empty(12), np.empty(12), np.empty(12)
            assert _panel_nodes(r_top, r_bot, x, a, q, flux.args, cx, pre, amp, n, g1, om,
                                third, np.empty((2, 12)))
            r = 0.5 * (r_top + r_bot) + 0.5 * (r_top - r_bot) * x
            ref = np.array([rhs(ri, a, q, fk, xb, cx, r_max, pre, POWER_LAW, tp, tb, tc)
                            for ri in r])
            np.testing.assert_allclose(g1, -1.0 / ref[:, 0], rtol=1e-12)
            np.testing.assert_allclose(om, ref[:, 1], rtol=1e-14)
            np.testing.assert_allclose(third, np.cbrt(ref[:, 1]), rtol=1e-14)
        # from r = 10 out, Ldot_env / Ldot_N >= A, and Ldot_GW is near Ldot_N there
        assert not _panel_nodes(12.0, 10.0, x, a, q, flux.args, cx, pre, 2 * MAX_TORQUE_RATIO,
                                n, g1, om, third, np.empty((2, 12)))


def test_a_cut_inside_a_panel_moves_ln_l_only_at_the_quadratures_accuracy(case2):
    """Two extra cuts in time inside one of the data's panels, where nothing has a kink: the
    panel's parts take their node values from its Legendre series, so ln L moves by
    interpolation error only (measured: below 1e-6). Parts mapped onto the wrong stretch of
    the panel (each part from the cut to the panel's top, or the second part overlapping the
    first) count some of its time twice and move ln L by far more than the 1e-4 allowed."""
    from emrigas.likelihood import _fast_lnl

    like = case2.fast
    args = list(like.args)
    cuts, t_w, taper, bounds = args[2]
    grid_t, r = like.data.table[:, 0], like.data.r
    t_edges = np.interp(-bounds, -r, grid_t)  # the data's panel edges in time (r decreasing)
    k = np.argmax(np.diff(t_edges))
    t_a, t_b = t_edges[k], t_edges[k + 1]
    extra = np.sort(np.r_[cuts, t_a + 0.3 * (t_b - t_a), t_a + 0.6 * (t_b - t_a)])
    args[2] = (extra, t_w, taper, bounds)
    points = contour_points(like, case2.theta_injection, _fisher(case2).white_basis, 6, 3.0,
                            seed=5)
    for theta in [case2.theta_injection, *points]:
        assert _fast_lnl(theta, *args) == pytest.approx(like(theta), abs=1e-4)

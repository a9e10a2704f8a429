"""Fisher matrices and best fits (emrigas.fisher) against identities of the template.

For h = Re[H e^{i Psi}] with Psi = 2 Phi_phi + Phi_D: dh/dPhi0 = Re[2 i H e^{i Psi}] and
dh/dD = -h / D, so F(Phi0, Phi0) = 4 SNR^2, F(D, D) = SNR^2 / D^2 and F(Phi0, D) = 0 exactly.
"""

import numpy as np
import pytest

from emrigas.constants import YRSID_SI
from emrigas.fisher import CONTINUATION_LNL, best_fit, fisher_matrix, fit_model, phase_alignment
from emrigas.likelihood import case_likelihood
from emrigas.parameters import INDEX, physical_limits
from emrigas.torques import TorqueModel
from emrigas.trajectory import integrate_inspiral, tolerances

WAVEFORM = {"dt_s": 10.0, "noise_curve": "scird", "taper": 1.0e-4, "plunge_window_s": 100.0,
            "plunge_ramp_s": 200.0}


@pytest.fixture(scope="module")
def case2(paper_config, teukolsky):
    """Paper case 2 injected with its expected power law at SNR 200 (case2_analytic)."""
    case, traj = paper_config["cases"]["case2"], paper_config["trajectory"]
    torque = TorqueModel.power_law(-8.58e-5, 4.0)
    inspiral = integrate_inspiral(case["M1"], case["q"], case["a"], case["r0"], case["Phi0"],
                                  case["T_obs"] * YRSID_SI, teukolsky, torque,
                                  **tolerances(traj)).dense
    unit = case_likelihood(case, inspiral, 1.0, teukolsky, traj, WAVEFORM, (-8.58e-5, 4.0))
    return case_likelihood(case, inspiral, np.sqrt(unit.fast.data.dd) / 200.0, teukolsky, traj,
                           WAVEFORM, (-8.58e-5, 4.0))


@pytest.fixture(scope="module")
def fisher(case2):
    return fisher_matrix(case2, case2.theta_injection, list(range(12)),
                         physical_limits(case2.flux.spin_range))


def test_fisher_identities_of_phase_and_distance(case2, fisher):
    """F(Phi0, Phi0) = 4 SNR^2, F(D, D) = SNR^2 / D^2, F(Phi0, D) = 0 (a derivative with the
    wrong factor of the GW phase, of the amplitude, or a real part where an imaginary one
    belongs fails)."""
    snr2 = case2.fast.data.dd
    f = fisher.fisher
    p, d = INDEX["Phi0"], INDEX["D_L"]
    assert f[p, p] == pytest.approx(4.0 * snr2, rel=2e-3)
    assert f[d, d] == pytest.approx(snr2 / case2.d_l_gpc**2, rel=2e-3)
    assert abs(f[p, d]) < 1e-3 * np.sqrt(f[p, p] * f[d, d])


def test_fisher_is_measured_in_its_whitened_basis(fisher):
    """B^T F B is the identity, the measurement in that basis converged (G = I within 1e-2)
    and half steps change it by little (derivatives in the linear regime); the covariance is
    positive definite though the raw F spans ~17 decades (steps far in the non-linear regime
    change G by more than 5% under half steps)."""
    b = fisher.white_basis
    assert np.allclose(b.T @ fisher.fisher @ b, np.eye(12), atol=1e-4)  # round-off of F
    assert np.max(np.abs(fisher.whitened - np.eye(12))) < 1e-2
    assert fisher.step_convergence < 0.05
    assert np.all(np.linalg.eigvalsh(fisher.whitened) > 0) and np.all(fisher.sigma > 0)
    assert fisher.condition_number > 1e12


def test_fisher_predicts_the_likelihood_along_well_constrained_directions(case2, fisher):
    """Along the 6 best-constrained whitened directions ln L (data = template at the
    injection) falls by s^2 / 2 at step s = 0.3 (a Fisher matrix too large or too small by
    10% fails)."""
    b = fisher.white_basis
    ref = case2.fast
    vals, vecs = np.linalg.eigh(fisher.whitened)
    for k in range(6, 12):
        drop = -ref(case2.theta_injection + 0.3 * b[:, k])
        assert drop == pytest.approx(0.045, rel=0.1), k


def test_best_fit_recovers_the_injection_from_far_off(case2):
    """From a start far out of phase over the signal (ln M1 off by 3e-5, Phi0 by 1), phase alignment
    then Gauss-Newton return to ln L ~ 0 at the injection (a local optimiser, or one without
    the phase stage, stays in a side maximum with ln L << -100)."""
    start = case2.theta_injection.copy()
    start[INDEX["lnM1"]] += 3e-5
    start[INDEX["Phi0"]] += 1.0
    assert case2.fast(start) < -1000
    free = list(range(12))
    fit, fisher, widths = best_fit(case2, start, free, physical_limits(case2.flux.spin_range))
    assert fit.lnl > -0.05
    assert abs(fit.theta[INDEX["lnM1"]] - case2.theta_injection[INDEX["lnM1"]]) < 3 * np.sqrt(
        fisher.covariance[0, 0])


def test_phase_alignment_skips_continuation_only_near_the_noise_free_bound(case2):
    """From a start 0.5 rad off in Phi0 the whole-signal solution has ln L >= -1: with
    noise-free data (ln L <= 0) the windows are skipped; with noisy data, where 0 bounds
    nothing, they still run unless ``windows`` is False (``slices.case_fit_at``). Fails if
    the comparison is reversed (windows run near the maximum), if noisy data also skip, or if
    ``windows`` False does not reach the phase alignment."""
    import copy

    free = list(range(12))
    limits = physical_limits(case2.flux.spin_range)
    fisher = fisher_matrix(case2, case2.theta_injection, free, limits)
    start = case2.theta_injection.copy()
    start[INDEX["Phi0"]] += 0.5
    assert case2.fast(start) < -1000
    for noisy, allowed, windows in ((None, True, False), ({"noise_seed": 1}, True, True),
                                    ({"noise_seed": 1}, False, False)):
        like = copy.copy(case2)
        like.noisy = noisy
        lines = []
        theta = phase_alignment(like, start, free, fisher, limits, windows=allowed,
                                log=lines.append)
        assert case2.fast(theta) >= CONTINUATION_LNL, lines
        assert any("over 10%" in line for line in lines) == windows, lines


def test_slice_fits_pass_their_windows_choice_to_the_phase_alignment(case2, monkeypatch):
    """``slices.case_fit_at`` with a ``refit_drop`` (the coverage test's fits) reaches
    ``phase_alignment`` with windows False through ``fit_model`` and ``best_fit``, and without
    one keeps them. Fails if a layer drops the argument (the windows would run in every fit,
    at several times the cost of the whole-signal solution, with no error)."""
    import emrigas.fisher as fisher_module
    from emrigas.slices import case_fit_at

    class Reached(Exception):
        pass

    seen = []

    def record(*args, windows=True, **kwargs):
        seen.append(windows)
        raise Reached

    monkeypatch.setattr(fisher_module, "phase_alignment", record)
    limits = physical_limits(case2.flux.spin_range)
    start = case2.theta_injection.copy()
    start[INDEX["Phi0"]] += 0.5  # far enough that best_fit aligns
    for refit_drop in (1000.0, None):
        with pytest.raises(Reached):
            case_fit_at(case2, [], limits, 1e-12, refit_drop=refit_drop)(start[INDEX["n"]],
                                                                         [("start", start)])
    assert seen == [False, True]


def test_vacuum_fit_of_torqued_data_leaves_less_than_the_signal(case2):
    """The vacuum model fitted to the torqued injection: a residual SNR far below the
    injected 200 (subtracting nothing leaves 200; the issue's old boxes left 200.2), but not
    zero, since no vacuum template contains the torque."""
    fit = fit_model(case2, "vacuum", [("injection", case2.theta_injection)],
                    limits=physical_limits(case2.flux.spin_range))
    snr_residual = np.sqrt(-2.0 * fit.lnl)
    assert 1.0 < snr_residual < 0.2 * 200.0
    assert fit.theta[INDEX["A"]] == 0.0 and fit.theta[INDEX["n"]] == 0.0

"""The n-profile check (emrigas.ridge): the ridge coordinates against an integrated inspiral,
and the profile walk against likelihoods whose profile is known in closed form."""

import numpy as np
import pytest

from emrigas.ridge import (RidgeCoordinates, curvature_scale, describe_cut, mend_dips,
                          profile_n, profile_verdict)
from emrigas.torques import TorqueModel
from emrigas.trajectory import drdt, integrate_inspiral

# lnM1, lnM2, a, r0, Phi0, D_L, cos_theta_S, phi_S, cos_theta_K, phi_K, A, n
BINARIES = [
    [np.log(1e6), np.log(1e3), 0.9, 15.487, 3.6, 1.4, 0.3, 2.3, 0.6, 1.8, -9e-5, 4.0],
    [np.log(2.2e6), np.log(220.0), 0.5, 15.10, 1.0, 2.3, -0.2, 0.4, 0.1, 5.0, 2e-5, 6.5],
    [np.log(2e7), np.log(2e4), 0.1, 12.0, 5.0, 2.1, 0.9, 4.0, -0.5, 3.0, 1e-3, 0.5],
]


@pytest.mark.parametrize("theta", BINARIES)
def test_ridge_coordinates_invert(teukolsky, theta):
    """theta(phi(theta)) = theta: a wrong inverse (r0 from Omega0, A from the torque share,
    q from dOmega/dt) or a coordinate written to the wrong slot fails."""
    coords = RidgeCoordinates(teukolsky)
    back = coords.theta(coords.phi(theta))
    np.testing.assert_allclose(back, theta, rtol=1e-11, atol=1e-15)


@pytest.mark.parametrize("theta", BINARIES[:2])
def test_omega_and_its_rate_are_the_integrated_phase_derivatives(teukolsky, theta):
    """ln Omega0 and ln dOmega/dt of phi against the first and second time derivatives of
    Phi_phi(t) of an integrated inspiral (central differences at t0 = 4000 s, the state there
    as the binary): a unit error (G M1/c^3 to the wrong power), a missing mass ratio or a
    wrong dOmega/dr shifts them by far more than the 1e-6 allowed."""
    m1, q, a, r0, amp, n = (np.exp(theta[0]), np.exp(theta[1] - theta[0]), theta[2],
                            theta[3], theta[10], theta[11])
    ins = integrate_inspiral(m1, q, a, r0, 0.0, 1e4, teukolsky, TorqueModel.power_law(amp, n),
                             rtol=1e-13, atol_r=1e-13, atol_phi=1e-11).dense
    t0, dt = 4000.0, 2000.0
    r, phase = ins(np.array([t0 - dt, t0, t0 + dt]))
    omega = (phase[2] - phase[0]) / (2 * dt)
    rate = (phase[2] - 2 * phase[1] + phase[0]) / dt**2
    at_t0 = np.array(theta, float)
    at_t0[3] = r[1]
    phi = RidgeCoordinates(teukolsky).phi(at_t0)
    assert phi[3] == pytest.approx(np.log(omega), abs=1e-6)
    assert phi[1] == pytest.approx(np.log(rate), abs=1e-6)


def test_torque_share_is_the_torque_part_of_dr_dt(teukolsky):
    """f_env against 1 - (dr/dt without the torque) / (dr/dt with it), both from the
    trajectory's own right-hand side: a share of the torque alone, or of the wrong sign."""
    theta = BINARIES[0]
    q, a, r0 = np.exp(theta[1] - theta[0]), theta[2], theta[3]
    with_torque = drdt(np.array([r0]), a, q, teukolsky, TorqueModel.power_law(theta[10], 4.0))
    vacuum = drdt(np.array([r0]), a, q, teukolsky, TorqueModel.power_law(0.0, 4.0))
    share = RidgeCoordinates(teukolsky).phi(theta)[10]
    assert share == pytest.approx(1.0 - vacuum[0] / with_torque[0], rel=1e-12)
    assert share < 0  # an outward torque (A < 0) slows the inspiral


class Identity:
    """Ridge coordinates that are theta itself (for likelihoods defined in phi)."""

    def phi(self, theta):
        return np.array(theta, float)

    def theta(self, phi):
        return np.array(phi, float)


def _gaussian(rng):
    widths = np.geomspace(1e-4, 1.0, 12)
    basis = np.linalg.qr(rng.normal(size=(12, 12)))[0]
    cov = (basis @ np.diag(widths**2) @ basis.T)[:11, :11]
    # n correlated with the others, marginal sd 1 (Schur complement cov: positive definite)
    link = rng.normal(size=11) * widths[:11]
    full = np.zeros((12, 12))
    full[:11, :11] = cov + np.outer(link, link)
    full[:11, 11] = full[11, :11] = link
    full[11, 11] = 1.0
    return full


def test_curvature_scale_rounds_the_ridge_and_keeps_its_units_at_an_edge():
    """For ln L = -sum (phi_i / s_i)^2 / 2 the Hessian in unit scale is diag(1 / s^2), so the
    round units are diag(s) (a scale not multiplied through, or the Hessian's square root
    instead of its inverse one, fails). With ln L = -inf just beyond phi_0 = 0.01 (a domain
    edge within the difference step) the given scale comes back unchanged instead of
    numpy's LinAlgError on a Hessian of NaN (a smoke-run n profile failed so)."""
    s = np.geomspace(0.1, 10.0, 11)
    lnl = lambda t: -0.5 * np.sum((t[:11] / s) ** 2)  # noqa: E731
    phi = np.zeros(12)
    out = curvature_scale(lnl, Identity(), phi, np.eye(11))
    np.testing.assert_allclose(np.abs(out) @ np.ones(11), s, rtol=1e-6)
    edge = lambda t: lnl(t) if t[0] < 0.01 else -np.inf  # noqa: E731
    scale = np.diag(np.full(11, 2.0))
    assert curvature_scale(edge, Identity(), phi, scale) is scale


def test_profile_of_a_correlated_gaussian_is_its_n_marginal_exponent():
    """For a Gaussian, the maximum over the other coordinates at fixed n is
    -(n - mean)^2 / (2 var_n), var_n the marginal variance, whatever the correlations and
    widths (here 1e-4 to 1): a walk that fits too loosely, profiles the wrong coordinate or
    uses the conditional variance fails; it ends by 'drop' above and 'range' below."""
    rng = np.random.default_rng(3)
    cov = _gaussian(rng)
    prec = np.linalg.inv(cov)
    mean = np.concatenate([rng.normal(size=11), [4.0]])
    lnl = lambda t: -0.5 * (t - mean) @ prec @ (t - mean)  # noqa: E731
    start = mean + np.sqrt(np.diag(cov)) * 0.5
    ridge = profile_n(lnl, Identity(), start, np.diag(np.sqrt(np.diag(cov)[:11])),
                      (0.5, 20.0), step=1.0, drop=8.0, max_evals=4000)
    expected = -0.5 * (ridge["n"] - 4.0) ** 2
    np.testing.assert_allclose(ridge["profile"], expected, atol=1e-3)
    assert ridge["stops"] == {"upper": "drop", "lower": "range"}
    assert ridge["n"].max() > 8.0 and ridge["n"].min() < 1.5


def test_profile_follows_a_curved_stiff_ridge():
    """ln L flat along x0 = 0.3 (n - 4)^2 with width 1e-3 across it: the refit at each n
    keeps the walk on the ridge, so the profile is the n term -(n - 4)^2 / 4.5 everywhere; a
    walk that only moved n (or refit too loosely) would fall by ~(0.3 dn^2 / 1e-3)^2 / 2,
    thousands. (The straight-line predictor only saves evaluations here; this does not test
    it.)"""

    def lnl(t):
        ridge_offset = (t[0] - 0.3 * (t[11] - 4.0) ** 2) / 1e-3
        return -0.5 * (ridge_offset**2 + np.sum(t[1:11] ** 2) + (t[11] - 4.0) ** 2 / 2.25)

    start = np.zeros(12)
    start[11] = 4.0
    ridge = profile_n(lnl, Identity(), start, np.eye(11), (0.0, 10.0), step=1.0, drop=20.0,
                      max_evals=4000)
    np.testing.assert_allclose(ridge["profile"], -(ridge["n"] - 4.0) ** 2 / 4.5, atol=1e-3)
    assert ridge["stops"] == {"upper": "range", "lower": "range"}
    assert ridge["n"].min() == pytest.approx(0.0) and ridge["n"].max() == pytest.approx(10.0)


def _sloped_ridge(n):
    """The maximiser at n of ``_trapped``'s ridge: the other coordinates move with n."""
    t = np.zeros(12)
    t[:11] = 0.5 * (n - 4.0) * np.linspace(-1.0, 1.0, 11)
    t[11] = n
    return t


TRAP = _sloped_ridge(4.0) + np.concatenate([np.full(11, 0.3), [0.0]])


def _trapped(t):
    """A Gaussian ridge along ``_sloped_ridge`` (profile -(n - 4)^2 / 2) and, at n = 4 off
    it, a narrow local maximum 3 below the ridge's top, where an optimiser started there
    stays."""
    ridge = -0.5 * (np.sum(((t - _sloped_ridge(t[11]))[:11] / 0.05) ** 2) + (t[11] - 4.0) ** 2)
    trap = -3.0 - 0.5 * np.sum(((t - TRAP) / 0.01) ** 2)
    return max(ridge, trap)


def test_a_dip_left_by_a_fit_stuck_off_the_ridge_is_fitted_again_from_the_chord():
    """The walk's point at n = 4 stopped in ``_trapped``'s local maximum, 3 below the ridge:
    refitted from the chord between its neighbours' maximisers (at n = 3 and 6) it reaches
    the ridge, at its own n. Fails if dips are not looked for or if the refit starts from
    the stuck point (it stays there)."""
    points = [(_sloped_ridge(n), _trapped(_sloped_ridge(n))) for n in (3.0, 6.0)]
    points.insert(1, (TRAP.copy(), _trapped(TRAP)))
    assert points[1][1] == pytest.approx(-3.0)
    out = mend_dips(_trapped, Identity(), points, np.eye(11) * 0.05, 0.0, max_evals=4000)
    assert [p[11] for p, _ in out] == [3.0, 4.0, 6.0]
    assert out[1][1] == pytest.approx(0.0, abs=1e-4)
    np.testing.assert_allclose(out[1][0], _sloped_ridge(4.0), atol=1e-3)
    assert out[0][1] == points[0][1] and out[2][1] == points[2][1]


def test_a_real_dip_of_the_profile_stays():
    """A profile with a real dip (2 below its neighbours' chord at n = 4, maximisers exact):
    no refit finds more, so the points come back as they were. A mend that smoothed the
    values, or moved a maximiser for no gain, fails."""

    def lnl(t):
        return -0.5 * np.sum(t[:11] ** 2) - 2.0 * np.exp(-(t[11] - 4.0) ** 2 / 0.1)

    points = []
    for n in (3.0, 4.0, 5.0):
        t = np.zeros(12)
        t[11] = n
        points.append((t, lnl(t)))
    out = mend_dips(lnl, Identity(), points, np.eye(11), 0.0, max_evals=4000)
    assert [v for _, v in out] == [v for _, v in points]
    for (p, _), (q, _) in zip(out, points):
        np.testing.assert_array_equal(p, q)


N_WALK = [1.0, 2.0, 3.0, 4.0, 5.0]


def test_verdict_narrows_its_threshold_by_the_fast_error():
    """A profile 1.95 below its maximum at n = 1, two 90% widths below the sampler's interval
    [2.9, 3.1]: flagged when the fast ln L is exact, not when its error is 0.05 (threshold 1.9:
    the exact drop may be 2.05), and no verdict at an error of 1 (threshold 0). A verdict that
    ignored the error, or added it, would flag the second; one that ignored it, the third."""
    prof, none = [-1.95, -5.0, 0.0, -5.0, -5.0], [{}] * 5
    exact = profile_verdict(N_WALK, prof, none, 2.9, 3.1, 2.0, 0.0)
    assert exact["flagged"] and exact["beyond_interval"] and exact["near_lo"] == 1.0
    off = profile_verdict(N_WALK, prof, none, 2.9, 3.1, 2.0, 0.05)
    assert off["checked"] and not off["flagged"] and off["near_lo"] == 3.0
    assert off["margin"] == pytest.approx(1.9)
    lost = profile_verdict(N_WALK, prof, none, 2.9, 3.1, 2.0, 1.0)
    assert not lost["checked"] and not lost["flagged"]


def test_verdict_flags_a_box_that_cuts_the_ridge_near_its_maximum():
    """Within a wide sampler interval (n in [1.5, 3.5]) the profile is 0.5 below its maximum at
    n = 2, where its maximiser lies beyond z8's bound: flagged as a box cut naming that point,
    though the interval test passes. A maximiser outside the box only where the profile is 5
    below (n = 5) is no cut. A verdict that ignored the box, or looked at every point, fails."""
    prof = [-5.0, -0.5, 0.0, -5.0, -5.0]
    z8 = {"z8": (-9.28, -8.0, 8.0)}
    cut = profile_verdict(N_WALK, prof, [{}, z8, {}, {}, {"z1": (9.0, -8.0, 8.0)}], 1.5, 3.5,
                          2.0, 0.01)
    assert cut["flagged"] and not cut["beyond_interval"]
    assert cut["box_cut"] == {"n": 2.0, "drop": 0.5, "outside": z8}
    assert describe_cut(cut["box_cut"]) == ("n = 2.000 (0.5 below the profile's maximum): "
                                            "z8 = -9.28 (box [-8, 8])")
    far = profile_verdict(N_WALK, prof, [{}, {}, {}, {}, {"z1": (9.0, -8.0, 8.0)}], 1.5, 3.5,
                          2.0, 0.01)
    assert not far["flagged"] and far["box_cut"] is None and describe_cut(None) == "none"

"""The compiled rslice move (emrigas.rslice) on a real fast ln L against a quadrature of the
same ln L: a posterior in D_L along a whitened column and Phi0 over its full circle, sampled
periodically with the peak on the seam (ln L has two equal peaks there, Phi0 and Phi0 + pi:
the phase enters as 2 Phi0)."""

import numpy as np
import pytest
import yaml
from scipy.integrate import trapezoid

from emrigas.constants import YRSID_SI
from emrigas.likelihood import case_likelihood
from emrigas.parameters import INDEX, TWO_PI
from emrigas.rslice import CompiledRSlice
from emrigas.sampling import Box, Posterior, run, weights_of
from emrigas.torques import TorqueModel
from emrigas.trajectory import integrate_inspiral, tolerances

WAVEFORM = {"dt_s": 2.0, "noise_curve": "scird", "taper": 1.0e-4, "plunge_window_s": 100.0,
            "plunge_ramp_s": 200.0}
PHI0, D_L = INDEX["Phi0"], INDEX["D_L"]


@pytest.fixture(scope="module")
def problem(root, teukolsky):
    """The test config's short_powerlaw case (1.8 days to its plunge) at SNR 20, and a box:
    z along D_L (a column of 0.05 Gpc per unit z, z in [-6, 6]) and Phi0 over [Phi0 - 0.04,
    Phi0 - 0.04 + 2 pi], the other ten parameters held at the injection."""
    cfg = yaml.safe_load((root / "config/test.yaml").read_text())
    case, traj = cfg["cases"]["short_powerlaw"], cfg["trajectory"]
    inspiral = integrate_inspiral(case["M1"], case["q"], case["a"], case["r0"], case["Phi0"],
                                  case["T_obs"] * YRSID_SI, teukolsky,
                                  TorqueModel.power_law(-8.58e-5, 4.0), **tolerances(traj)).dense
    unit = case_likelihood(case, inspiral, 1.0, teukolsky, traj, WAVEFORM, (-8.58e-5, 4.0))
    d_l = np.sqrt(unit.fast.data.dd) / 20.0
    like = case_likelihood(case, inspiral, d_l, teukolsky, traj, WAVEFORM, (-8.58e-5, 4.0))
    center = like.theta_injection.copy()
    basis = np.zeros((12, 1))
    basis[D_L, 0] = 0.05 * d_l
    lo = center[PHI0] - 0.04
    box = Box(center, basis, (D_L,), (PHI0,), np.array([-6.0, lo]), np.array([6.0, lo + TWO_PI]),
              np.array([False, True]), np.array([False, True]))
    return like, box


def _quadrature(post):
    """ln Z = ln (int L dx / box volume) by the trapezoid rule on a grid fine enough for the
    peaks (Phi0 to 1/12 of their width), where ln L is within 40 of its maximum; and the
    posterior mean of z and the mass within pi/2 of the injected Phi0."""
    phi_c = post.box.center[PHI0]
    lo = post.box.lower[1]
    # the whole circle, coarsely, to show ln L is negligible away from the two peaks
    circle = lo + np.linspace(0.0, TWO_PI, 4001)[:-1]
    coarse = np.array([post.loglike(np.array([0.0, p])) for p in circle])
    near = np.minimum(np.abs((circle - phi_c + np.pi / 2) % np.pi - np.pi / 2), 1.0)
    assert coarse[near > 0.3].max() < coarse.max() - 40.0
    z = np.linspace(-6.0, 6.0, 121)
    total, mean_z = [], []
    for peak in (phi_c, phi_c + np.pi):
        phi = peak + np.linspace(-0.3, 0.3, 301)
        lnl = np.array([[post.loglike(np.array([zz, lo + (p - lo) % TWO_PI])) for p in phi]
                        for zz in z])
        total.append(lnl)
    ref = max(t.max() for t in total)
    masses = []
    for lnl in total:
        dens = np.exp(lnl - ref)
        masses.append(trapezoid(trapezoid(dens, dx=0.6 / 300, axis=1), z))
        mean_z.append(trapezoid(z * trapezoid(dens, dx=0.6 / 300, axis=1), z))
    mass = sum(masses)
    ln_z = ref + np.log(mass) - (np.log(12.0) + np.log(TWO_PI))
    return ln_z, sum(mean_z) / mass, masses[0] / mass


def _check(res, box, ln_z, mean_z, share):
    w = weights_of(res)
    x = res["samples"]
    assert abs(res["logz"][-1] - ln_z) < 3.0 * res["logzerr"][-1], (res["logz"][-1], ln_z)
    sd_z = np.sqrt(w @ (x[:, 0] - w @ x[:, 0]) ** 2)
    n_eff = 1.0 / np.sum(w**2)
    assert abs(w @ x[:, 0] - mean_z) < 4.0 * sd_z / np.sqrt(n_eff), (w @ x[:, 0], mean_z)
    near_main = np.abs((x[:, 1] - box.center[PHI0] + np.pi) % TWO_PI - np.pi) < np.pi / 2
    assert abs(w @ near_main - share) < 0.1, (w @ near_main, share)


@pytest.mark.slow
def test_compiled_move_gives_the_quadratures_evidence_and_both_peaks(problem, tmp_path,
                                                                     monkeypatch):
    """Nested sampling with the compiled move (as ``sampling.run`` sets it up) reproduces the
    quadrature's ln Z within 3 of its errors, the posterior mean of z, and an equal share of
    the two Phi0 peaks, one of which straddles the box's seam; then again with the switch to
    doubling at the first expansion (``max_expand`` = 0: the first such move finishes in
    dynesty's doubling code, and dynesty's own move takes every later one). Fails if the
    periodic shift is not undone (the mass at the seam is lost or doubled: the slice then
    shrinks onto its start), if the box transform or the limits differ from
    ``Posterior.loglike``, or if the slice's stepping out, shrinkage or acceptance is biased
    (one-sided stepping out moves the peaks' shares to 0.61); the count of compiled moves
    shows the runs used them."""
    import dynesty

    like, box = problem
    post = Posterior(like.fast, box)
    assert post.compiled and box.periodic == [1]
    moves = []
    original = CompiledRSlice.sample

    def counted(args):
        moves.append(1)
        return original(args)

    monkeypatch.setattr(CompiledRSlice, "sample", staticmethod(counted))
    expect = _quadrature(post)
    settings = {"nlive": 300, "bound": "multi", "sample": "rslice", "walks": 8, "dlogz": 0.05}
    res, _ = run(post, settings, str(tmp_path / "ck.pkl"), seed=3)
    assert len(moves) > 1000
    _check(res, box, *expect)
    moves.clear()
    sampler = dynesty.NestedSampler(
        post.loglike, post.prior_transform, 2, nlive=300, bound="multi", periodic=box.periodic,
        sample=CompiledRSlice(problem=post, slices=8, max_expand=0),
        rstate=np.random.default_rng(4))
    sampler.run_nested(dlogz=0.05, print_progress=False)
    assert len(moves) > 1000
    _check(sampler.results, box, *expect)


@pytest.mark.parametrize("max_expand", [1000, 0])
def test_a_move_returns_a_consistent_point_above_the_bound(problem, max_expand):
    """One move from a point near the peak, done in compiled code (max_expand 1000) or
    handed to dynesty's doubling after its first slice (0): the point it returns lies above
    ln L*, its v is the prior transform of its u and its ln L is what ``Posterior.loglike``
    gives there, to the last bit. Fails if the hand-over continues from the wrong point or
    returns the compiled part's ln L for a point that moved on, if the periodic coordinate
    is returned shifted, or if a call count is lost (dynesty's ncalls must cover three calls a
    slice at least, and the fast ln L's own count grow by at most as many)."""
    from dynesty.internal_samplers import SamplerArgument

    like, box = problem
    post = Posterior(like.fast, box)
    move = CompiledRSlice(problem=post, slices=8, max_expand=max_expand, ndim=2, periodic=[1])
    u0 = np.array([0.5, 0.04 / TWO_PI])
    lnl0 = post.loglike(post.prior_transform(u0))
    calls0 = like.fast.n_calls
    out = move.sample(SamplerArgument(u=u0, loglstar=lnl0 - 3.0, axes=0.05 * np.eye(2), scale=1.0,
                                      prior_transform=post.prior_transform,
                                      loglikelihood=post.loglike,
                                      rseed=np.random.SeedSequence(11),
                                      kwargs=move.sampler_kwargs))
    made = like.fast.n_calls - calls0
    assert out.logl > lnl0 - 3.0
    assert np.array_equal(out.v, post.prior_transform(out.u))
    assert np.all((out.u > 0) & (out.u < 1))
    assert out.logl == post.loglike(out.v)
    assert out.ncalls >= 8 * 3  # two ends and one proposal at least, per slice
    assert 3 <= made <= out.ncalls
    assert out.tuning_info["expansion_warning_set"] == (max_expand == 0)


def test_compiled_support_test_is_box_contains():
    """``in_support`` on ``support_args(box)`` decides as ``Box.contains`` at 20000 points
    scattered over and beyond a box with ten whitened coordinates (a random correlated
    basis), a direct azimuth over its full circle (points moved by whole turns) and a direct
    cos theta_K cut by its limit, with limits on the whitened azimuths. Fails if the inverse
    is applied transposed (the mutation run), the azimuth is not wrapped into the box's
    period, or the direct coordinates' bounds are taken in the wrong order."""
    from emrigas.rslice import in_support, support_args
    from emrigas.sampling import initial_box

    rng = np.random.default_rng(8)
    limits = {"cos_theta_S": (-1.0, 1.0), "cos_theta_K": (-1.0, 1.0), "D_L": (0.0, np.inf),
              "phi_K": (0.0, TWO_PI)}
    spec = {"default_width_sigma": 3.0, "phi_K": [1.0, 1.0 + TWO_PI], "cos_theta_K": [0.4, 1.2]}
    mu = np.array([13.8, 6.9, 0.9, 15.0, 1.0, 3.0, 0.3, 2.0, 0.8, 1.0, 1e-5, 4.0])
    white = [i for i in range(12) if i not in (INDEX["phi_K"], INDEX["cos_theta_K"])]
    basis = np.zeros((12, 10))
    basis[white] = rng.standard_normal((10, 10)) * 0.1 + np.eye(10) * 0.3
    box = initial_box(mu, basis, white, spec, limits)
    assert box.periodic == [11]
    support = support_args(box)
    mid, half = 0.5 * (box.lower + box.upper), 0.5 * (box.upper - box.lower)
    x = mid + half * rng.uniform(-1.3, 1.3, (20000, box.lower.size))
    theta = box.theta(x)
    theta[:, INDEX["phi_K"]] += TWO_PI * rng.integers(-2, 3, 20000)
    fast = np.array([in_support(t, support) for t in theta])
    slow = np.array([box.contains(t) for t in theta])
    assert np.array_equal(fast, slow), np.flatnonzero(fast != slow)[:5]
    assert 0.02 < fast.mean() < 0.5  # both answers are tested

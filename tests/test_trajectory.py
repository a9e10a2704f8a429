"""Inspiral integration (docs/physics.md section 4) against independent references."""

import numpy as np
import pytest
from scipy.integrate import quad

from emrigas.constants import MTSUN_SI, YRSID_SI
from emrigas.fluxes import FluxModel
from emrigas.orbits import dL_dr, omega_phi, r_isco
from emrigas.torques import TorqueModel
from emrigas.trajectory import integrate_inspiral, run_case


def _case(paper_config, name):
    return paper_config["cases"][name]


def test_time_and_phase_match_radial_quadrature(teukolsky):
    """Exact-vs-fast: t_plunge and Phi_phi from DOP853 equal the quadratures
    t = int dL/dr / |Ldot| dr and Phi = int Omega dL/dr / |Ldot| dr from r_stop to r0."""
    m1, q, a, r0 = 1e6, 1e-3, 0.9, 8.0
    torque = TorqueModel.power_law(2e-4, 4.0)
    ins = integrate_inspiral(m1, q, a, r0, 0.0, 10 * YRSID_SI, teukolsky, torque)
    assert ins.plunged

    def ldot(r):
        return -q * teukolsky.edot(a, r) / omega_phi(a, r) + torque.ldot(a, r, q)[0]

    kw = dict(epsabs=0, epsrel=1e-13, limit=400)
    t_q = quad(lambda r: -dL_dr(a, r) / ldot(r), ins.r_stop, r0, **kw)[0]
    phi_q = quad(lambda r: -omega_phi(a, r) * dL_dr(a, r) / ldot(r), ins.r_stop, r0, **kw)[0]
    assert ins.t_end_s / (m1 * MTSUN_SI) == pytest.approx(t_q, rel=1e-9)
    assert ins.phi_end == pytest.approx(phi_q, abs=1e-3)


def test_dense_output_matches_stepping_to_each_time(teukolsky):
    """r(t), Phi(t) on a grid from dense output equal integrations stopped at those times."""
    m1, q, a, r0 = 1e6, 1e-3, 0.7, 9.0
    grid = np.linspace(0, 0.01 * YRSID_SI, 7)
    tight = dict(rtol=1e-13, atol_r=1e-14, atol_phi=1e-9)  # so the check is of the interpolant
    ins = integrate_inspiral(m1, q, a, r0, 1.0, grid[-1], teukolsky, TorqueModel.none(),
                             t_out_s=grid, **tight)
    for t, r, p in zip(grid[1:], ins.r[1:], ins.phi_phi[1:]):
        ref = integrate_inspiral(m1, q, a, r0, 1.0, t, teukolsky, TorqueModel.none(), **tight)
        assert r == pytest.approx(ref.r_end, rel=1e-11)
        assert p == pytest.approx(ref.phi_end, abs=1e-6)


def test_case1_phase_converged_under_tighter_tolerance(teukolsky, paper_config):
    """Case 1's 4-year inspiral: Phi_phi changes by <= 1e-3 rad when all tolerances shrink 10x."""
    case = _case(paper_config, "case1")
    traj = paper_config["trajectory"]
    tight = dict(traj, rtol=traj["rtol"] / 10, atol_r=traj["atol_r"] / 10,
                 atol_phi=traj["atol_phi"] / 10)
    torque = TorqueModel.type_I(case["Sigma0"], case["Mach"], case["M1"])
    base = run_case(case, teukolsky, torque, traj, output_dt_s=86400.0)
    fine = run_case(case, teukolsky, torque, tight, output_dt_s=86400.0)
    n = min(np.isfinite(base.r).sum(), np.isfinite(fine.r).sum())
    assert np.max(np.abs(base.phi_phi[:n] - fine.phi_phi[:n])) <= 1e-3
    assert abs(base.phi_end - fine.phi_end) <= 1e-3


def test_torque_sign_changes_time_to_plunge(teukolsky):
    """A > 0 (inward) shortens the inspiral and A < 0 (outward) lengthens it (Eq. 6)."""
    args = (1e6, 1e-3, 0.9, 10.0, 0.0, 5 * YRSID_SI, teukolsky)
    t = {amp: integrate_inspiral(*args, TorqueModel.power_law(amp, 4.0)).t_end_s
         for amp in (-1e-4, 0.0, 1e-4)}
    assert t[1e-4] < t[0.0] < t[-1e-4]


def test_newtonian_quadrupole_limit():
    """Far from the hole with the PN flux, t(r0 -> r) approaches the Peters (1964) result
    t = 5 (r0^4 - r^4) / (256 q) to O(1/r) corrections."""
    m1, q, r0 = 1e6, 1e-3, 2000.0
    t_obs = 5 * (r0**4 - 1900.0**4) / (256 * q) * m1 * MTSUN_SI
    ins = integrate_inspiral(m1, q, 0.0, r0, 0.0, t_obs, FluxModel.pn(), TorqueModel.none())
    assert ins.r_end == pytest.approx(1900.0, rel=1e-3)


def test_stops_just_outside_isco(teukolsky):
    """The inspiral stops at r_isco + stop_offset and records that it plunged."""
    ins = integrate_inspiral(1e6, 1e-3, 0.9, 5.0, 0.0, 10 * YRSID_SI, teukolsky,
                             TorqueModel.none(), stop_offset=1e-3)
    assert ins.plunged
    assert ins.r_end == pytest.approx(r_isco(0.9) + 1e-3, abs=1e-9)
    with pytest.raises(ValueError, match="must exceed"):
        integrate_inspiral(1e6, 1e-3, 0.9, 2.3, 0.0, 1.0, teukolsky, TorqueModel.none())


@pytest.mark.parametrize("name", ["case1", "case2", "case3"])
def test_paper_vacuum_inspirals_plunge_near_T_obs(teukolsky, paper_config, name):
    """Table I's r0 was chosen so that the secondary plunges at the end of T_obs: the vacuum
    Teukolsky inspiral reaches the ISCO at t_plunge / T_obs in [0.98, 1.002]."""
    case = _case(paper_config, name)
    ins = run_case(case, teukolsky, TorqueModel.none(), paper_config["trajectory"],
                   output_dt_s=86400.0, until_plunge=True)
    assert ins.plunged
    assert 0.98 <= ins.t_end_s / (case["T_obs"] * YRSID_SI) <= 1.002


def test_stored_inspiral_gives_the_same_waveform_as_integrating_again(teukolsky, paper_config,
                                                                      tmp_path):
    """trajectory.nc stores the integrator's steps with their dense-output coefficients. Read
    back, they give r and Phi_phi at the waveform's full-rate times exactly (to round-off) as
    an integration with those output times, so the waveform made from the stored inspiral is
    the one made by integrating again; a stored hourly grid interpolated instead would be off
    by ~1e-3 rad in phase."""
    from emrigas.injection import channels
    from emrigas.io import write_netcdf
    from emrigas.trajectory import dense_from_dataset, inspiral_dataset
    import xarray as xr

    case = dict(paper_config["cases"]["case2"], torque={"source": "power_law", "A": -8.6e-5,
                                                        "n": 4.0})
    torque = TorqueModel.power_law(-8.6e-5, 4.0)
    traj = paper_config["trajectory"]
    stored = run_case(case, teukolsky, torque, traj)
    write_netcdf(inspiral_dataset(stored, case, teukolsky, torque), tmp_path / "t.nc")
    with xr.open_dataset(tmp_path / "t.nc") as ds:
        dense = dense_from_dataset(ds)
    grid = np.arange(0.0, case["T_obs"] * YRSID_SI, 10.0)
    again = integrate_inspiral(case["M1"], case["q"], case["a"], case["r0"], case["Phi0"],
                               case["T_obs"] * YRSID_SI, teukolsky, torque, t_out_s=grid,
                               rtol=traj["rtol"], atol_r=traj["atol_r"],
                               atol_phi=traj["atol_phi"], stop_offset=traj["stop_offset"])
    r, phi = dense(grid)
    ok = np.isfinite(again.r)
    assert np.array_equal(np.isfinite(r), ok)
    assert np.max(np.abs(r[ok] - again.r[ok])) <= 1e-13
    assert np.max(np.abs(phi[ok] - again.phi_phi[ok])) <= 1e-9
    _, h1, _ = channels(case, dense, 1.0, 10.0)
    _, g1, _ = channels(case, again.dense, 1.0, 10.0)
    assert np.max(np.abs(h1 - g1)) <= 1e-12 * np.max(np.abs(g1))
    # and its slopes are the right-hand side's dr/dt
    from emrigas.trajectory import drdt
    t = grid[ok][::50000]
    rdot, _ = dense.rates(t)
    expect = drdt(dense(t)[0], case["a"], case["q"], teukolsky, torque) / (case["M1"] * MTSUN_SI)
    assert np.allclose(rdot, expect, rtol=1e-8)


@pytest.mark.parametrize("bad", [{"m1_msun": np.nan}, {"r0": np.inf}, {"q": -1e-3}, {"a": 1.2}])
def test_non_finite_or_unphysical_inputs_fail_at_once(teukolsky, bad):
    """NaN or unphysical inputs raise ValueError before any step (the issue's M1 = NaN ran
    1e6 steps and wrote t_end = nan)."""
    args = dict(m1_msun=1e6, q=1e-3, a=0.9, r0=10.0, phi0=0.0, t_obs_s=1e6)
    args.update(bad)
    with pytest.raises(ValueError, match="inspiral input"):
        integrate_inspiral(args["m1_msun"], args["q"], args["a"], args["r0"], args["phi0"],
                           args["t_obs_s"], teukolsky, TorqueModel.none())

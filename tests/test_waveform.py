"""AAK waveform with the long-wavelength LISA response (docs/physics.md section 6) and SNRs (s. 7).

Partial coverage of the waveform issue: the response, the exact FFT SNR and the envelope SNR.
"""

import math

import numpy as np
import pytest

from emrigas.constants import YRSID_SI
from emrigas.inner_products import snr_envelope, snr_fft
from emrigas.noise import NoiseModel, galactic_confusion, psd, psd_scird
from emrigas.waveform import (_antenna, aak_waveform, cos_sin, envelope_power,
                              pattern_functions)

ANGLES = (1.1, 0.7, 2.0, 4.0)  # theta_S, phi_S, theta_K, phi_K
SCIRD = NoiseModel("scird")


def test_table_cos_sin_equals_the_library_s_to_its_stated_error():
    """``cos_sin`` (a table of 1024 angles per turn and the angle addition) against numpy's
    cos and sin at 20000 arguments spread over |x| < 1e-3, 10, 1e3 and 2e6 rad (the phases it
    takes: differences of phases, LISA's orbital phase, whole GW phases), at the table's
    steps and half-way between them, and of both signs: within 1e-15 + 3e-16 |x|. Fails with
    the table's index off by one (errors ~6e-3), a sign wrong in the angle addition (~6e-3
    half-way), or a Taylor term left out (5e-9 for d^3 / 6, 4e-12 for d^4 / 24); not with
    the remainder taken from the step below instead of the nearest (the series still holds
    to 7e-17 over a whole step)."""
    rng = np.random.default_rng(5)
    steps = 2 * np.pi * np.arange(-2048, 2049) / 1024
    x = np.concatenate([steps, steps + np.pi / 1024 * (1 - 1e-12)]
                       + [rng.uniform(-s, s, 4000) for s in (1e-3, 10.0, 1e3, 2e6)])
    got = np.array([cos_sin(v) for v in x])
    tol = 1e-15 + 3e-16 * np.abs(x)
    assert np.all(np.abs(got[:, 0] - np.cos(x)) <= tol)
    assert np.all(np.abs(got[:, 1] - np.sin(x)) <= tol)


def test_amplitude_newtonian_scaling():
    """Amp = (M1 Omega)^{2/3} M2 / D: the envelope power scales as f^{4/3} / D^2 (a = 0, large r)."""
    t = np.zeros(2)
    r = np.array([400.0, 100.0])  # Omega ratio 8 -> f^{4/3} ratio 16
    e1, f1 = envelope_power(t, r, 0.0, 1e6, 10.0, 1.0, *ANGLES)
    e2, _ = envelope_power(t, r, 0.0, 1e6, 10.0, 2.0, *ANGLES)
    assert f1[1] / f1[0] == pytest.approx(8.0, rel=1e-12)
    assert e1[1] / e1[0] == pytest.approx(16.0, rel=1e-12)
    assert e2 / e1 == pytest.approx(0.25, rel=1e-12)


def test_one_year_modulation():
    """Antenna patterns and Doppler phase repeat after one sidereal year and vary within it."""
    f0 = np.array(_antenna(0.3e7, *ANGLES))
    assert np.allclose(np.array(_antenna(0.3e7 + YRSID_SI, *ANGLES)), f0, atol=1e-12)
    assert not np.allclose(np.array(_antenna(0.3e7 + 0.5 * YRSID_SI, *ANGLES)), f0, atol=1e-3)
    t = np.array([1e6, 1e6 + YRSID_SI, 1e6 + 0.5 * YRSID_SI])
    r = np.full(3, 10.0)
    phi = np.full(3, 0.4)
    h1, h2 = aak_waveform(t, r, phi, 0.5, 1e6, 10.0, 1.0, *ANGLES)
    assert h1[1] == pytest.approx(h1[0], rel=1e-9) and h2[1] == pytest.approx(h2[0], rel=1e-9)
    assert abs(h1[2] - h1[0]) > 1e-3 * abs(h1[0])


@pytest.mark.parametrize("cos_d, psi", [(0.3, 0.2), (-0.8, 1.3), (0.0, 2.9)])
def test_channel_II_is_channel_I_rotated_by_pi_over_4(cos_d, psi):
    """With phi_d -> phi_d - pi/4 the two channels form a quadrature pair in 2 phi_d, so
    F+_I^2 + F+_II^2 = ((1 + cos^2)/2 cos 2psi)^2 + (cos sin 2psi)^2 for every phi_d."""
    expect = (0.5 * (1 + cos_d**2) * math.cos(2 * psi)) ** 2 + (cos_d * math.sin(2 * psi)) ** 2
    for phi_d in np.linspace(0, 2 * math.pi, 13):
        fp1, _ = pattern_functions(cos_d, phi_d, psi)
        fp2, _ = pattern_functions(cos_d, phi_d - math.pi / 4, psi)
        assert fp1**2 + fp2**2 == pytest.approx(expect, abs=1e-12)


def test_face_on_and_edge_on_polarisation_limits():
    """Face-on (L along n): |A+| = |Ax| = 4 Amp, circular polarisation, so each channel's power
    is 12 Amp^2 (F+^2 + Fx^2) and flipping L -> -L changes nothing; edge-on (L.n = 0): Ax = 0,
    so the strain vanishes where cos Psi does."""
    from emrigas.constants import GPC_S, MTSUN_SI

    theta_s, phi_s = 1.0, 0.5
    t = np.linspace(0, 2e7, 9)
    r = np.full(t.size, 12.0)
    e_face, _ = envelope_power(t, r, 0.3, 1e6, 10.0, 1.0, theta_s, phi_s, theta_s, phi_s)
    amp = (1.0 / (12.0**1.5 + 0.3)) ** (2 / 3) * 10.0 * MTSUN_SI / GPC_S
    for i, ti in enumerate(t):
        fp1, fx1, fp2, fx2 = _antenna(ti, theta_s, phi_s, theta_s, phi_s)
        assert e_face[i] == pytest.approx(12 * amp**2 * (fp1**2 + fx1**2 + fp2**2 + fx2**2),
                                          rel=1e-12)
    e_flip, _ = envelope_power(t, r, 0.3, 1e6, 10.0, 1.0, theta_s, phi_s, math.pi - theta_s,
                               phi_s + math.pi)
    assert np.allclose(e_flip, e_face, rtol=1e-10)
    th_k = theta_s + math.pi / 2  # spin perpendicular to the line of sight: L.n = 0
    phi = np.array([0.0, math.pi / 4])  # Psi ~ 0 and ~ pi/2 at t = 0 (tiny Doppler phase far out)
    h1, _ = aak_waveform(np.zeros(2), np.full(2, 1e4), phi, 0.0, 1e6, 10.0, 1.0,
                         theta_s, phi_s, th_k, phi_s)
    assert abs(h1[1]) < 1e-3 * abs(h1[0])


@pytest.mark.parametrize("f, scird, reddened", [
    (1e-4, 2.0942940081236043e-33, 2.1134943664538263e-33),
    (3e-3, 2.7874943469338337e-40, 3.0589963193797997e-40),
    (2e-2, 1.969263220903653e-40, 2.0188045874526025e-40)])
def test_noise_curves_at_literal_values(f, scird, reddened):
    """SciRD and its reddened variant (docs/physics.md section 7) at three frequencies, values
    computed separately from the printed formulas (a wrong exponent in a reddening factor or
    in the acceleration term's 1/f^4 changes them by far more than 1e-12)."""
    assert psd_scird(f, False) == pytest.approx(scird, rel=1e-12)
    assert psd(np.array([f]), "scird_reddened")[0] == pytest.approx(reddened, rel=1e-12)


@pytest.mark.parametrize("f, t_obs_yr, value", [
    (1e-3, 1.0, 8.543835270839319e-38), (1e-3, 4.0, 6.65419132799361e-38),
    (2e-3, 0.2, 1.3902825645845068e-38)])
def test_galactic_confusion_at_literal_values(f, t_obs_yr, value):
    """The Karnesis et al. (2021) SNR-7 fit at chosen f and T_obs, computed separately (a wrong
    knee scaling with T_obs or amplitude fails)."""
    assert galactic_confusion(f, t_obs_yr) == pytest.approx(value, rel=1e-12)
    total = NoiseModel("scird", True, t_obs_yr * YRSID_SI).psd(np.array([f]))[0]
    assert total == pytest.approx(value + psd_scird(f, False), rel=1e-12)
    with pytest.raises(ValueError, match="noise.curve"):
        psd(np.array([f]), "nope")


def _response_as_printed(t, theta_s, phi_s, theta_k, phi_k, phi_orb, m1, m2, d_gpc, r, a):
    """docs/physics.md section 6 written out term by term with atan2, as printed (the
    independent reference for the package's algebraic form)."""
    from emrigas.constants import AU_S, GPC_S, MTSUN_SI

    s3 = math.sqrt(3.0)
    om_si = 1.0 / (r**1.5 + a) / (m1 * MTSUN_SI)
    amp = (m1 * MTSUN_SI * om_si) ** (2 / 3) * m2 * MTSUN_SI / (d_gpc * GPC_S)
    ln = (math.cos(theta_s) * math.cos(theta_k)
          + math.sin(theta_s) * math.sin(theta_k) * math.cos(phi_k - phi_s))
    f_gw = om_si / math.pi
    phibar = 2 * math.pi * t / YRSID_SI
    psi_big = 2 * phi_orb + 2 * math.pi * f_gw * AU_S * math.sin(theta_s) * math.cos(phibar - phi_s)
    a_plus = 2 * amp * (1 + ln**2) * math.cos(psi_big)
    a_cross = -4 * amp * ln * math.sin(psi_big)
    cos_d = 0.5 * math.cos(theta_s) - 0.5 * s3 * math.sin(theta_s) * math.cos(phibar - phi_s)
    phi_d = phibar + math.atan2(0.5 * s3 * math.cos(theta_s)
                                + 0.5 * math.sin(theta_s) * math.cos(phibar - phi_s),
                                math.sin(theta_s) * math.sin(phibar - phi_s))
    up = (0.5 * math.cos(theta_k) - 0.5 * s3 * math.sin(theta_k) * math.cos(phibar - phi_k)
          - cos_d * (math.cos(theta_k) * math.cos(theta_s)
                     + math.sin(theta_k) * math.sin(theta_s) * math.cos(phi_k - phi_s)))
    dn = (0.5 * math.sin(theta_k) * math.sin(theta_s) * math.sin(phi_k - phi_s)
          - 0.5 * s3 * math.cos(phibar) * (math.cos(theta_k) * math.sin(theta_s) * math.sin(phi_s)
                                           - math.cos(theta_s) * math.sin(theta_k) * math.sin(phi_k))
          - 0.5 * s3 * math.sin(phibar) * (math.cos(theta_s) * math.sin(theta_k) * math.cos(phi_k)
                                           - math.cos(theta_k) * math.sin(theta_s) * math.cos(phi_s)))
    psi = math.atan2(up, dn)
    out = []
    for pd in (phi_d, phi_d - math.pi / 4):
        fp = 0.5 * (1 + cos_d**2) * math.cos(2 * pd) * math.cos(2 * psi) - cos_d * math.sin(2 * pd) * math.sin(2 * psi)
        fx = 0.5 * (1 + cos_d**2) * math.cos(2 * pd) * math.sin(2 * psi) + cos_d * math.sin(2 * pd) * math.cos(2 * psi)
        out.append(0.5 * s3 * (fp * a_plus + fx * a_cross))
    return out


@pytest.mark.parametrize("angles", [(1.88, 1.43, 3.059, 1.59), (2.85, 2.30, 0.95, 1.84),
                                    (0.54, 0.39, 0.04, 5.67), (1.1, 5.0, 2.0, 0.3)])
def test_waveform_equals_the_printed_response(angles):
    """The AAK channels at 40 times of a year equal the printed formulas (handedness
    included: the sign of A_x, the channel II rotation -pi/4, the Doppler phase), to 1e-9
    relative, for the paper's three geometries and one more."""
    m1, m2, d, a = 1e6, 10.0, 1.0, 0.9
    t = np.linspace(0.0, YRSID_SI, 40)
    r = np.linspace(12.0, 8.0, 40)
    phi = np.linspace(0.3, 5e4, 40)
    h1, h2 = aak_waveform(t, r, phi, a, m1, m2, d, *angles)
    ref = np.array([_response_as_printed(ti, *angles, p, m1, m2, d, ri, a)
                    for ti, ri, p in zip(t, r, phi)])
    scale = np.max(np.abs(ref))
    assert np.max(np.abs(h1 - ref[:, 0])) < 1e-9 * scale
    assert np.max(np.abs(h2 - ref[:, 1])) < 1e-9 * scale


def test_envelope_snr_matches_exact_fft_for_monochromatic_signal():
    """For a slowly modulated, nearly monochromatic signal, the envelope SNR equals the exact
    FFT SNR of the full-rate channels (< 0.5%)."""
    dt, n = 10.0, 2**20
    t = np.arange(n) * dt
    r = np.full(n, 20.0)
    a, m1, m2 = 0.5, 1e6, 10.0
    om = 1.0 / (20.0**1.5 + a)
    phi = om * t / (m1 * 4.925490947641267e-06)
    h = aak_waveform(t, r, phi, a, m1, m2, 1.0, *ANGLES)
    tc = np.linspace(0, t[-1], 4001)
    e, f = envelope_power(tc, np.full(tc.size, 20.0), a, m1, m2, 1.0, *ANGLES)
    assert snr_envelope(tc, e, f, SCIRD) == pytest.approx(snr_fft(h, dt, SCIRD), rel=5e-3)


def test_case2_envelope_snr_within_one_percent_of_fft(paper_config, teukolsky):
    """Paper case 2 (0.2 yr, 10 s cadence, 6.3e5 samples per channel): the envelope SNR on
    20001 nodes agrees with the exact FFT SNR within 1% (the contract of the fast SNR), and
    the channels at the calibrated distance have exactly the target SNR."""
    from emrigas.injection import calibrate_distance, channels
    from emrigas.torques import TorqueModel
    from emrigas.trajectory import run_case

    case = paper_config["cases"]["case2"]
    inspiral = run_case(case, teukolsky, TorqueModel.power_law(-8.6e-5, 4.0),
                        paper_config["trajectory"]).dense
    cal = calibrate_distance(case, inspiral, 10.0, SCIRD)
    assert cal["snr_exact"] == pytest.approx(case["snr"], rel=1e-12)
    assert cal["snr_envelope"] == pytest.approx(cal["snr_exact"], rel=0.01)
    _, h1, h2 = channels(case, inspiral, cal["D_L_Gpc"], 10.0)
    assert snr_fft((h1, h2), 10.0, SCIRD) == pytest.approx(case["snr"], rel=1e-9)


def test_command_line_snr_and_waveform(root, tmp_path):
    """`python -m emrigas snr|waveform` on the test config, with a --set override; a bad
    override exits with status 2 and names the key."""
    import json
    import subprocess
    import sys

    import xarray as xr

    base = [sys.executable, "-m", "emrigas"]
    args = ["--config", str(root / "config/test.yaml"), "--case", "short_type_II",
            "--set", "waveform.dt_s=30"]
    res = subprocess.run(base + ["snr"] + args, capture_output=True, text=True, check=True)
    out = json.loads(res.stdout)
    assert out["snr_exact"] == pytest.approx(50.0) and out["D_L_Gpc"] > 0
    res = subprocess.run(base + ["waveform"] + args + ["--out", str(tmp_path / "w.nc")],
                         capture_output=True, text=True, check=True)
    with xr.open_dataset(tmp_path / "w.nc") as ds:
        assert ds.attrs["D_L_Gpc"] == pytest.approx(out["D_L_Gpc"], rel=1e-12)
        assert snr_fft((ds["h_I"].values.astype(float), ds["h_II"].values.astype(float)),
                       30.0, SCIRD) == pytest.approx(50.0, rel=1e-5)
    bad = subprocess.run(base + ["snr"] + args + ["--set", "a=1.2"], capture_output=True,
                         text=True)
    assert bad.returncode == 2 and "cases.short_type_II.a" in bad.stderr

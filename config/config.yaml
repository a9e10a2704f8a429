# Paper configuration: "The implications of stochastic gas torques for asymmetric binaries in
# the LISA band", Table I. Units: masses in Msun, radii in M1 (G = c = 1), Sigma0 in kg/m^2 at
# r = 10 M1, angles in rad, T_obs in years (sidereal). The schema with every key's meaning and
# allowed range is config/schemas/config.schema.yaml.
#
# Torque sign convention (paper Eq. 6, shared/reference/physics.md section 4):
#   Ldot_env = A (r / 10 M1)^n Ldot_N,  Ldot_N = -(32/5) q r^-7/2 < 0,
#   so A > 0 is inward migration (faster inspiral) and A < 0 outward (slower inspiral).

flux:
  model: teukolsky            # teukolsky | pn
  table: resources/fluxes/teukolsky_circular_equatorial.nc
  # grid of the committed table; only the flux_table target (see README) uses these
  grid:
    n_spin: 9
    n_x: 25
    a_max: 0.95
    r_max: 100.0
    rel_tol: 3.0e-8
    workers: 2

trajectory:
  rtol: 1.0e-10               # DOP853 relative tolerance (Phi_phi converged to ~1e-5 rad)
  atol_r: 1.0e-11             # absolute tolerance on r [M1]
  atol_phi: 1.0e-7            # absolute tolerance on Phi_phi [rad]
  stop_offset: 1.0e-3         # stop at r_isco(a) + stop_offset [M1]
  output_dt_s: 3600.0         # cadence of results/{case}/injection/trajectory.nc [s]

# Filled by the waveform and inference issues.
noise:
  curve: scird
sampler:
  name: dynesty

cases:
  case1:
    M1: 2.2e+6
    q: 1.0e-4
    a: 0.9
    r0: 15.10
    phi_S: 1.43
    theta_S: 1.88
    phi_K: 1.59
    theta_K: 3.059
    Phi0: 5.45
    Sigma0: 1.40e+7
    alpha: 0.01
    Mach: 20.0
    T_obs: 4.0
    snr: 100.0
    # Interim: the analytic Type I torque of Eq. 1 until the torque tables (simulation or
    # surrogate, next issue) are wired in; then source becomes "table".
    torque:
      source: type_I
  case2:
    M1: 1.0e+6
    q: 1.0e-3
    a: 0.9
    r0: 15.487
    phi_S: 2.30
    theta_S: 2.85
    phi_K: 1.84
    theta_K: 0.95
    Phi0: 3.59
    Sigma0: 1.8e+8
    alpha: 0.03
    Mach: 20.0
    T_obs: 0.2
    snr: 200.0
    torque:
      source: type_I
  case3:
    M1: 2.0e+7
    q: 1.0e-3
    a: 0.9
    r0: 15.487
    phi_S: 0.39
    theta_S: 0.54
    phi_K: 5.67
    theta_K: 0.04
    Phi0: 2.69
    Sigma0: 4.6e+7
    alpha: 0.01
    Mach: 20.0
    T_obs: 4.0
    snr: 100.0
    torque:
      source: type_I
  # Case 2 injected with the power law whose amplitude equals the simulated average torque
  # (paper Fig. 5). A is the paper's quoted average until the torque-table stage derives it.
  case2_analytic:
    M1: 1.0e+6
    q: 1.0e-3
    a: 0.9
    r0: 15.487
    phi_S: 2.30
    theta_S: 2.85
    phi_K: 1.84
    theta_K: 0.95
    Phi0: 3.59
    Sigma0: 1.8e+8
    alpha: 0.03
    Mach: 20.0
    T_obs: 0.2
    snr: 200.0
    torque:
      source: power_law
      A: -9.0e-5
      n: 4.0

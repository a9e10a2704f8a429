# Small configuration whose whole DAG runs in a few minutes (used by tests/test_workflow.py).
flux:
  model: teukolsky
  table: resources/fluxes/teukolsky_circular_equatorial.nc
trajectory:
  rtol: 1.0e-11
  stop_offset: 1.0e-3
  output_dt_s: 600.0
torque_tables:
  tiny_surrogate:
    simulation: {q: 1.0e-3, alpha: 0.03, Mach: 20.0, sigma_slope: -0.5}
    surrogate: {mean: -0.22, drift: 0.3, osc_rms: 0.05, k_peak: 200.0, peak_width: 0.1,
                noise_rms: 1.0, k_max: 200.0, rho_max: 4.0, n_samples: 4001, seed: 11}
waveform:
  dt_s: 20.0
  noise_curve: scird
  confusion: false
  taper: 0.0

# Fast-versus-exact check of ln L at points in the Fisher ellipse of each injection.
likelihood:
  check_points: 6
  check_radius: 3.0
  seed: 1

# The n-profile check of each torque posterior: short fits for the tests.
profile:
  max_evals: 3000
  scale_draws: 500

# Nested sampling (dynesty) of each (case, model): small and capped for the tests.
sampler:
  name: dynesty
  nlive: 60
  bound: multi
  sample: rslice
  walks: 8       # slices per move, as in config.yaml (dynesty's default 15 doubles the calls)
  dlogz: 1.0
  maxcall: 400000
  checkpoint_every: 2
  seed: 1
  priors:
    default_width_sigma: 8.0
    A: [-1.0e-3, 1.0e-3]   # the short cases do not constrain the weak torques: sampled directly
    n: [0.0, 8.0]
  box_floor: 0.2
  edge: {share: 0.01, peak_share: 0.02, band: 0.02, widen: 3.0, max_rounds: 2, face_tail: 1.0e-3}
  reference_prior:
    A: [-1.0e-2, 1.0e-2]
    n: [0.0, 10.0]

# Noisy data and the coverage test on the short power-law case (opt-in targets noise_study and
# coverage; tests/test_workflow.py runs them).
noise:
  n_bins: 16
  check_points: 4
  study: {cases: [short_powerlaw], seeds: [1, 2]}
coverage:
  case: short_powerlaw
  n_injections: 2
  half_width_sigma: 5.0
  n_range: [3.5, 4.5]
  n_step: 1.0
  support_bisections: 1
  stop_outside: 1
  nlive: 40
  maxcall: 20000     # per slice and round: the tests check the plumbing, not convergence
  seed: 7

# Disk-model inversion of the (A, n) posterior (paper Sec. V, Fig. 7): log-uniform priors.
disk:
  cases: [short_powerlaw]
  log10_alpha: [-3.0, 0.0]
  log10_f_Edd: [-2.0, 3.0]

cases:
  short_table:
    M1: 1.0e+6
    q: 1.0e-3
    a: 0.9
    r0: 6.0
    phi_S: 2.30
    theta_S: 2.85
    phi_K: 1.84
    theta_K: 0.95
    Phi0: 3.59
    Sigma0: 1.8e+8
    alpha: 0.03
    Mach: 20.0
    T_obs: 0.02
    snr: 50.0
    torque:
      source: table
      table: tiny_surrogate
  short_powerlaw:
    M1: 1.0e+6
    q: 1.0e-3
    a: 0.9
    r0: 6.0
    phi_S: 2.30
    theta_S: 2.85
    phi_K: 1.84
    theta_K: 0.95
    Phi0: 3.59
    Sigma0: 1.8e+8
    alpha: 0.03
    Mach: 20.0
    T_obs: 0.02
    snr: 50.0
    torque:
      source: power_law
      A: expected
      matched_to: short_table
      n: 4.0
  short_type_II:
    M1: 1.0e+6
    q: 1.0e-3
    a: 0.5
    r0: 8.0
    phi_S: 0.39
    theta_S: 0.54
    phi_K: 5.67
    theta_K: 0.04
    Phi0: 2.69
    Sigma0: 4.6e+7
    alpha: 0.01
    Mach: 20.0
    T_obs: 0.02
    snr: 50.0
    torque:
      source: type_II

# Paper configuration: "The implications of stochastic gas torques for asymmetric binaries in
# the LISA band", Table I. Units: masses in Msun, radii in M1 (G = c = 1), Sigma0 in kg/m^2 at
# r = 10 M1, angles in rad, T_obs in years (sidereal). The schema with every key's meaning and
# allowed range is config/schemas/config.schema.yaml.
#
# Torque sign convention (paper Eq. 6, docs/physics.md section 4):
#   Ldot_env = A (r / 10 M1)^n Ldot_N,  Ldot_N = -(32/5) q r^-7/2 < 0,
#   so A > 0 is inward migration (faster inspiral) and A < 0 outward (slower inspiral).

flux:
  model: teukolsky            # teukolsky | pn
  table: resources/fluxes/teukolsky_circular_equatorial.nc
  # grid of the committed table; only the flux_table target (see README) uses these
  grid:
    n_spin: 17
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
  torque_margin: 1.0          # tabulated torques cover [r_isco, r0 + torque_margin] [M1]

# Torque tables, one per hydrodynamic simulation of Derdzinski et al. (2021). Those series are
# not public: until someone supplies them, each table is a SURROGATE drawn by the
# surrogate_torque_table rule from the `surrogate` parameters (model: workflow/emrigas/surrogate.py;
# wavenumbers in cycles per inner-edge radius: 2321 corresponds to M1 k_r = 1e3 for a = 0.9).
# To use a real series, replace `surrogate:` by `file: resources/torques/<name>.nc` (or .csv);
# nothing else changes. The noise amplitudes are our assumption: the paper only says the
# fluctuations of cases 2 and 3 dominate their mean and are of similar size.
torque_tables:
  q1e-4_alpha0.01:
    simulation: {q: 1.0e-4, alpha: 0.01, Mach: 20.0, sigma_slope: -0.5}
    surrogate: {mean: 0.28, drift: 0.5, osc_rms: 0.03, k_peak: 2321.0, peak_width: 0.1,
                noise_rms: 0.0, k_max: 2321.0, rho_max: 7.5, n_samples: 65001, seed: 2021001}
  q1e-3_alpha0.03:
    simulation: {q: 1.0e-3, alpha: 0.03, Mach: 20.0, sigma_slope: -0.5}
    surrogate: {mean: -0.22, drift: 0.3, osc_rms: 0.0, k_peak: 2321.0, peak_width: 0.1,
                noise_rms: 1.0, k_max: 2321.0, rho_max: 7.5, n_samples: 65001, seed: 2021002}
  q1e-3_alpha0.01:
    simulation: {q: 1.0e-3, alpha: 0.01, Mach: 20.0, sigma_slope: -0.5}
    surrogate: {mean: -0.015, drift: 0.3, osc_rms: 0.0, k_peak: 2321.0, peak_width: 0.1,
                noise_rms: 1.0, k_max: 2321.0, rho_max: 7.5, n_samples: 65001, seed: 2021003}

# Injection SNR and distance calibration (partial waveform stage). noise_curve: scird |
# scird_reddened (docs/physics.md section 7); taper: Tukey fraction of the exact FFT (0 = none;
# each cosine ramp lasts taper/2 of the window: 1.75 h of 4 yr, 5 min of 0.2 yr). The signals
# start and (cases 2, 3) end abruptly; untapered, the leakage of those edges into quieter
# frequencies raises case 3's FFT SNR by 8%. A 1e-4 taper removes it and leaves the envelope
# SNR within 0.1% (cases 1, 2) and 1.5% (case 3). Longer ramps would taper the loudest cycles
# of cases 2 and 3 (12-h ramps lower their D_L by 7-8%).
#
# Plunging data (case 1): an abrupt cut-off rings for cycles once whitened, which the envelope
# integral cannot follow, so the fast ln L splits every inner product with a window chi that is
# 1 within plunge_window_s of the data's plunge and ramps (sin^2, plunge_ramp_s) to 0: the
# envelope integrals carry 1 - chi^2, the chi-weighted samples are summed exactly with the FFT's
# lag kernel (docs/physics.md section 7). Case 1, 40 points of the torque posterior and twice as
# far out, against the exact FFT: 0.002-0.20 off without the window (following the templates'
# plunge offset, up to 56 s), within 0.013 with it where ln L > -200. The template's samples in
# the window (31 at 10 s, 2.9 Newton steps each) cost case 1's fast ln L 10.3 us of its 48 at
# baf9b4a (ablated side by side; README, Benchmarks).
waveform:
  dt_s: 10.0
  noise_curve: scird
  confusion: false
  taper: 1.0e-4
  plunge_window_s: 100.0
  plunge_ramp_s: 200.0


# Fast-versus-exact check of ln L at points in the 3-sigma ellipse of each case's torque-model
# best fit (fit_torque.nc, box covariance).
likelihood:
  check_points: 20
  check_radius: 3.0
  seed: 1

# The n-profile check of each torque posterior (docs/physics.md section 13): from the best
# sample, walk n in steps of `step`, fitting the other 11 parameters at each n (two Powell
# passes of max_evals) in coordinates where the ridge is nearly flat (ln Omega0, ln dOmega/dt
# and the torque's share of dr/dt in place of r0, ln M2 and A), until ln L falls by `drop`, then
# fitting again from its neighbours' chord any point 0.1 below it (a fit that stopped short);
# the range where the profile is within `within` of its maximum goes to
# results/checks/n_profile.csv. exact_points of the walk are checked with the exact FFT ln L;
# its largest error e narrows `within` to within - 2e for the verdict (no verdict if that is <=
# 0). A posterior is flagged when that range reaches a full 90% width beyond the sampler's 90%
# interval of n (a Gaussian posterior would have a profile 12 below its maximum there), or when
# a point of it lies outside the posterior's last box (the box cuts a ridge the likelihood
# allows); its A and n claims are then not judged, nor, for a cut box, its vacuum parameters.
profile:
  step: 1.0
  drop: 8.0
  max_evals: 8000
  scale_draws: 2000
  seed: 1
  within: 2.0
  exact_points: 3

# Noisy data (docs/physics.md section 11; opt-in). The noise term <n|h> is heterodyned about
# the model's noise-free best fit: the ratio of a template to the reference's carrier is
# interpolated at order `order` on bins that start from n_bins (half equal in time, half equal
# in the reference's f_gw) and are bisected where `templates` draws of the noise-free posterior
# (moved template_scale times as far from the best fit) interpolate worst, until the largest
# predicted error sd is target_sd or the summary holds max_points points. Around a plunging
# reference's end, from direct_s before twice the earliest draw's plunge offset to direct_s
# after twice the latest's, samples are taken one by one. Noise study, 13 noisy-posterior
# points x 5 seeds against the exact FFT: whole noisy ln L within 0.026 (case 2) and 0.086
# (case 3) with 125-157 points; case 1 within 0.029-0.062 with 120-127 points (0.10-0.23
# before waveform.plunge_window_s; the 32 fixed quadratic bins before that: 1.2-3.5).
# Posterior draws moved 1.5 times out leave case 3's ridge
# (the noise-free fast ln L itself is off by 20-50 there), hence scale 1. Without templates (the
# coverage test) the n_bins starting bins are used as they are. `snakemake --cores 2
# noise_study` analyses study.cases in each of study.seeds and writes results/noise/bias.md:
# the paper's A and n bias against the scatter of the posterior medians over realisations.
noise:
  n_bins: 16
  refine_to_s: 600.0
  order: 4
  direct_s: 60.0
  templates: 48
  template_scale: 1.0
  target_sd: 0.03
  max_points: 160
  models: [torque]
  check_points: 12
  study:
    cases: [case1, case2, case3]
    seeds: [1, 2, 3, 4, 5]

# The opt-in coverage (P-P) test (docs/physics.md section 12): `snakemake --cores 2 coverage`
# draws n_injections binaries uniformly from the box about case2_analytic's torque-model fit
# (case 2's binary over 0.2 yr with a power-law torque): each parameter but n within
# half_width_sigma of its Fisher sigma, n over n_range (there the fit's ridge stays within 2
# sigma of the fit in every parameter but A, which reaches -1.7 sigma at n = 2). Each is put in
# its own noise realisation and its posterior computed in slices of fixed n, n_step apart
# (emrigas.slices), with nlive live points per slice. With no posterior to refine them for, each
# injection's heterodyne keeps n_bins bins (noise.order 4: 129 points; case 2 <n|h> within
# 0.0015 of the exact FFT after the correction). nlive: injection 2's slice at its true n
# (2026-12-20, docs/history.md, the coverage test) gave ln I 1.3 above the converged value (3-6
# quoted errors) at 100 live points with 8 or 25 slices per move, and at 300 with 8. It agreed
# within 0.3 at 600 with 8 (two seeds; ~600k calls, 4.4x those at 100) and at 200 or 300 with 25
# (0.7-1.0 M calls). I(n) weights the nodes, so a bias that differs between them skews n.
# max_rounds: edge-test runs per slice (sampler.edge's other settings). Where the ridge leaves
# the box, a slice's fit lies outside it and the mass inside presses on a bound far along a
# flat direction; a widened bound stops where the box's support ends along it. Injection 4's
# slice at n = 5 (2026-12-24) still pressed on z10's lower bound after 4 runs (ln I 3.0 below
# its converged value) and was contained after 7, that bound at the support's end (-560).
# max_cell_spread: where I(n) falls steeply between two sampled slices, the trapezoid rule
# (I linear) and the log-linear rule disagree on the cell's mass (emrigas.slices.cell_spread);
# above this share of the n marginal a node is sampled at the cell's middle, down to n_step /
# 2^support_bisections. On injection 4's nodes (ccc0b71) the cell [5, 6] held 0.385 of the
# mass by the one rule and ~0 by the other (u(n) 0.42 or 0.67). Cells beside a slice still
# touching its box (its ln I a lower bound) are refined too: at 6bbbc39, which did not refine
# them, injection 4's cell [4, 4.79] kept 0.37 of the mass in doubt (u(n) 0.39 or 0.60). At
# 3d5946d a node so added at 4.49 came out 1.0e4 below its neighbours, still touching, but
# its box then missed the prior's mass (before slices were centred on the prior's highest
# point; docs/physics.md section 14). A systematic shift of u below 0.02 is a sixth of the KS
# test's 5% critical distance at 100 injections (0.136).
coverage:
  case: case2_analytic
  n_injections: 100
  half_width_sigma: 5.0
  n_range: [2.0, 8.0]
  n_step: 1.0
  nlive: 600
  max_rounds: 10
  max_cell_spread: 0.02
  seed: 2026
  n_bins: 32

# Nested sampling (dynesty) of each (case, model): the torque model (power-law template, 12
# parameters) and the vacuum model (A = n = 0). checkpoint_every is operational: changing it
# reruns nothing.
sampler:
  name: dynesty
  # Measured on case1 vacuum and case2_analytic torque in the whitened boxes (notes of the
  # inference issues): 8 slices per rslice move need 0.55x the calls of dynesty's default
  # 3 + ndim = 15 with ln Z within its error and widths within the seed-to-seed scatter;
  # 5 slices shift case2_analytic's A, n tails; 'single' bounds save nothing. But that
  # seed-to-seed scatter is large: no setting measured (8-50 slices, 300 or 1000 live points;
  # `python benchmarks/sampler.py`, README "Sampler convergence") gives seed-reproducible
  # widths of A and n, so they are uncertain by tens of percent at any of them.
  # rslice runs compiled (workflow/emrigas/rslice.py: the same move, the whole move and its
  # ~50 ln L calls in one compiled call) wherever the ln L is the fast one: 1.5-1.8x less
  # time per call on case2_analytic (49-54 against 82-90 us, README Benchmarks).
  nlive: 300
  bound: multi
  sample: rslice
  walks: 8
  dlogz: 0.5
  checkpoint_every: 60
  seed: 1
  # Prior boxes: uniform in z in [-w, w], w = default_width_sigma, where theta = best fit +
  # B z and B holds the whitened directions of the model's own Fisher matrix at its own best
  # fit (fit_{model}.nc), truncated at the physical limits. Explicit [lower, upper] bounds
  # here or under cases.<case>.priors sample a parameter directly instead (and leave it out
  # of the fit and the Fisher matrix).
  priors:
    default_width_sigma: 8.0
  # Each whitened direction is scaled to its line width, but not below box_floor of its
  # Fisher width: along the curved (A, n, masses) degeneracy the posterior reaches far beyond
  # the straight-line width (case2_analytic: 2 to 5 times), below that it wastes calls.
  box_floor: 0.2
  # The edge test: a soft bound holding more than `share` of the posterior mass within
  # `band` x (box width) moves `widen` times further from the best fit and the run is
  # repeated, up to `max_rounds` runs; a posterior still touching is flagged. widen = 3:
  # the degenerate directions have heavy tails that a doubling reaches only in 3-4 runs.
  # Before the first run a pilot with pilot_nlive live points in the box widened pilot_widen
  # times moves each soft bound out to where the pilot's mass ends: without it case 1's and
  # case 3's torque posteriors took 4 and 3 full runs (1.05 and 1.41 million calls).
  # pilot_rescale: the full rounds sample each Fisher direction rescaled to the pilot's
  # posterior sd of it, because the Fisher matrix misjudges some widths up to nine times
  # (the pilot's log line gives them). Measured in the default run of 2026-12-17: with it the
  # eight posteriors took 12 full rounds after their pilots instead of 19, 3.92 million calls
  # instead of 6.09, and all were contained instead of 7. Rescaling only: whitening by the
  # pilot's full covariance (a Cholesky factor) left two touching after 4 rounds.
  # peak_share: a bound also moves where the posterior's density in its band exceeds 2% of
  # the marginal's peak. The mass test alone missed a heavy tail: case2_analytic's posterior
  # at n = 4 held 30% of its mass beyond |z10| = 8 (the box's bound), 0.7% in the band, at a
  # density 15% of the peak (benchmarks/n_marginal.py's slices; 2026-12-19).
  # face_tail: where both pass, a bound also moves where ln L on its face of the box comes
  # within z^2 / 2 of its maximum, where a Gaussian holds face_tail of its mass beyond z
  # sigma (4.77 for 1e-3: the mass tests' own level for a Gaussian, as 2% of the peak density
  # lies 3.9 below it). Both mass tests passed the slice box of coverage injection 1 at its
  # true n, whose truth, 5.4 below the fit, lay on a ridge that left the box through its
  # faces (2026-12-20). The face search starts from the fit and from the samples nearest
  # each face, put on it: from the best sample within the band it missed that crossing, from
  # those it flags the slice (docs/history.md). In the default run of 2026-12-21 it widened
  # five posteriors' boxes.
  edge: {share: 0.01, peak_share: 0.02, band: 0.02, widen: 3.0, max_rounds: 4, pilot_nlive: 60,
         pilot_widen: 3.0, pilot_rescale: true, face_tail: 1.0e-3}
  # The uniform A, n prior that ln B(torque : vacuum) is quoted for (the boxes sampled are
  # narrower; inference.csv gives ln B for both, and ln B scales as -ln(Delta A Delta n)).
  # A: the paper's disks have Type I amplitudes A_I = 6.7e-5 (case 1) to 2.0e-3 (case 3);
  #    |A| <= 1e-2 admits disks five times denser than case 3's while the torque stays below
  #    1% of the GW torque at r = 10 M1 (Eq. 6), the subdominant regime of the paper.
  # n: an environmental effect at -n PN order; n in [0, 10] spans migration torques in alpha
  #    disks (n = 4 constant Mach, 19/5 constant opacity) with room on both sides.
  reference_prior:
    A: [-1.0e-2, 1.0e-2]
    n: [0.0, 10.0]

# Disk-model inversion of the (A, n) posterior (paper Sec. V, Fig. 6): log-uniform priors on a
# grid. A fixes one combination of alpha and f_Edd (f_Edd ~ alpha^(7/3) at fixed A for constant
# Mach), so the f_Edd range spans what the alpha range implies along that ridge.
disk:
  cases: [case1]
  log10_alpha: [-4.0, 0.0]
  log10_f_Edd: [-8.0, 8.0]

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
    paper: {D_L_Gpc: 2.26, r0_decimals: 2}   # the paper's values, for comparison only
    torque:
      source: table
      table: q1e-4_alpha0.01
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
    paper: {D_L_Gpc: 1.375, r0_decimals: 3}  # the paper's values, for comparison only
    torque:
      source: table
      table: q1e-3_alpha0.03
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
    paper: {D_L_Gpc: 2.13, r0_decimals: 3}   # the paper's values, for comparison only
    # The spin is 2.3 deg from the ecliptic pole: phi_K is nearly degenerate and ln L is not
    # quadratic in cos(theta_K) at 0.9992, so the Fisher matrix has no sigma for either.
    # Phi0 is degenerate with phi_K for a spin this close to the pole: sampled over its circle.
    # (n is not: it moves with A and the masses, so sampled directly with the others whitened
    # at fixed n the box truncates the valley; measured: n confined to 4.00-4.05.)
    # The weak torque leaves a curved valley reaching 20-24 whitened units along several
    # directions (the pilot's quantiles); from +-8 the edge test needed 4 runs and still
    # touched, so the box starts at +-16.
    priors:
      default_width_sigma: 16.0
      cos_theta_K: [0.98, 1.0]
      phi_K: [0.0, 6.283185307179586]
      Phi0: [0.0, 6.283185307179586]
    torque:
      source: table
      table: q1e-3_alpha0.01
  # Case 2 injected with the power law whose amplitude equals the simulated average torque
  # (paper Fig. 5): A = "expected" takes A_expected of case2's preprocessed torque table.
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
    paper: {D_L_Gpc: 1.375, r0_decimals: 3}  # the paper's values, for comparison only
    torque:
      source: power_law
      A: expected
      matched_to: case2
      n: 4.0

$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Configuration of the stochastic-gas-torque workflow. Units: masses in Msun, radii in M1
  (G = c = 1), Sigma0 in kg/m^2 at r = 10 M1, angles in rad, T_obs in sidereal years.
type: object
additionalProperties: false
required: [flux, trajectory, waveform, cases]
properties:
  flux:
    type: object
    additionalProperties: false
    required: [model, table]
    properties:
      model:
        description: GW flux of the inspiral, the Teukolsky table or the 4PN series.
        enum: [teukolsky, pn]
        default: teukolsky
      table:
        description: netCDF Teukolsky flux table (committed; regenerate with the flux_table target).
        type: string
      grid:
        description: Grid of the Teukolsky table, used only when it is regenerated.
        type: object
        additionalProperties: false
        properties:
          n_spin: {type: integer, minimum: 3, description: "Chebyshev-Lobatto nodes in a (odd)"}
          n_x: {type: integer, minimum: 3, description: "Chebyshev-Lobatto nodes in x (odd)"}
          a_max: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, description: "largest spin"}
          r_max: {type: number, minimum: 40, description: "outer edge of the table [M1]"}
          rel_tol: {type: number, exclusiveMinimum: 0, maximum: 1.0e-7, description: "l-sum tolerance"}
          workers: {type: integer, minimum: 1, description: "pybhpt child processes at once"}
  trajectory:
    type: object
    additionalProperties: false
    properties:
      rtol: {type: number, exclusiveMinimum: 0, maximum: 1.0e-6, default: 1.0e-10,
             description: "DOP853 relative tolerance"}
      atol_r: {type: number, exclusiveMinimum: 0, maximum: 1.0e-6, default: 1.0e-11,
               description: "absolute tolerance on r [M1]"}
      atol_phi: {type: number, exclusiveMinimum: 0, maximum: 1.0e-3, default: 1.0e-7,
                 description: "absolute tolerance on Phi_phi [rad]"}
      stop_offset: {type: number, exclusiveMinimum: 0, maximum: 0.5, default: 1.0e-3,
                    description: "stop at r_isco + stop_offset [M1]"}
      output_dt_s: {type: number, exclusiveMinimum: 0, default: 3600.0,
                    description: "cadence of the stored trajectory [s]"}
      torque_margin: {type: number, minimum: 0, maximum: 50, default: 1.0,
                      description: "tabulated torques are resampled on [r_isco, r0 + torque_margin] [M1]"}
  torque_tables:
    type: object
    description: >
      Torque tables, one per hydrodynamic simulation: a real series (file) or a surrogate
      drawn from the stochastic model of workflow/emrigas/surrogate.py.
    propertyNames: {pattern: "^[A-Za-z0-9][A-Za-z0-9_.+-]*$"}
    additionalProperties: {$ref: "#/$defs/torque_table"}
  waveform:
    type: object
    additionalProperties: false
    properties:
      dt_s: {type: number, exclusiveMinimum: 0, maximum: 100, default: 10.0,
             description: "cadence of full-rate waveforms [s]"}
      noise_curve: {enum: [scird, scird_reddened], default: scird, description: "LISA noise PSD"}
      confusion: {type: boolean, default: false,
                  description: "add the Galactic confusion foreground (Karnesis et al. 2021)"}
      taper: {type: number, minimum: 0, maximum: 0.5, default: 0.0,
              description: "Tukey taper fraction of the exact FFT inner product"}
      plunge_window_s: {type: number, minimum: 0, maximum: 86400, default: 100.0,
                        description: "fast ln L of plunging data: exact lag-kernel sums where templates plunge, within this of the data's plunge [s]"}
      plunge_ramp_s: {type: number, exclusiveMinimum: 0, maximum: 86400, default: 200.0,
                      description: "length of the sin^2 ramps between the envelope integral and the exact sums [s]"}
  likelihood:
    type: object
    additionalProperties: false
    properties:
      check_points: {type: integer, minimum: 2, maximum: 1000, default: 20,
                     description: "points of the fast-versus-exact ln L check per case"}
      check_radius: {type: number, exclusiveMinimum: 0, maximum: 10, default: 3.0,
                     description: "radius of the check's Fisher ellipse [sigma]"}
      seed: {type: integer, minimum: 0, default: 1, description: "seed of the check's points"}
  profile:
    type: object
    additionalProperties: false
    description: The n-profile check of each torque posterior (emrigas.ridge, docs/physics.md section 13).
    default: {}
    properties:
      step: {type: number, exclusiveMinimum: 0, maximum: 5, default: 1.0,
             description: "step in n of the walk along the ridge"}
      drop: {type: number, exclusiveMinimum: 0, maximum: 100, default: 8.0,
             description: "the walk ends where the profile ln L falls this far below its maximum"}
      max_evals: {type: integer, minimum: 100, maximum: 1000000, default: 8000,
                  description: "ln L evaluations of each of the two Powell passes at each n"}
      scale_draws: {type: integer, minimum: 50, maximum: 100000, default: 2000,
                    description: "posterior draws that set the optimiser's first units"}
      seed: {type: integer, minimum: 0, default: 1, description: "seed of those draws"}
      within: {type: number, exclusiveMinimum: 0, maximum: 100, default: 2.0,
               description: "the range reported: profile ln L within this of its maximum
                 (less twice the fast ln L's error for the verdict)"}
      exact_points: {type: integer, minimum: 1, maximum: 50, default: 3,
                     description: "profile points checked with the exact FFT ln L"}
  disk:
    type: object
    additionalProperties: false
    description: Disk-model inversion of the (A, n) posteriors (paper Sec. V).
    properties:
      cases: {type: array, items: {type: string}, uniqueItems: true,
              description: "cases to invert (Fig. 6); each must be a key of cases"}
      log10_alpha: {type: array, items: {type: number, minimum: -10, maximum: 0}, minItems: 2, maxItems: 2,
                    description: "log-uniform prior range of the viscosity alpha"}
      log10_f_Edd: {type: array, items: {type: number, minimum: -10, maximum: 10}, minItems: 2, maxItems: 2,
                    description: "log-uniform prior range of the Eddington ratio"}
  sampler:
    type: object
    additionalProperties: false
    required: [nlive, bound, sample, dlogz, reference_prior]
    description: dynesty settings and the default priors of every case.
    properties:
      name: {enum: [dynesty], default: dynesty}
      nlive: {type: integer, minimum: 25, maximum: 10000,
              description: "live points (more than twice the 12 dimensions)"}
      bound: {enum: [none, single, multi, balls, cubes]}
      sample: {enum: [auto, unif, rwalk, slice, rslice]}
      dlogz: {type: number, exclusiveMinimum: 0, description: "stopping criterion on ln Z"}
      walks: {type: integer, minimum: 1, description: "dynesty walks (rwalk) / slices (slice, rslice)"}
      maxcall: {type: integer, minimum: 1000, description: "cap on likelihood calls (tests)"}
      checkpoint_every: {type: number, exclusiveMinimum: 0, maximum: 86400, default: 60,
                         description: "seconds between checkpoints (changes how a job runs, not what it computes: no rerun)"}
      box_floor: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.2,
                  description: "smallest scale of a whitened direction of the box, in units of its Fisher width"}
      edge:
        type: object
        additionalProperties: false
        description: the edge test after each run (emrigas.sampling)
        default: {share: 0.01, band: 0.02, widen: 2.0, max_rounds: 3}
        properties:
          share: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.01,
                  description: "posterior mass near a soft bound that makes the bound move"}
          peak_share: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1,
                       description: "a soft bound also moves where the posterior's density within band of it exceeds this fraction of the marginal's peak density (a heavy tail cut by the box); absent: mass test only"}
          band: {type: number, exclusiveMinimum: 0, maximum: 0.25, default: 0.02,
                 description: "'near': within this fraction of the box width"}
          widen: {type: number, exclusiveMinimum: 1, maximum: 100, default: 2.0,
                  description: "a touched bound moves this many times further from the best fit"}
          max_rounds: {type: integer, minimum: 1, maximum: 10, default: 3,
                       description: "runs at most (a posterior still touching is flagged)"}
          face_tail: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5,
                      description: "a soft bound also moves where ln L on its face of the box comes within z^2 / 2 of the maximum, where a Gaussian holds face_tail of its mass beyond z sigma (a ridge curving out of the box); absent: no face test"}
          pilot_nlive:
            description: "live points of a pilot run that sets the first box (0: no pilot; else, like nlive, more than twice the 12 dimensions)"
            default: 0
            oneOf:
              - {type: integer, const: 0}
              - {type: integer, minimum: 25, maximum: 10000}
          pilot_widen: {type: number, exclusiveMinimum: 1, maximum: 100, default: 3.0,
                        description: "the pilot's box: every soft bound this many times further out"}
          pilot_rescale: {type: boolean, default: false,
                         description: "the full rounds sample each whitened coordinate rescaled to the pilot's posterior sd (needs a pilot)"}
      reference_prior:
        type: object
        additionalProperties: false
        required: [A, n]
        description: uniform A and n prior that ln B(torque:vacuum) is quoted for
        properties:
          A: {type: array, items: {type: number, minimum: -1, maximum: 1}, minItems: 2, maxItems: 2}
          n: {type: array, items: {type: number, minimum: -10, maximum: 20}, minItems: 2, maxItems: 2}
      seed: {type: integer, minimum: 0, default: 0, description: "seed of the sampler's numpy Generator"}
      priors: {$ref: "#/$defs/priors"}
  noise:
    type: object
    additionalProperties: false
    description: >
      Analyses of noisy data (docs/physics.md section 11): each case's data plus a seeded
      Gaussian noise realisation, sampled with the heterodyned noise term.
    default: {}
    properties:
      n_bins: {type: integer, minimum: 2, maximum: 4096, default: 16,
               description: "starting heterodyne bins, half equal in time, half in f_gw"}
      refine_to_s: {type: number, exclusiveMinimum: 0, default: 600.0,
                    description: "without direct samples, a plunging reference's bins halve towards its end down to this length [s]"}
      order: {type: integer, minimum: 2, maximum: 12, default: 4,
              description: "interpolation order per bin (order points per bin, Chebyshev-Lobatto)"}
      direct_s: {type: number, minimum: 0, maximum: 86400, default: 60.0,
                 description: "margin [s] around twice the posterior draws' plunge offsets within which a plunging reference's samples are taken one by one; 0: none"}
      templates: {type: integer, minimum: 0, maximum: 1000, default: 48,
                  description: "noise-free posterior draws that the bins are refined for; 0: the starting bins as they are"}
      template_scale: {type: number, exclusiveMinimum: 0, maximum: 5, default: 1.0,
                       description: "the draws are moved this many times as far from the best fit"}
      target_sd: {type: number, exclusiveMinimum: 0, maximum: 10, default: 0.03,
                  description: "bisect bins until every draw's predicted noise-term error sd is below this"}
      max_points: {type: integer, minimum: 3, maximum: 100000, default: 160,
                   description: "or until the summary would hold more points than this"}
      models: {type: array, items: {enum: [torque, vacuum]}, uniqueItems: true, minItems: 1,
               default: [torque], description: "models sampled on noisy data"}
      check_points: {type: integer, minimum: 2, maximum: 1000, default: 12,
                     description: "posterior samples at which the fast noisy ln L is checked against the exact FFT"}
      study:
        type: object
        additionalProperties: false
        description: the opt-in target noise_study (cases x seeds)
        default: {}
        properties:
          cases: {type: array, items: {type: string}, uniqueItems: true, default: []}
          seeds: {type: array, items: {type: integer, minimum: 0}, uniqueItems: true, default: []}
  coverage:
    type: object
    additionalProperties: false
    description: >
      The opt-in P-P (coverage) target: injections drawn from a fixed prior box about a case's
      binary, each in its own noise realisation, each posterior computed in slices of fixed n
      with all 12 parameters free.
    properties:
      case: {type: string, description: "the case whose binary and power-law torque define the box (a key of cases, power-law torque)"}
      n_injections: {type: integer, minimum: 2, maximum: 100000, default: 100}
      half_width_sigma: {type: number, exclusiveMinimum: 0, maximum: 100, default: 5.0,
                         description: "half-width of the box in each parameter but n, in units of its Fisher sigma at the case's torque-model fit"}
      n_range: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [2.0, 8.0],
                description: "the box's range of n [lower, upper], inside sampler.reference_prior.n; the slices' nodes span it"}
      n_step: {type: number, exclusiveMinimum: 0, default: 1.0,
               description: "spacing of the slices' nodes in n (at least 2 nodes in n_range)"}
      support_bisections: {type: integer, minimum: 0, maximum: 20, default: 4,
                           description: "bisections of a cell of n_step: where the ridge leaves the box between two nodes, or where I(n) falls too steeply (emrigas.slices.sample_slices refine)"}
      max_cell_spread: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.02,
                        description: "share of the n marginal's mass a cell between two sampled nodes may leave in doubt (emrigas.slices.cell_spread) before a node is sampled at its middle"}
      stop_outside: {type: integer, minimum: 1, maximum: 1000, default: 2,
                     description: "consecutive nodes with I = 0 on one side of the truth's n after which the nodes beyond are not computed"}
      seed: {type: integer, minimum: 0, default: 2026, description: "seed of the injections' draws and noise"}
      nlive: {type: integer, minimum: 25, maximum: 10000, description: "live points per slice (default: sampler.nlive)"}
      max_rounds: {type: integer, minimum: 1, maximum: 20,
                   description: "edge-test runs at most per slice (default: sampler.edge.max_rounds)"}
      maxcall: {type: integer, minimum: 1000, description: "cap on likelihood calls per slice and round (tests)"}
      n_bins: {type: integer, minimum: 2, maximum: 4096, default: 32,
               description: "heterodyne bins about each injection (no posterior to refine them for; noise.order per bin)"}
  cases:
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
    additionalProperties: {$ref: "#/$defs/case"}
$defs:
  priors:
    type: object
    description: >
      Prior boxes (emrigas.sampling): the fitted parameters span z in [-w, w] in the whitened
      coordinates of the model's fit, w = default_width_sigma; a parameter name (lnM1, lnM2,
      a, r0, Phi0, D_L, cos_theta_S, phi_S, cos_theta_K, phi_K, A, n) mapped to [lower, upper]
      is instead sampled directly in those bounds and left out of the fit.
    additionalProperties: false
    properties:
      default_width_sigma: {type: number, exclusiveMinimum: 0, maximum: 1000,
                            description: "half-width of the box in the fit's whitened coordinates"}
    patternProperties:
      "^(lnM1|lnM2|a|r0|Phi0|D_L|cos_theta_S|phi_S|cos_theta_K|phi_K|A|n)$":
        type: array
        items: {type: number}
        minItems: 2
        maxItems: 2
  case:
    type: object
    additionalProperties: false
    required: [M1, q, a, r0, phi_S, theta_S, phi_K, theta_K, Phi0, Sigma0, alpha, Mach, T_obs,
               snr, torque]
    properties:
      M1: {type: number, minimum: 1.0e+4, maximum: 1.0e+9, description: "primary mass [Msun]"}
      q: {type: number, minimum: 1.0e-7, maximum: 0.1,
          description: "mass ratio M2/M1 (the test-particle E/IMRI range of the models, parameters.Q_RANGE)"}
      a: {type: number, minimum: 0, exclusiveMaximum: 1, description: "primary spin a/M1 (prograde)"}
      r0: {type: number, exclusiveMinimum: 0, maximum: 100, description: "initial radius [M1], > r_isco(a)"}
      phi_S: {type: number, minimum: 0, maximum: 6.283185307179586, description: "sky azimuth [rad]"}
      theta_S: {type: number, minimum: 0, maximum: 3.141592653589793, description: "sky polar angle [rad]"}
      phi_K: {type: number, minimum: 0, maximum: 6.283185307179586, description: "spin azimuth [rad]"}
      theta_K: {type: number, minimum: 0, maximum: 3.141592653589793, description: "spin polar angle [rad]"}
      Phi0: {type: number, minimum: 0, maximum: 6.283185307179586, description: "initial azimuthal phase [rad]"}
      Sigma0: {type: number, minimum: 0, maximum: 1.0e+12, description: "surface density at r = 10 M1 [kg/m^2]"}
      sigma_slope: {type: number, minimum: -3, maximum: 3, default: -0.5,
                    description: "d ln Sigma / d ln r of the disk (Type I/II torques)"}
      alpha: {type: number, exclusiveMinimum: 0, maximum: 1, description: "Shakura-Sunyaev viscosity"}
      Mach: {type: number, exclusiveMinimum: 1, maximum: 1000, description: "disk Mach number r/H"}
      T_obs: {type: number, exclusiveMinimum: 0, maximum: 10, description: "observation time [yr]"}
      priors: {$ref: "#/$defs/priors"}
      noise_seeds: {type: array, items: {type: integer, minimum: 0}, uniqueItems: true,
                    description: "noise realisations to analyse besides the noise-free data (results/<case>/noise<seed>/)"}
      snr: {type: number, exclusiveMinimum: 0, maximum: 1.0e+4, description: "target SNR that fixes D_L"}
      paper:
        type: object
        additionalProperties: false
        description: the paper's quoted values for this case, used only for comparison
        properties:
          D_L_Gpc: {type: number, exclusiveMinimum: 0, description: "the paper's distance [Gpc]"}
          r0_decimals: {type: integer, minimum: 0, maximum: 6,
                        description: "decimals of r0 in the paper's Table I (its rounding bounds the plunge claim)"}
      torque:
        type: object
        additionalProperties: false
        required: [source]
        properties:
          source:
            description: >
              Injected disk torque: none, power_law (A, n; Eq. 6), type_I (Eq. 1), type_II
              (Eq. 2) or table (simulated or surrogate series, torque-table issue).
            enum: [none, power_law, type_I, type_II, table]
          A:
            description: >
              power-law amplitude (A > 0 inward), or "expected": A_expected of the torque table
              of the case named by matched_to
            oneOf:
              - {type: number, minimum: -1, maximum: 1}
              - {const: expected}
          n: {type: number, minimum: -10, maximum: 20, description: "power-law slope"}
          matched_to: {type: string, description: "case whose table gives A when A is expected"}
          table: {type: string, description: "name of a torque_tables entry"}
        allOf:
          - if: {properties: {source: {const: power_law}}}
            then: {required: [A, n]}
          - if: {properties: {source: {const: table}}}
            then: {required: [table]}
          - if: {properties: {A: {const: expected}}, required: [A]}
            then: {required: [matched_to]}
  torque_table:
    type: object
    additionalProperties: false
    required: [simulation]
    oneOf:
      - required: [file]
      - required: [surrogate]
    properties:
      file: {type: string, description: "a real series: netCDF or CSV in the resources/torques/ format"}
      simulation:
        type: object
        additionalProperties: false
        required: [q, alpha, Mach, sigma_slope]
        description: the simulation this table belongs to
        properties:
          q: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
          alpha: {type: number, exclusiveMinimum: 0, maximum: 1}
          Mach: {type: number, exclusiveMinimum: 1}
          sigma_slope: {type: number}
      surrogate:
        type: object
        additionalProperties: false
        required: [mean, drift, osc_rms, k_peak, peak_width, noise_rms, k_max, rho_max, n_samples, seed]
        description: SURROGATE model parameters (workflow/emrigas/surrogate.py)
        properties:
          mean: {type: number, description: "ratio to Type I averaged over the range"}
          drift: {type: number, minimum: -1, maximum: 1, description: "fractional drift of the mean"}
          osc_rms: {type: number, minimum: 0, description: "rms of the quasi-periodic component"}
          k_peak: {type: number, exclusiveMinimum: 0, description: "oscillation peak [cycles per inner-edge radius]"}
          peak_width: {type: number, exclusiveMinimum: 0, description: "relative width of the peak"}
          noise_rms: {type: number, minimum: 0, description: "rms of the flat-spectrum noise"}
          k_max: {type: number, exclusiveMinimum: 0, description: "noise band edge [cycles per inner-edge radius]"}
          rho_max: {type: number, exclusiveMinimum: 1, description: "outer radius / inner-edge radius"}
          n_samples: {type: integer, minimum: 16, maximum: 2000000, description: "samples of the series"}
          seed: {type: integer, minimum: 0, description: "numpy default_rng seed"}

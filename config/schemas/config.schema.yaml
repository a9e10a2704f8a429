$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Configuration of the stochastic-gas-torque workflow. Units: masses in Msun, radii in M1
  (G = c = 1), Sigma0 in kg/m^2 at r = 10 M1, angles in rad, T_obs in sidereal years.
type: object
additionalProperties: false
required: [flux, trajectory, cases]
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
      atol_r: {type: number, exclusiveMinimum: 0, default: 1.0e-11, description: "absolute tolerance on r [M1]"}
      atol_phi: {type: number, exclusiveMinimum: 0, default: 1.0e-7, description: "absolute tolerance on Phi_phi [rad]"}
      stop_offset: {type: number, exclusiveMinimum: 0, maximum: 0.5, default: 1.0e-3,
                    description: "stop at r_isco + stop_offset [M1]"}
      output_dt_s: {type: number, exclusiveMinimum: 0, default: 3600.0,
                    description: "cadence of the stored trajectory [s]"}
  noise:
    type: object
    description: Detector noise settings (waveform issue).
  sampler:
    type: object
    description: Sampler settings (inference issue).
  cases:
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
    additionalProperties: {$ref: "#/$defs/case"}
$defs:
  case:
    type: object
    additionalProperties: false
    required: [M1, q, a, r0, phi_S, theta_S, phi_K, theta_K, Phi0, Sigma0, alpha, Mach, T_obs,
               snr, torque]
    properties:
      M1: {type: number, minimum: 1.0e+4, maximum: 1.0e+9, description: "primary mass [Msun]"}
      q: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, description: "mass ratio M2/M1"}
      a: {type: number, minimum: 0, exclusiveMaximum: 1, description: "primary spin a/M1 (prograde)"}
      r0: {type: number, exclusiveMinimum: 0, maximum: 100, description: "initial radius [M1], > r_isco(a)"}
      phi_S: {type: number, minimum: 0, maximum: 6.283185307179586, description: "sky azimuth [rad]"}
      theta_S: {type: number, minimum: 0, maximum: 3.141592653589793, description: "sky polar angle [rad]"}
      phi_K: {type: number, minimum: 0, maximum: 6.283185307179586, description: "spin azimuth [rad]"}
      theta_K: {type: number, minimum: 0, maximum: 3.141592653589793, description: "spin polar angle [rad]"}
      Phi0: {type: number, minimum: 0, maximum: 6.283185307179586, description: "initial azimuthal phase [rad]"}
      Sigma0: {type: number, minimum: 0, description: "surface density at r = 10 M1 [kg/m^2]"}
      sigma_slope: {type: number, default: -0.5, description: "d ln Sigma / d ln r of the disk"}
      alpha: {type: number, exclusiveMinimum: 0, maximum: 1, description: "Shakura-Sunyaev viscosity"}
      Mach: {type: number, exclusiveMinimum: 1, description: "disk Mach number r/H"}
      T_obs: {type: number, exclusiveMinimum: 0, maximum: 10, description: "observation time [yr]"}
      snr: {type: number, exclusiveMinimum: 0, description: "target SNR that fixes D_L"}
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
          A: {type: number, minimum: -1, maximum: 1, description: "power-law amplitude (A > 0 inward)"}
          n: {type: number, minimum: -10, maximum: 20, description: "power-law slope"}
          table: {type: string, description: "torque table name in resources/torques/"}
        allOf:
          - if: {properties: {source: {const: power_law}}}
            then: {required: [A, n]}
          - if: {properties: {source: {const: table}}}
            then: {required: [table]}

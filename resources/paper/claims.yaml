# Quantitative statements of the paper (stochastic-gas-torques.tex) that the workflow
# regenerates. Each claim names its kind; workflow/scripts/write_claims.py computes the
# regenerated value from results/ and the agree/disagree verdict with the stated criterion.
- {kind: distance, case: case1, paper: 2.26, where: "Sec. IV A: D_L = 2.26 Gpc for SNR 100", tolerance: 0.05}
- {kind: distance, case: case2, paper: 1.375, where: "Sec. IV B: D_L = 1.375 Gpc for SNR 200", tolerance: 0.05}
- {kind: distance, case: case3, paper: 2.13, where: "Sec. IV C: D_L = 2.13 Gpc for SNR 100", tolerance: 0.05}
- {kind: plunge, case: case1, where: "Sec. III A: r0 chosen so that the secondary plunges within T_obs"}
- {kind: plunge, case: case2, where: "Sec. III A: r0 chosen so that the secondary plunges within T_obs"}
- {kind: plunge, case: case3, where: "Sec. III A: r0 chosen so that the secondary plunges within T_obs"}
- {kind: amplitude, case: case1, paper: 2.0e-5, where: "physics.md s. 9 (from Fig. 2): expected A = 2e-5", tolerance: 0.1}
- {kind: amplitude, case: case2, paper: -9.0e-5, where: "Sec. IV B: expected A = -9.0e-5", tolerance: 0.1}
- {kind: amplitude, case: case3, paper: -2.8e-5, where: "Sec. IV C: average A = -2.8e-5", tolerance: 0.1}
- {kind: vacuum_unbiased, case: case1, where: "Sec. IV A: vacuum parameters not biased at 90%"}
- {kind: vacuum_unbiased, case: case2, where: "Sec. IV B: vacuum parameters do not exhibit biases"}
- {kind: vacuum_unbiased, case: case3, where: "Sec. IV C: no significant bias in the vacuum parameters"}
- {kind: torque_expected, case: case1, where: "Sec. IV A: A and n compatible (1 sigma) with the expected values"}
- {kind: torque_expected, case: case2, where: "Sec. IV B: A and n very well compatible with the expected values"}
- {kind: torque_overlay, case: case2, other: case2_analytic, where: "Fig. 5: case2 and case2_analytic posteriors compatible at 90%"}
- {kind: torque_zero, case: case3, where: "Sec. IV C: A compatible with zero"}
- {kind: residual, case: case1, paper: 1.0, where: "Sec. IV: residual SNR negligible (<~ 1)"}
- {kind: residual, case: case2, paper: 1.0, where: "Sec. IV: residual SNR negligible (<~ 1)"}
- {kind: residual, case: case3, paper: 1.0, where: "Sec. IV: residual SNR negligible (<~ 1)"}

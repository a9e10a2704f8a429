# Injection and vacuum inspirals r(t), Phi_phi(t) per case, each stored with the integrator's
# dense output so that every later stage evaluates the same inspiral.


rule injection_trajectory:
    input:
        flux_table=flux_table_input,
        torques=torque_input,
        code=code("compute_trajectory.py"),
    output:
        trajectory="results/{case}/injection/trajectory.nc",
    params:
        case=case_params(INSPIRAL_KEYS),
        flux=FLUX,
        trajectory=TRAJECTORY,
        vacuum=False,
        r0_half_digit=0.0,
    threads: 1
    resources:
        runtime=10,
        mem_mb=1000,
    log:
        "logs/injection_trajectory/{case}.log",
    benchmark:
        "benchmarks/rules/injection_trajectory/{case}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/compute_trajectory.py"


rule vacuum_trajectory:
    input:
        flux_table=flux_table_input,
        code=code("compute_trajectory.py"),
    output:
        trajectory="results/{case}/vacuum/trajectory.nc",
    params:
        case=lambda wc: dict(case_keys(config["cases"][wc.case], INSPIRAL_KEYS[:-1]),
                             torque={"source": "none"}),
        flux=FLUX,
        trajectory=TRAJECTORY,
        vacuum=True,
        # half a unit of the last digit the paper gives r0 with (the plunge claim's tolerance)
        r0_half_digit=lambda wc: 0.5 * 10.0 ** -config["cases"][wc.case].get("paper", {}).get(
            "r0_decimals", 12),
    threads: 1
    resources:
        runtime=10,
        mem_mb=1000,
    log:
        "logs/vacuum_trajectory/{case}.log",
    benchmark:
        "benchmarks/rules/vacuum_trajectory/{case}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/compute_trajectory.py"


rule vacuum_plunge:
    input:
        trajectories=expand("results/{case}/vacuum/trajectory.nc", case=CASES),
        injections=expand("results/{case}/injection/trajectory.nc", case=CASES),
        code=code("summarize_vacuum.py"),
    output:
        table=report("results/checks/vacuum_plunge.csv", caption="../report/checks.rst", category="Checks"),
    params:
        cases=CASES,
    threads: 1
    resources:
        runtime=5,
        mem_mb=500,
    log:
        "logs/vacuum_plunge/vacuum_plunge.log",
    benchmark:
        "benchmarks/rules/vacuum_plunge/vacuum_plunge.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/summarize_vacuum.py"

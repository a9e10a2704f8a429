# Injection and vacuum inspirals r(t), Phi_phi(t) per case.


rule injection_trajectory:
    input:
        flux_table=flux_table_input,
        torques=torque_input,
    output:
        trajectory="results/{case}/injection/trajectory.nc",
    params:
        case=lambda wc: config["cases"][wc.case],
        flux=config["flux"],
        trajectory=config["trajectory"],
        vacuum=False,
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
    output:
        trajectory="results/{case}/vacuum/trajectory.nc",
    params:
        case=lambda wc: config["cases"][wc.case],
        flux=config["flux"],
        trajectory=config["trajectory"],
        vacuum=True,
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
    output:
        table="results/checks/vacuum_plunge.csv",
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


rule injection_waveform:
    input:
        flux_table=flux_table_input,
        torques=torque_input,
    output:
        waveform="results/{case}/injection/waveform.nc",
    params:
        case=lambda wc: config["cases"][wc.case],
        flux=config["flux"],
        trajectory=config["trajectory"],
        waveform=config["waveform"],
    threads: 1
    resources:
        runtime=20,
        mem_mb=4000,
    log:
        "logs/injection_waveform/{case}.log",
    benchmark:
        "benchmarks/rules/injection_waveform/{case}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/injection_waveform.py"


rule distances:
    input:
        waveforms=expand("results/{case}/injection/waveform.nc", case=CASES),
    output:
        table="results/checks/distances.csv",
    params:
        cases=CASES,
    threads: 1
    resources:
        runtime=5,
        mem_mb=500,
    log:
        "logs/distances/distances.log",
    benchmark:
        "benchmarks/rules/distances/distances.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/summarize_distances.py"

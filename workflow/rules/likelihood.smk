# The 12-parameter likelihood of each case: Fisher matrix and the fast-versus-exact check.


rule fisher:
    input:
        flux_table=flux_table_input,
        torques=torque_input,
        waveform="results/{case}/injection/waveform.nc",
    output:
        fisher="results/{case}/fisher.nc",
    params:
        case=lambda wc: config["cases"][wc.case],
        flux=config["flux"],
        trajectory=config["trajectory"],
        waveform=config["waveform"],
    threads: 1
    resources:
        runtime=10,
        mem_mb=1000,
    log:
        "logs/fisher/{case}.log",
    benchmark:
        "benchmarks/rules/fisher/{case}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/fisher_matrix.py"


rule likelihood_check:
    input:
        flux_table=flux_table_input,
        torques=torque_input,
        waveform="results/{case}/injection/waveform.nc",
        fisher="results/{case}/fisher.nc",
    output:
        check="results/{case}/likelihood_check.nc",
    params:
        case=lambda wc: config["cases"][wc.case],
        flux=config["flux"],
        trajectory=config["trajectory"],
        waveform=config["waveform"],
        likelihood=config.get("likelihood", {}),
    threads: 1
    resources:
        runtime=30,
        mem_mb=6000,
    log:
        "logs/likelihood_check/{case}.log",
    benchmark:
        "benchmarks/rules/likelihood_check/{case}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/likelihood_check.py"


rule likelihood_accuracy:
    input:
        checks=expand("results/{case}/likelihood_check.nc", case=CASES),
    output:
        table="results/checks/likelihood_accuracy.csv",
    params:
        cases=CASES,
    threads: 1
    resources:
        runtime=5,
        mem_mb=500,
    log:
        "logs/likelihood_accuracy/likelihood_accuracy.log",
    benchmark:
        "benchmarks/rules/likelihood_accuracy/likelihood_accuracy.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/summarize_likelihood.py"

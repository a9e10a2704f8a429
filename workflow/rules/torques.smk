# Torque tables: SURROGATE series (until real ones are supplied), their mapping onto each
# case's Kerr inspiral, and the paper's torque figure (Fig. 2).


rule surrogate_torque_table:
    output:
        table="results/torques/tables/{table}.nc",
    params:
        surrogate=lambda wc: config["torque_tables"][wc.table]["surrogate"],
        simulation=lambda wc: config["torque_tables"][wc.table]["simulation"],
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    log:
        "logs/surrogate_torque_table/{table}.log",
    benchmark:
        "benchmarks/rules/surrogate_torque_table/{table}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/generate_surrogate_torque.py"


rule preprocess_torques:
    input:
        table=torque_table_input,
        flux_table=flux_table_input,
    output:
        torques="results/torques/{case}.nc",
    params:
        case=lambda wc: config["cases"][wc.case],
        flux=config["flux"],
        margin=config["trajectory"]["torque_margin"],
    threads: 1
    resources:
        runtime=5,
        mem_mb=2000,
    log:
        "logs/preprocess_torques/{case}.log",
    benchmark:
        "benchmarks/rules/preprocess_torques/{case}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/preprocess_torques.py"


rule plot_torques:
    input:
        torques=expand("results/torques/{case}.nc", case=TABLE_CASES),
    output:
        pdf="results/paper/figures/torques.pdf",
        png=report(
            "results/paper/figures/torques.png",
            caption="../report/torques.rst",
            category="Torques",
        ),
    params:
        cases=TABLE_CASES,
    threads: 1
    resources:
        runtime=5,
        mem_mb=2000,
    log:
        "logs/plot_torques/plot_torques.log",
    benchmark:
        "benchmarks/rules/plot_torques/plot_torques.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/plot_torques.py"

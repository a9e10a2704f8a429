# Torque tables: SURROGATE series (until real ones are supplied) and their mapping onto each
# case's Kerr inspiral.


rule surrogate_torque_table:
    input:
        code=code("generate_surrogate_torque.py"),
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
        code=code("preprocess_torques.py"),
    output:
        torques="results/torques/{case}.nc",
    params:
        case=case_params(("M1", "q", "a", "r0", "Sigma0", "Mach", "torque")),
        flux=FLUX,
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

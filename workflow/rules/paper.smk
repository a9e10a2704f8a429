# The regenerated paper bundle: Table I, the index page.


rule table1:
    input:
        distances="results/checks/distances.csv",
    output:
        table="results/paper/table1.tex",
    params:
        cases=CASES,
        config_cases=config["cases"],
    threads: 1
    resources:
        runtime=5,
        mem_mb=500,
    log:
        "logs/table1/table1.log",
    benchmark:
        "benchmarks/rules/table1/table1.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/write_table1.py"


rule paper_index:
    input:
        table="results/paper/table1.tex",
        claims="results/paper/claims.md",
        figures=paper_figures(),
        checks=[
            "results/checks/distances.csv",
            "results/checks/vacuum_plunge.csv",
            "results/checks/likelihood_accuracy.csv",
            "results/checks/inference.csv",
        ],
    output:
        index="results/paper/index.md",
    params:
        surrogate=SURROGATE_CASES,
    threads: 1
    resources:
        runtime=5,
        mem_mb=500,
    log:
        "logs/paper_index/paper_index.log",
    benchmark:
        "benchmarks/rules/paper_index/paper_index.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/write_index.py"

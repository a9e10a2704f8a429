# The regenerated paper bundle: the claims next to their regenerated values, Table I, the
# index page.


rule claims:
    input:
        claims="resources/paper/claims.yaml",
        distances="results/checks/distances.csv",
        plunge="results/checks/vacuum_plunge.csv",
        inference="results/checks/inference.csv",
        n_profile="results/checks/n_profile.csv",
        torques=expand("results/torques/{case}.nc", case=TABLE_CASES),
        posteriors=expand("results/{case}/posterior_torque.nc", case=CASES),
        residuals=expand("results/{case}/residual.nc", case=CASES),
        disks=expand("results/{case}/disk_{model}.nc", case=DISK_CASES,
                     model=["constant_mach", "constant_opacity"]),
        code=code("write_claims.py"),
    output:
        claims="results/paper/claims.md",
        html=report("results/paper/claims.html", caption="../report/claims.rst",
                    category="Claims and tables"),
    params:
        cases=CASES,
        table_cases=TABLE_CASES,
        disk_cases=DISK_CASES,
        surrogate=SURROGATE_CASES,
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    log:
        "logs/claims/claims.log",
    benchmark:
        "benchmarks/rules/claims/claims.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/write_claims.py"


rule table1:
    input:
        distances="results/checks/distances.csv",
        code=code("write_table1.py"),
    output:
        table=report("results/paper/table1.tex", caption="../report/table1.rst",
                     category="Claims and tables"),
    params:
        cases=CASES,
        config_cases={
            c: dict(
                select(config["cases"][c], ["M1", "q", "a", "r0", "phi_S", "theta_S", "phi_K",
                                             "theta_K", "Phi0", "Sigma0", "alpha", "T_obs",
                                             "Mach", "snr"]),
                **select(config["cases"][c].get("paper", {}), ["r0_decimals"]),
            )
            for c in CASES
        },
        surrogate=SURROGATE_CASES,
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
        checks=CHECKS,
        code=code("write_index.py"),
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

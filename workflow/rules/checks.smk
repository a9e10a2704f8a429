# Checks of the fast likelihood against the exact FFT reference.


rule likelihood_check:
    input:
        fit="results/{case}/fit_torque.nc",
        trajectory="results/{case}/injection/trajectory.nc",
        distance="results/{case}/distance.nc",
        flux_table=flux_table_input,
        code=code("likelihood_check.py"),
    output:
        check="results/{case}/likelihood_check.nc",
    params:
        case=case_params(INSPIRAL_KEYS, SKY_KEYS),
        flux=FLUX,
        trajectory=TOLERANCES,
        waveform=LIKELIHOOD,
        likelihood=config["likelihood"],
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
        code=code("summarize_likelihood.py"),
    output:
        table=report("results/checks/likelihood_accuracy.csv", caption="../report/checks.rst", category="Checks"),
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


# The sampler's n interval against the profile ln L along the (A, n, masses) ridge
# (emrigas.ridge, docs/physics.md section 13).
rule n_profile:
    input:
        posterior="results/{case}/posterior_torque.nc",
        fit="results/{case}/fit_torque.nc",
        trajectory="results/{case}/injection/trajectory.nc",
        distance="results/{case}/distance.nc",
        flux_table=flux_table_input,
        code=code("n_profile.py"),
    output:
        profile="results/{case}/n_profile.nc",
    params:
        case=case_params(INSPIRAL_KEYS, SKY_KEYS),
        flux=FLUX,
        trajectory=TOLERANCES,
        waveform=LIKELIHOOD,
        reference_prior=config["sampler"]["reference_prior"],
        profile=config["profile"],
    threads: 1
    resources:
        runtime=30,
        mem_mb=6000,
    log:
        "logs/n_profile/{case}.log",
    benchmark:
        "benchmarks/rules/n_profile/{case}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/n_profile.py"


rule n_profiles:
    input:
        profiles=expand("results/{case}/n_profile.nc", case=CASES),
        code=code("summarize_n_profiles.py"),
    output:
        table=report("results/checks/n_profile.csv", caption="../report/checks.rst", category="Checks"),
    params:
        cases=CASES,
    threads: 1
    resources:
        runtime=5,
        mem_mb=500,
    log:
        "logs/n_profiles/n_profiles.log",
    benchmark:
        "benchmarks/rules/n_profiles/n_profiles.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/summarize_n_profiles.py"


rule plot_n_profiles:
    input:
        profiles=expand("results/{case}/n_profile.nc", case=CASES),
        code=code("plot_n_profiles.py"),
    output:
        pdf="results/checks/n_profile.pdf",
        png=report("results/checks/n_profile.png", caption="../report/n_profile.rst", category="Checks"),
    params:
        cases=CASES,
        surrogate=SURROGATE_CASES,
    threads: 1
    resources:
        runtime=5,
        mem_mb=2000,
    log:
        "logs/plot_n_profiles/plot_n_profiles.log",
    benchmark:
        "benchmarks/rules/plot_n_profiles/plot_n_profiles.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/plot_n_profiles.py"

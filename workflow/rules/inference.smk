# Inference per case and model (torque: the power-law template; vacuum: A = 0): each model's
# own best fit and Fisher matrix, its posterior in boxes that pass the edge test, the
# evidences, and the best-fit residuals.


rule fit:
    input:
        trajectory="results/{case}/injection/trajectory.nc",
        distance="results/{case}/distance.nc",
        torques=torque_input,
        flux_table=flux_table_input,
        code=code("fit_model.py"),
    output:
        fit="results/{case}/fit_{model}.nc",
    params:
        case=case_params(INSPIRAL_KEYS, SKY_KEYS),
        flux=FLUX,
        trajectory=TOLERANCES,
        waveform=LIKELIHOOD,
        exclude=lambda wc: explicit_priors(wc.case),
        reference_prior=config["sampler"]["reference_prior"],
    threads: 1
    resources:
        runtime=20,
        mem_mb=3000,
    log:
        "logs/fit/{case}_{model}.log",
    benchmark:
        "benchmarks/rules/fit/{case}_{model}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/fit_model.py"


rule posterior:
    input:
        fit="results/{case}/fit_{model}.nc",
        trajectory="results/{case}/injection/trajectory.nc",
        distance="results/{case}/distance.nc",
        flux_table=flux_table_input,
        code=code("sample_posterior.py"),
    output:
        posterior="results/{case}/posterior_{model}.nc",
    params:
        case=case_params(INSPIRAL_KEYS, SKY_KEYS),
        flux=FLUX,
        trajectory=TOLERANCES,
        waveform=LIKELIHOOD,
        sampler=SAMPLER,
        edge=EDGE,
        priors=lambda wc: merged_priors(wc.case),
        reference_prior=config["sampler"]["reference_prior"],
        box_floor=config["sampler"]["box_floor"],
        # not a declared output: Snakemake would delete it with an interrupted job
        checkpoints=lambda wc: f"checkpoints/{wc.case}/posterior_{wc.model}",
    threads: 1
    resources:
        runtime=120,
        mem_mb=3000,
    log:
        "logs/posterior/{case}_{model}.log",
    benchmark:
        "benchmarks/rules/posterior/{case}_{model}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/sample_posterior.py"


rule inference_summary:
    input:
        torque=expand("results/{case}/posterior_torque.nc", case=CASES),
        vacuum=expand("results/{case}/posterior_vacuum.nc", case=CASES),
        fit_torque=expand("results/{case}/fit_torque.nc", case=CASES),
        fit_vacuum=expand("results/{case}/fit_vacuum.nc", case=CASES),
        code=code("summarize_inference.py"),
    output:
        table=report("results/checks/inference.csv", caption="../report/checks.rst", category="Checks"),
    params:
        cases=CASES,
        reference_prior=config["sampler"]["reference_prior"],
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    log:
        "logs/inference_summary/inference_summary.log",
    benchmark:
        "benchmarks/rules/inference_summary/inference_summary.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/summarize_inference.py"


rule residual:
    input:
        fit_torque="results/{case}/fit_torque.nc",
        fit_vacuum="results/{case}/fit_vacuum.nc",
        posterior_torque="results/{case}/posterior_torque.nc",
        posterior_vacuum="results/{case}/posterior_vacuum.nc",
        trajectory="results/{case}/injection/trajectory.nc",
        distance="results/{case}/distance.nc",
        flux_table=flux_table_input,
        code=code("best_fit_residual.py"),
    output:
        residual="results/{case}/residual.nc",
    params:
        case=case_params(INSPIRAL_KEYS, SKY_KEYS),
        flux=FLUX,
        trajectory=TOLERANCES,
        waveform=LIKELIHOOD,
    threads: 1
    resources:
        runtime=20,
        mem_mb=6000,
    log:
        "logs/residual/{case}.log",
    benchmark:
        "benchmarks/rules/residual/{case}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/best_fit_residual.py"

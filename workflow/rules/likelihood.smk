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


rule posterior:
    input:
        flux_table=flux_table_input,
        torques=torque_input,
        fisher="results/{case}/fisher.nc",
    output:
        posterior="results/{case}/{posterior}.nc",
    wildcard_constraints:
        posterior="posterior|posterior_vacuum",
    params:
        case=lambda wc: config["cases"][wc.case],
        flux=config["flux"],
        trajectory=config["trajectory"],
        waveform=config["waveform"],
        sampler=config["sampler"],
        checkpoint=lambda wc: f"checkpoints/{wc.case}/{wc.posterior}.pkl",
    threads: 1
    resources:
        runtime=120,
        mem_mb=3000,
    log:
        "logs/posterior/{case}_{posterior}.log",
    benchmark:
        "benchmarks/rules/posterior/{case}_{posterior}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/sample_posterior.py"


rule inference_summary:
    input:
        torque=expand("results/{case}/posterior.nc", case=CASES),
        vacuum=expand("results/{case}/posterior_vacuum.nc", case=CASES),
    output:
        table="results/checks/inference.csv",
    params:
        cases=CASES,
    threads: 1
    resources:
        runtime=5,
        mem_mb=500,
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
        flux_table=flux_table_input,
        torques=torque_input,
        torque="results/{case}/posterior.nc",
        vacuum="results/{case}/posterior_vacuum.nc",
        fisher="results/{case}/fisher.nc",
    output:
        residual="results/{case}/residual.nc",
    params:
        case=lambda wc: config["cases"][wc.case],
        flux=config["flux"],
        trajectory=config["trajectory"],
        waveform=config["waveform"],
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


rule plot_posteriors:
    input:
        posteriors=expand("results/{case}/posterior.nc", case=CASES),
        residuals=expand("results/{case}/residual.nc", case=CASES),
    output:
        corners=[
            report(f, caption="../report/posteriors.rst", category="Posteriors")
            if f.endswith(".png")
            else f
            for f in expand(
                "results/paper/figures/corner_{kind}_{case}.{ext}",
                kind=["intrinsic", "full"],
                case=CASES,
                ext=["pdf", "png"],
            )
        ],
        residuals=[
            "results/paper/figures/residuals.pdf",
            report(
                "results/paper/figures/residuals.png",
                caption="../report/residuals.rst",
                category="Residuals",
            ),
        ],
        overlay=(
            [
                "results/paper/figures/corner_overlay.pdf",
                report(
                    "results/paper/figures/corner_overlay.png",
                    caption="../report/posteriors.rst",
                    category="Posteriors",
                ),
            ]
            if OVERLAY
            else []
        ),
    params:
        cases=CASES,
        outdir=lambda wc, output: os.path.dirname(output.residuals[0]),
        overlay=OVERLAY,
        surrogate=SURROGATE_CASES,
    threads: 1
    resources:
        runtime=10,
        mem_mb=8000,
    log:
        "logs/plot_posteriors/plot_posteriors.log",
    benchmark:
        "benchmarks/rules/plot_posteriors/plot_posteriors.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/plot_posteriors.py"


rule claims:
    input:
        claims="resources/paper/claims.yaml",
        distances="results/checks/distances.csv",
        plunge="results/checks/vacuum_plunge.csv",
        inference="results/checks/inference.csv",
        torques=expand("results/torques/{case}.nc", case=TABLE_CASES),
        posteriors=expand("results/{case}/posterior.nc", case=CASES),
        residuals=expand("results/{case}/residual.nc", case=CASES),
    output:
        claims="results/paper/claims.md",
    params:
        cases=CASES,
        table_cases=TABLE_CASES,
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

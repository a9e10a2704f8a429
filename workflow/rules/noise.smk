# Noisy data (docs/physics.md section 11): a case's injection plus the noise realisation of a
# seed, analysed in results/{case}/noise{seed}/ with the heterodyned noise term about the
# model's noise-free best fit. Seeds come from cases.<case>.noise_seeds (part of the default
# target) and from noise.study (the opt-in target noise_study).


rule noise_realisation:
    input:
        reference="results/{case}/fit_{model}.nc",
        posterior="results/{case}/posterior_{model}.nc",
        trajectory="results/{case}/injection/trajectory.nc",
        distance="results/{case}/distance.nc",
        flux_table=flux_table_input,
        code=code("noise_realisation.py"),
    output:
        noise="results/{case}/noise{seed}/noise_{model}.nc",
    params:
        case=case_params(INSPIRAL_KEYS, SKY_KEYS),
        flux=FLUX,
        trajectory=TOLERANCES,
        waveform=LIKELIHOOD,
        heterodyne=HETERODYNE,
    threads: 1
    resources:
        runtime=20,
        mem_mb=8000,
    log:
        "logs/noise_realisation/{case}_{seed}_{model}.log",
    benchmark:
        "benchmarks/rules/noise_realisation/{case}_{seed}_{model}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/noise_realisation.py"


rule noisy_fit:
    input:
        noise="results/{case}/noise{seed}/noise_{model}.nc",
        reference="results/{case}/fit_{model}.nc",
        trajectory="results/{case}/injection/trajectory.nc",
        distance="results/{case}/distance.nc",
        torques=torque_input,
        flux_table=flux_table_input,
        code=code("fit_model.py"),
    output:
        fit="results/{case}/noise{seed}/fit_{model}.nc",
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
        "logs/noisy_fit/{case}_{seed}_{model}.log",
    benchmark:
        "benchmarks/rules/noisy_fit/{case}_{seed}_{model}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/fit_model.py"


rule noisy_posterior:
    input:
        fit="results/{case}/noise{seed}/fit_{model}.nc",
        noise="results/{case}/noise{seed}/noise_{model}.nc",
        trajectory="results/{case}/injection/trajectory.nc",
        distance="results/{case}/distance.nc",
        flux_table=flux_table_input,
        code=code("sample_posterior.py"),
    output:
        posterior="results/{case}/noise{seed}/posterior_{model}.nc",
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
        checkpoints=lambda wc: f"checkpoints/{wc.case}/noise{wc.seed}/posterior_{wc.model}",
    threads: 1
    resources:
        runtime=120,
        mem_mb=3000,
    log:
        "logs/noisy_posterior/{case}_{seed}_{model}.log",
    benchmark:
        "benchmarks/rules/noisy_posterior/{case}_{seed}_{model}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/sample_posterior.py"


rule noisy_likelihood_check:
    input:
        fit="results/{case}/noise{seed}/fit_{model}.nc",
        posterior="results/{case}/noise{seed}/posterior_{model}.nc",
        noise="results/{case}/noise{seed}/noise_{model}.nc",
        trajectory="results/{case}/injection/trajectory.nc",
        distance="results/{case}/distance.nc",
        flux_table=flux_table_input,
        code=code("likelihood_check.py"),
    output:
        check="results/{case}/noise{seed}/likelihood_check_{model}.nc",
    params:
        case=case_params(INSPIRAL_KEYS, SKY_KEYS),
        flux=FLUX,
        trajectory=TOLERANCES,
        waveform=LIKELIHOOD,
        likelihood=NOISY_CHECK,
    threads: 1
    resources:
        runtime=60,
        mem_mb=8000,
    log:
        "logs/noisy_likelihood_check/{case}_{seed}_{model}.log",
    benchmark:
        "benchmarks/rules/noisy_likelihood_check/{case}_{seed}_{model}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/likelihood_check.py"


rule noise_study:
    input:
        noisy=lambda wc: noisy_products("posterior", STUDY_RUNS),
        checks=lambda wc: noisy_products("likelihood_check", STUDY_RUNS),
        noise_free=lambda wc: [f"results/{c}/posterior_{m}.nc" for c, _ in STUDY_RUNS
                               for m in NOISE_MODELS],
        code=code("summarize_noise.py"),
    output:
        table="results/noise/bias.csv",
        markdown="results/noise/bias.md",
        checks="results/noise/likelihood_accuracy.csv",
    params:
        runs=STUDY_RUNS,
        models=NOISE_MODELS,
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    log:
        "logs/noise_study/noise_study.log",
    benchmark:
        "benchmarks/rules/noise_study/noise_study.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/summarize_noise.py"

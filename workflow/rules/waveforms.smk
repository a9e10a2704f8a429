# The injection's SNR-calibrated distance and its full-rate LISA channels, from the stored
# inspiral.


rule distance:
    input:
        trajectory="results/{case}/injection/trajectory.nc",
        code=code("calibrate_distance.py"),
    output:
        distance="results/{case}/distance.nc",
    params:
        case=case_params(("M1", "q", "a", "T_obs", "snr"), SKY_KEYS),
        waveform=NOISE,
    threads: 1
    resources:
        runtime=10,
        mem_mb=4000,
    log:
        "logs/distance/{case}.log",
    benchmark:
        "benchmarks/rules/distance/{case}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/calibrate_distance.py"


rule injection_waveform:
    input:
        trajectory="results/{case}/injection/trajectory.nc",
        distance="results/{case}/distance.nc",
        code=code("injection_waveform.py"),
    output:
        waveform="results/{case}/injection/waveform.nc",
    params:
        case=case_params(("M1", "q", "a", "T_obs"), SKY_KEYS),
        dt_s=config["waveform"]["dt_s"],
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
        distances=expand("results/{case}/distance.nc", case=CASES),
        code=code("summarize_distances.py"),
    output:
        table=report("results/checks/distances.csv", caption="../report/checks.rst", category="Checks"),
    params:
        cases=CASES,
        paper={c: config["cases"][c].get("paper", {}).get("D_L_Gpc") for c in CASES},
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

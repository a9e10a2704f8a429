# The opt-in coverage (P-P) test (docs/physics.md section 12): `snakemake --cores 2 coverage`.
# One job per injection, so that it runs unchanged one SLURM job each.


rule coverage_injection:
    input:
        fit=lambda wc: f"results/{COVERAGE['case']}/fit_torque.nc",
        trajectory=lambda wc: f"results/{COVERAGE['case']}/injection/trajectory.nc",
        distance=lambda wc: f"results/{COVERAGE['case']}/distance.nc",
        flux_table=flux_table_input,
        code=code("coverage_injection.py"),
    output:
        injection="results/coverage/injections/{index}.nc",
    params:
        case_name=COVERAGE.get("case"),
        case=lambda wc: case_keys(config["cases"][COVERAGE["case"]], INSPIRAL_KEYS, SKY_KEYS),
        coverage=select(COVERAGE, ["case", "half_width_sigma", "n_range", "n_step",
                                    "support_bisections", "stop_outside", "seed", "nlive",
                                    "maxcall", "n_bins", "max_rounds", "max_cell_spread"]),
        flux=FLUX,
        trajectory=TOLERANCES,
        waveform=LIKELIHOOD,
        heterodyne=COVERAGE_HETERODYNE,
        sampler=SAMPLER,
        edge=EDGE,
        priors=lambda wc: merged_priors(COVERAGE["case"]),
        reference_prior=config["sampler"]["reference_prior"],
        box_floor=config["sampler"]["box_floor"],
        checkpoints=lambda wc: f"checkpoints/coverage/{wc.index}",
    wildcard_constraints:
        index=r"\d+",
    threads: 1
    resources:
        runtime=480,
        mem_mb=3000,
    log:
        "logs/coverage_injection/{index}.log",
    benchmark:
        "benchmarks/rules/coverage_injection/{index}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/coverage_injection.py"


rule coverage:
    input:
        injections=expand("results/coverage/injections/{index}.nc",
                          index=range(COVERAGE.get("n_injections", 0))),
        code=code("coverage_pp.py"),
    output:
        pp="results/coverage/pp.nc",
        ks="results/coverage/ks.csv",
        pdf="results/coverage/pp.pdf",
        png="results/coverage/pp.png",
    params:
        case_name=COVERAGE.get("case"),
        coverage=COVERAGE,
    threads: 1
    resources:
        runtime=10,
        mem_mb=2000,
    log:
        "logs/coverage/coverage.log",
    benchmark:
        "benchmarks/rules/coverage/coverage.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/coverage_pp.py"

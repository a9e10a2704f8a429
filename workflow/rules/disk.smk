# Disk-model inversion of the (A, n) posteriors (paper Sec. V, Fig. 6).


rule disk_inversion:
    input:
        posterior="results/{case}/posterior_torque.nc",
        code=code("disk_inversion.py"),
    output:
        disk="results/{case}/disk_{disk_model}.nc",
    wildcard_constraints:
        disk_model="|".join(DISK_MODELS),
    params:
        case=case_params(("M1", "alpha", "Sigma0")),
        disk=select(config.get("disk", {}), ["log10_alpha", "log10_f_Edd"]),
    threads: 1
    resources:
        runtime=5,
        mem_mb=2000,
    log:
        "logs/disk_inversion/{case}_{disk_model}.log",
    benchmark:
        "benchmarks/rules/disk_inversion/{case}_{disk_model}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/disk_inversion.py"

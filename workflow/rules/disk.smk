# Disk-model inversion of the (A, n) posteriors (paper Sec. V, Fig. 7).


rule disk_inversion:
    input:
        posterior="results/{case}/posterior.nc",
    output:
        disk="results/{case}/disk_{model}.nc",
    wildcard_constraints:
        model="constant_mach|constant_opacity",
    params:
        case=lambda wc: config["cases"][wc.case],
        disk=config.get("disk", {}),
    threads: 1
    resources:
        runtime=5,
        mem_mb=2000,
    log:
        "logs/disk_inversion/{case}_{model}.log",
    benchmark:
        "benchmarks/rules/disk_inversion/{case}_{model}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/disk_inversion.py"


rule plot_disk:
    input:
        disks=expand(
            "results/{{case}}/disk_{model}.nc", model=["constant_mach", "constant_opacity"]
        ),
    output:
        pdf="results/paper/figures/disk_{case}.pdf",
        png=report(
            "results/paper/figures/disk_{case}.png",
            caption="../report/disk.rst",
            category="Disk inversion",
        ),
    threads: 1
    resources:
        runtime=5,
        mem_mb=1000,
    log:
        "logs/plot_disk/{case}.log",
    benchmark:
        "benchmarks/rules/plot_disk/{case}.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/plot_disk.py"

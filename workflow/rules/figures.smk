# The paper's figures, drawn only from the netCDF products (restyling reruns no computation).


rule plot_torques:
    input:
        torques=expand("results/torques/{case}.nc", case=TABLE_CASES),
        code=code("plot_torques.py"),
    output:
        pdf="results/paper/figures/torques.pdf",
        png=report(
            "results/paper/figures/torques.png",
            caption="../report/torques.rst",
            category="Figures",
        ),
    params:
        cases=TABLE_CASES,
    threads: 1
    resources:
        runtime=5,
        mem_mb=2000,
    log:
        "logs/plot_torques/plot_torques.log",
    benchmark:
        "benchmarks/rules/plot_torques/plot_torques.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/plot_torques.py"


rule plot_corners:
    input:
        posteriors=expand("results/{case}/posterior_torque.nc", case=CASES),
        profiles=expand("results/{case}/n_profile.nc", case=CASES),
        code=code("plot_posteriors.py"),
    output:
        corners=[
            report(f, caption="../report/posteriors.rst", category="Figures")
            if f.endswith(".png")
            else f
            for f in expand(
                "results/paper/figures/corner_{kind}_{case}.{ext}",
                kind=["intrinsic", "full"],
                case=CASES,
                ext=["pdf", "png"],
            )
        ],
        overlay=(
            [
                "results/paper/figures/corner_overlay.pdf",
                report(
                    "results/paper/figures/corner_overlay.png",
                    caption="../report/overlay.rst",
                    category="Figures",
                ),
            ]
            if OVERLAY
            else []
        ),
    params:
        cases=CASES,
        outdir=lambda wc, output: os.path.dirname(output.corners[0]),
        overlay=OVERLAY,
        surrogate=SURROGATE_CASES,
    threads: 1
    resources:
        runtime=10,
        mem_mb=4000,
    log:
        "logs/plot_corners/plot_corners.log",
    benchmark:
        "benchmarks/rules/plot_corners/plot_corners.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/plot_posteriors.py"


rule plot_residuals:
    input:
        residuals=expand("results/{case}/residual.nc", case=CASES),
        code=code("plot_residuals.py"),
    output:
        pdf="results/paper/figures/residuals.pdf",
        png=report(
            "results/paper/figures/residuals.png",
            caption="../report/residuals.rst",
            category="Figures",
        ),
    params:
        cases=CASES,
        surrogate=SURROGATE_CASES,
    threads: 1
    resources:
        runtime=5,
        mem_mb=2000,
    log:
        "logs/plot_residuals/plot_residuals.log",
    benchmark:
        "benchmarks/rules/plot_residuals/plot_residuals.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/plot_residuals.py"


rule plot_disk:
    input:
        disks=expand("results/{{case}}/disk_{disk_model}.nc", disk_model=DISK_MODELS),
        code=code("plot_disk.py"),
    output:
        pdf="results/paper/figures/disk_{case}.pdf",
        png=report(
            "results/paper/figures/disk_{case}.png",
            caption="../report/disk.rst",
            category="Figures",
        ),
    params:
        surrogate=lambda wc: wc.case in SURROGATE_CASES,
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

# The Teukolsky flux table. The default DAG never runs this rule: it reads the committed
# resources/fluxes/ file. `snakemake --cores 2 flux_table` regenerates it (about 30 minutes on
# two cores), resuming from the point cache resources/fluxes/teukolsky_points.jsonl, which is
# not a declared output so an interrupted build keeps its finished points.


rule flux_table:
    input:
        code=code("build_flux_table.py"),
    output:
        table="results/fluxes/teukolsky_circular_equatorial.nc",
    params:
        grid=select(config["flux"].get("grid", {}), ["n_spin", "n_x", "a_max", "r_max", "rel_tol"]),
        cache="resources/fluxes/teukolsky_points.jsonl",
    # flux.grid.workers sets how many pybhpt processes run at once, not what they compute
    threads: config["flux"].get("grid", {}).get("workers", 2)
    resources:
        runtime=180,
        mem_mb=4000,
    log:
        "logs/flux_table/flux_table.log",
    benchmark:
        "benchmarks/rules/flux_table/flux_table.tsv"
    conda:
        "../envs/emrigas.yaml"
    script:
        "../scripts/build_flux_table.py"

# Regenerates "The implications of stochastic gas torques for asymmetric binaries in the LISA
# band". Run from this directory: `snakemake --cores 2` (README.md).
import os

from snakemake.utils import min_version

from emrigas.numerics import pinned_environment

min_version("9.0")

# Every job runs with the BLAS and numpy kernels pinned (on x86-64 with AVX2 and FMA), so that
# its numbers do not depend on which CPU ran it (workflow/emrigas/numerics.py); jobs inherit
# this process's environment, on a SLURM node too (the job's snakemake parses this file).
os.environ.update(pinned_environment())


# The paper's config unless --configfile names another (config files are deep-merged, so a
# small test config must not be merged into the paper's cases).
if not workflow.config_settings.configfiles:

    configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/fluxes.smk"
include: "workflow/rules/torques.smk"
include: "workflow/rules/trajectories.smk"
include: "workflow/rules/waveforms.smk"
include: "workflow/rules/inference.smk"
include: "workflow/rules/noise.smk"
include: "workflow/rules/coverage.smk"
include: "workflow/rules/checks.smk"
include: "workflow/rules/disk.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/paper.smk"


rule all:
    input:
        final_targets(),
    default_target: True

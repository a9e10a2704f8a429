# Snakemake profile for a SLURM cluster (snakemake-executor-plugin-slurm, pinned in
# environment.txt). Run from the repository root on the login node:
#     snakemake --profile profiles/slurm
# Set your account and partition below (or override: --default-resources slurm_account=...).
executor: slurm
jobs: 50                 # jobs queued at once
latency-wait: 60         # shared filesystems can lag behind the job's end
retries: 1
rerun-incomplete: true   # a job killed by its time limit resumes (samplers: from checkpoint)
printshellcmds: true
default-resources:
  slurm_account: "CHANGE_ME"
  slurm_partition: "CHANGE_ME"
  runtime: 30            # minutes
  mem_mb: 2000
# Per-rule resources (the rules' own `resources:` are the defaults; these suit a cluster with
# slower cores and make room for the paper's full-rate waveforms).
set-resources:
  flux_table:
    runtime: 240
    mem_mb: 8000
    cpus_per_task: 16
  injection_waveform:
    runtime: 30
    mem_mb: 6000
  fisher:
    runtime: 20
    mem_mb: 2000
  likelihood_check:
    runtime: 90
    mem_mb: 8000
  posterior:
    runtime: 240
    mem_mb: 4000
  residual:
    runtime: 30
    mem_mb: 8000
  plot_posteriors:
    runtime: 20
    mem_mb: 8000
set-threads:
  flux_table: 16

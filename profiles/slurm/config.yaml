# Snakemake profile for a SLURM cluster (snakemake-executor-plugin-slurm, pinned in
# environment.txt). Run from the repository root on the login node:
#     snakemake --profile profiles/slurm
# Jobs go to the cluster's default partition without an account; if yours needs them, add
#     --default-resources slurm_account=<account> slurm_partition=<partition>
# Tested end to end on a single-node SLURM 22.05 (tests/test_slurm.py; README, "Running on a
# cluster").
executor: slurm
jobs: 50                 # jobs queued at once
latency-wait: 60         # shared filesystems can lag behind the job's end
retries: 1               # a cancelled or requeued job is resubmitted once ...
rerun-incomplete: true   # ... and a sampler resumes from its checkpoint
printshellcmds: true
# squeue --states=all sees finished jobs for MinJobAge seconds; the plugin falls back to sacct
# where MinJobAge is too short, and sacct needs no accounting database
slurm-status-command: squeue
default-resources:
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
  fit:
    runtime: 60
    mem_mb: 3000
  likelihood_check:
    runtime: 90
    mem_mb: 8000
  posterior:
    runtime: 240
    mem_mb: 4000
  noisy_posterior:
    runtime: 240
    mem_mb: 4000
  coverage_injection:
    runtime: 480         # 600 live points per slice: 23-72 min an injection on the 2-core EPYC
    mem_mb: 3000
  residual:
    runtime: 30
    mem_mb: 8000
set-threads:
  flux_table: 16

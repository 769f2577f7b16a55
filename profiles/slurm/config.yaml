# Example workflow profile for a SLURM cluster, through snakemake-executor-plugin-slurm
# (pip install -e .[cluster]). Run from a login node:
#   snakemake --workflow-profile profiles/slurm
# Nothing in the workflow is cluster-specific: each rule declares `threads` and
# `resources` (mem_mb, runtime in minutes), which the plugin turns into sbatch requests.
executor: slurm
jobs: 100                 # jobs queued at once
latency-wait: 60          # shared file systems show new files late
rerun-incomplete: true
retries: 1
show-failed-logs: true
default-resources:
  mem_mb: 1000
  runtime: 30
  # Site-specific: uncomment and set for your cluster (or pass --default-resources).
  # slurm_account: my_account
  # slurm_partition: my_partition
# Per-rule overrides, e.g. a large study's sweep blocks:
set-resources:
  aggregate:
    mem_mb: 4000

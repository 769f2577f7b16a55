# Workflow profile used automatically by `snakemake` in this directory (local runs).
# Override any key on the command line (e.g. `snakemake -c8`), or use another profile:
# `snakemake --workflow-profile profiles/slurm` (see README, "Running on a cluster").
cores: all
# Outputs are written atomically, so a job killed mid-way leaves no file with its final
# name; an output whose job was killed after the rename is complete, and re-running it
# is safe. This makes a re-run after an interruption continue without asking.
rerun-incomplete: true
show-failed-logs: true

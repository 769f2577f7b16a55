# cradle: Stokes' cradle parameter studies (Donahue et al. 2010) as a Snakemake workflow.
#
#   snakemake -c2                      build every default target
#   snakemake -c2 results/table2.nc    one study's dataset
#   snakemake -n                       dry run: what would run, and why
#
# Studies are defined in config/config.yaml (see README, "Workflow"). The config is
# validated (duplicate keys, JSON schema, then cradle's physics checks) in
# workflow/rules/common.smk before any job is scheduled.
#
# HOW TO ADD A RULES FILE (figures, benchmarks, ...):
#   1. add one `include:` line to the block marked below;
#   2. in your rules file, register the outputs a bare `snakemake` should build:
#          if "fig5" in STUDIES:                     # only when its study is configured,
#              DEFAULT_TARGETS.append("results/figures/fig5.png")   # so other configs still parse
#      STUDIES (cradle.config.study.Studies), RESULTS ("results") and DEFAULT_TARGETS come from
#      common.smk; a study's dataset is STUDIES["name"].dataset_path(RESULTS), and the
#      aggregate rule builds it on demand;
#   3. every global more than one file reads, and every function, goes into common.smk (rules
#      files hold rules; `snakemake --lint` checks it); every rule gets a log, a benchmark and
#      resources (mem_mb, runtime); a job that reads the data library takes LIBRARY_DIGEST as its
#      `library` param and, where its output is a NetCDF file, `library_stale_inputs` as an input.
# `rule all` comes after the includes, so it sees every registration.

from snakemake.utils import min_version

min_version("8.12")


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/compile.smk"
include: "workflow/rules/sweeps.smk"
# ---- further rules files: one include line each, below this line ----
include: "workflow/rules/figures.smk"
include: "workflow/rules/uncertainty.smk"
include: "workflow/rules/simultaneous.smk"
include: "workflow/rules/work_precision.smk"
include: "workflow/rules/regime_maps.smk"
include: "workflow/rules/bench.smk"
include: "workflow/rules/table2_extended.smk"
include: "workflow/rules/calibration.smk"
include: "workflow/rules/piezoviscous.smk"
include: "workflow/rules/chains.smk"
include: "workflow/rules/chain_studies.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/job_worker.smk"


# ---- end of includes ----


rule all:
    default_target: True
    input:
        DEFAULT_TARGETS,

# Speed against accuracy (issue 5; cradle.workprecision; README "Performance" and "Which
# method to trust when"). Every entry of the top-level `work_precision:` mapping of
# config/config.yaml is one study, validated at parse time by
# cradle.workprecision.studies_from_config (errors name the key). Outputs per study:
#   results/<name>.nc, results/figures/<name>.png and .pdf
# Entries with `default: true` are default targets; the others are built by name, e.g.
#   snakemake -c2 work_precision_full      (all tolerances 1e-3..1e-12, several minutes)
# Timings are wall times: the rule asks for every core so that no other job shares them.

from cradle.params import build_library as _wp_build_library
from cradle.study import load_raw_library as _wp_load_raw_library
from cradle.workprecision import studies_from_config as _wp_studies_from_config

if config.get("work_precision"):
    try:
        _WP_RAW_LIB = _wp_load_raw_library(config, base_dir=".")
        WP_STUDIES = _wp_studies_from_config(
            config["work_precision"],
            _wp_build_library(_WP_RAW_LIB["materials"], _WP_RAW_LIB["oils"], _WP_RAW_LIB["cases"]),
        )
    except CradleInputError as exc:
        raise WorkflowError(f"invalid config: {exc}") from None

    rule work_precision_study:
        output:
            nc=f"{RESULTS}/{{wp}}.nc",
            png=f"{RESULTS}/figures/{{wp}}.png",
            pdf=f"{RESULTS}/figures/{{wp}}.pdf",
        params:
            library=lambda w: canonical_json(_WP_RAW_LIB),
            entry=lambda w: canonical_json(config["work_precision"][w.wp]),
        log:
            f"{RESULTS}/logs/benchmarks/{{wp}}.log",
        benchmark:
            f"{RESULTS}/benchmarks/{{wp}}.tsv"
        wildcard_constraints:
            wp=names_regex(WP_STUDIES),
        threads: workflow.cores
        resources:
            mem_mb=1000,
            runtime=30,
        script:
            "../scripts/work_precision.py"

    for _wp_name, (_wp_spec, _wp_default) in WP_STUDIES.items():
        if _wp_default:
            DEFAULT_TARGETS += [f"{RESULTS}/{_wp_name}.nc", f"{RESULTS}/figures/{_wp_name}.png"]

    # Named targets: `snakemake -c2 <name>` builds one study.
    for _wp_name in WP_STUDIES:

        rule:
            name:
                _wp_name
            input:
                f"{RESULTS}/{_wp_name}.nc",
                f"{RESULTS}/figures/{_wp_name}.png",
                f"{RESULTS}/figures/{_wp_name}.pdf",

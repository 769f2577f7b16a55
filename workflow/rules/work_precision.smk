# Speed against accuracy (cradle.analysis.workprecision; README "Performance" and "Which
# method to trust when"). Every entry of the top-level `work_precision:` mapping of
# config/config.yaml is one study, validated at parse time by
# cradle.config.validate (errors name the key). Outputs per study:
#   results/<name>.nc, results/figures/<name>.png and .pdf
# Entries with `default: true` are default targets; the others are built by name, e.g.
#   snakemake -c2 work_precision_full      (all tolerances 1e-3..1e-12, several minutes)
# Timings are wall times of single-threaded calls, so the study runs one thread: Snakemake
# gives every job of a local run its own cores (and caps numba's threads at a job's `threads`
# through OMP_NUM_THREADS), so no other job shares its core and no core idles while it runs.

if WP_STUDIES:

    rule work_precision_study:
        input:
            kernels=kernels("closed_form", "compiled_ode"),
            stale=library_stale_inputs(f"{RESULTS}/{{wp}}.nc"),
        output:
            nc=f"{RESULTS}/{{wp}}.nc",
            png=report(
                f"{RESULTS}/figures/{{wp}}.png",
                caption="../report/work_precision.rst",
                category="Work-precision",
                labels={"name": "{wp}"},
            ),
            pdf=f"{RESULTS}/figures/{{wp}}.pdf",
        log:
            f"{RESULTS}/logs/benchmarks/{{wp}}.log",
        benchmark:
            f"{RESULTS}/benchmarks/{{wp}}.tsv"
        wildcard_constraints:
            wp=names_regex(WP_STUDIES),
        # the longest job of the default run: started before the short ones, so that the
        # other core runs them beside it instead of this one running last on its own
        priority: 30
        threads: 1
        resources:
            mem_mb=1000,
            runtime=30,
        params:
            library=LIBRARY_DIGEST,
            entry=lambda w: canonical_json(config["work_precision"][w.wp]),
            max_lanes=MAX_LANES,
        script:
            "../scripts/work_precision.py"

    for _wp_name, (_wp_spec, _wp_default) in WP_STUDIES.items():
        if _wp_default:
            DEFAULT_TARGETS += [
                f"{RESULTS}/{_wp_name}.nc",
                f"{RESULTS}/figures/{_wp_name}.png",
            ]
    # Named targets: `snakemake -c2 <name>` builds one study.
    for _wp_name in WP_STUDIES:

        rule:
            name:
                _wp_name
            input:
                f"{RESULTS}/{_wp_name}.nc",
                f"{RESULTS}/figures/{_wp_name}.png",
                f"{RESULTS}/figures/{_wp_name}.pdf",

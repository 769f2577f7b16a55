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
# A regime map times the parallel kernel, so it gets every core of a local run (--cores) or,
# on a cluster where --cores is not set, the threads the profile sets (profiles/slurm).

WP_STUDIES = CFG.work_precision

if WP_STUDIES:

    rule work_precision_study:
        input:
            kernels("closed_form", "compiled_ode"),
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
        threads: 1
        resources:
            mem_mb=1000,
            runtime=30,
        params:
            library=lambda w: LIBRARY_DIGEST,
            entry=lambda w: canonical_json(config["work_precision"][w.wp]),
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


# Regime maps at scale (cradle.analysis.regime): every entry of the top-level `regime_maps:` mapping
# is a full St x p_gt grid of three-body outcomes (closed form, every point evaluated) with
# the traced St_c,1-2 and St_c,2-3 drawn on it. Outputs results/regime/<name>.nc and
# results/figures/<name>.png; `snakemake -c2 <name>` builds one.
RM_STUDIES = CFG.regime_maps

if RM_STUDIES:

    rule regime_map_study:
        input:
            kernels("closed_form"),
        output:
            nc=f"{RESULTS}/regime/{{rmap}}.nc",
            png=report(
                f"{RESULTS}/figures/{{rmap}}.png",
                caption="../report/regime_map.rst",
                category="Regime maps",
                labels={"name": "{rmap}"},
            ),
        log:
            f"{RESULTS}/logs/benchmarks/regime_{{rmap}}.log",
        benchmark:
            f"{RESULTS}/benchmarks/regime_{{rmap}}.tsv"
        wildcard_constraints:
            rmap=names_regex(RM_STUDIES),
        threads: benchmark_threads
        resources:
            mem_mb=2000,
            runtime=10,
        params:
            library=lambda w: LIBRARY_DIGEST,
            entry=lambda w: canonical_json(config["regime_maps"][w.rmap]),
        script:
            "../scripts/regime_map.py"

    for _rm_name, _rm_entry in RM_STUDIES.items():
        if _rm_entry["default"]:
            DEFAULT_TARGETS += [
                f"{RESULTS}/regime/{_rm_name}.nc",
                f"{RESULTS}/figures/{_rm_name}.png",
            ]

        rule:
            name:
                _rm_name
            input:
                f"{RESULTS}/regime/{_rm_name}.nc",
                f"{RESULTS}/figures/{_rm_name}.png",


# `cradle bench` (cradle/bench/) as a named target: `snakemake -c2 bench` writes its lines to
# results/bench.txt, which the docs' performance page shows (docs/gen_results.py). Not a default
# target: it takes minutes and wants a quiet machine (every core of a local run).
rule bench:
    input:
        kernels(*KERNEL_GROUPS),
    output:
        f"{RESULTS}/bench.txt",
    log:
        f"{RESULTS}/logs/benchmarks/bench.log",
    benchmark:
        f"{RESULTS}/benchmarks/bench.tsv"
    threads: benchmark_threads
    resources:
        mem_mb=4000,
        runtime=30,
    shell:
        "python -m cradle bench > {output} 2> {log}"

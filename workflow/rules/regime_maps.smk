# Regime maps at scale (cradle.analysis.regime): every entry of the top-level `regime_maps:` mapping
# is a full St x p_gt grid of three-body outcomes (closed form, every point evaluated) with
# the traced St_c,1-2 and St_c,2-3 drawn on it. Outputs results/regime/<name>.nc and
# results/figures/<name>.png; `snakemake -c2 <name>` builds one. A regime map times the parallel
# kernel, so it gets every core of a local run (--cores) or, on a cluster where --cores is not
# set, the threads the profile sets (profiles/slurm).
if RM_STUDIES:

    rule regime_map_study:
        input:
            kernels=kernels("closed_form"),
            stale=library_stale_inputs(f"{RESULTS}/regime/{{rmap}}.nc"),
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
            library=LIBRARY_DIGEST,
            entry=lambda w: canonical_json(config["regime_maps"][w.rmap]),
        script:
            "../scripts/regime_map.py"

    for _rm_name, _rm_entry in RM_STUDIES.items():
        if _rm_entry.default:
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

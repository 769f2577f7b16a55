# Uncertainty of the regime map: for every study of the top-level `uncertainty:`
# mapping of config/config.yaml, the outcome sets over the input box (cradle.analysis.uncertainty).
# Validated at parse time by cradle.config.uncertainty.studies_from_config (names the key, value
# and allowed range). Outputs per study: results/uncertainty/<study>.nc (CF flag masks),
# .png (robust/ambiguous bars), _table2.md (robustness column), _claim11.json; the study
# with `table2: true` in UNCERTAINTY_TABLE2 below also gives results/table2_robustness.md.

if UNC_STUDIES:

    rule uncertainty_study:
        input:
            kernels=kernels("closed_form"),
            stale=library_stale_inputs(f"{UNC_DIR}/{{ustudy}}.nc"),
        output:
            nc=f"{UNC_DIR}/{{ustudy}}.nc",
            png=report(
                f"{UNC_DIR}/{{ustudy}}.png",
                caption="../report/uncertainty.rst",
                category="Uncertainty",
                labels={"name": "outcome bands ({ustudy})"},
            ),
            table=f"{UNC_DIR}/{{ustudy}}_table2.md",
            claim11=f"{UNC_DIR}/{{ustudy}}_claim11.json",
        log:
            f"{RESULTS}/logs/uncertainty/{{ustudy}}.log",
        benchmark:
            f"{RESULTS}/benchmarks/uncertainty/{{ustudy}}.tsv"
        wildcard_constraints:
            ustudy=names_regex(UNC_STUDIES),
        threads: 1
        resources:
            mem_mb=1000,
            runtime=10,
        params:
            library=lambda w: LIBRARY_DIGEST,
            entry=lambda w: canonical_json(config["uncertainty"][w.ustudy]),
            max_lanes=MAX_LANES,
        script:
            "../scripts/uncertainty.py"

    DEFAULT_TARGETS += [
        f"{UNC_DIR}/{s}.{ext}" for s in UNC_STUDIES for ext in ("nc", "png")
    ]
    # The Table 2 robustness column (a separate file).
    if "table2" in UNC_STUDIES:

        rule uncertainty_table2_robustness:
            input:
                f"{UNC_DIR}/table2_table2.md",
            output:
                f"{RESULTS}/table2_robustness.md",
            log:
                f"{RESULTS}/logs/uncertainty/table2_robustness.log",
            benchmark:
                f"{RESULTS}/benchmarks/uncertainty/table2_robustness.tsv"
            localrule: True
            threads: 1
            resources:
                mem_mb=100,
                runtime=1,
            shell:
                "cp {input} {output} 2> {log}"

        DEFAULT_TARGETS.append(f"{RESULTS}/table2_robustness.md")

# The simultaneous three-body model (cradle.solvers.simultaneous.model). Driven by the top-level
# `simultaneous:` section of config/config.yaml, validated at parse time by
# cradle.config.simultaneous.check_config. Part of the default target (tools/time_default_run.py
# times the whole default run); also a named target of its own:
#
#   snakemake -c2 simultaneous
#
# builds the study dataset (results/<study>.nc: series `current` and `simultaneous` on one
# grid, through the common study rules), the per-case series-vs-simultaneous traces (one
# job), Table 2 with the simultaneous model (results/table2_simultaneous.md), the claim-12
# entry of the reproduction report, the e_w figure and the integrator's work-precision chart.

if SIM_CFG is not None:

    # One job for every case: each case takes seconds, a job start about a second.
    rule simultaneous_compare:
        input:
            kernels=kernels("closed_form", "simultaneous"),
            stale=library_stale_inputs(
                *expand(f"{SIM_DIR}/compare/{{case}}.json", case=SIM_CFG.cases)
            ),
        output:
            expand(f"{SIM_DIR}/compare/{{case}}.json", case=SIM_CFG.cases),
        log:
            f"{RESULTS}/logs/simultaneous/compare.log",
        benchmark:
            f"{RESULTS}/benchmarks/simultaneous/compare.tsv"
        threads: 1
        resources:
            mem_mb=1000,
            runtime=10,
        params:
            library=lambda w: LIBRARY_DIGEST,
            settings=lambda w: canonical_json(
                {
                    k: plain(getattr(SIM_CFG, k))
                    for k in ("p_gt", "st_range", "n_grid", "rtol")
                }
            ),
            cases=canonical_json(list(SIM_CFG.cases)),
        script:
            "../scripts/simultaneous_compare.py"

    rule simultaneous_table:
        input:
            rows=expand(f"{SIM_DIR}/compare/{{case}}.json", case=SIM_CFG.cases),
        output:
            md=f"{RESULTS}/table2_simultaneous.md",
            csv=f"{SIM_DIR}/table2_simultaneous.csv",
            claim=f"{SIM_DIR}/claim12.md",
        log:
            f"{RESULTS}/logs/simultaneous/table.log",
        benchmark:
            f"{RESULTS}/benchmarks/simultaneous/table.tsv"
        localrule: True
        threads: 1
        resources:
            mem_mb=1000,
            runtime=5,
        script:
            "../scripts/simultaneous_table.py"

    rule simultaneous_figure:
        input:
            nc=STUDIES[SIM_CFG.study].dataset_path(RESULTS),
            rows=expand(f"{SIM_DIR}/compare/{{case}}.json", case=SIM_CFG.figure_cases),
        output:
            report(
                f"{SIM_DIR}/simultaneous_ew.png",
                caption="../report/simultaneous.rst",
                category="Simultaneous model",
                labels={"name": "e_w against St, series and simultaneous"},
            ),
        log:
            f"{RESULTS}/logs/simultaneous/figure.log",
        benchmark:
            f"{RESULTS}/benchmarks/simultaneous/figure.tsv"
        threads: 1
        resources:
            mem_mb=1000,
            runtime=10,
        params:
            library=lambda w: LIBRARY_DIGEST,
            settings=lambda w: canonical_json(
                {
                    k: plain(getattr(SIM_CFG, k))
                    for k in ("figure_cases", "st_max_figure")
                }
            ),
        script:
            "../scripts/simultaneous_figures.py"

    # runs the simultaneous kernels only (no closed form); a long job, started before the short ones
    rule simultaneous_work_precision:
        input:
            kernels=kernels("simultaneous"),
        output:
            csv=f"{SIM_DIR}/work_precision.csv",
            png=report(
                f"{SIM_DIR}/work_precision.png",
                caption="../report/simultaneous_work_precision.rst",
                category="Simultaneous model",
                labels={"name": "work-precision of the integrator (figure)"},
            ),
        log:
            f"{RESULTS}/logs/simultaneous/work_precision.log",
        benchmark:
            f"{RESULTS}/benchmarks/simultaneous/work_precision.tsv"
        priority: 20
        threads: 1
        resources:
            mem_mb=1000,
            runtime=20,
        params:
            library=lambda w: LIBRARY_DIGEST,
            settings=lambda w: canonical_json(plain(SIM_CFG.work_precision)),
        script:
            "../scripts/simultaneous_work_precision.py"

    rule simultaneous:
        input:
            rules.simultaneous_table.output,
            rules.simultaneous_figure.output,
            rules.simultaneous_work_precision.output,

    DEFAULT_TARGETS += [
        f"{RESULTS}/table2_simultaneous.md",
        f"{SIM_DIR}/claim12.md",
        f"{SIM_DIR}/simultaneous_ew.png",
        f"{SIM_DIR}/work_precision.png",
    ]

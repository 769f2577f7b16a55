# Figures 5-12, the data they need (critical Stokes numbers, traced regime boundaries),
# the reproduction report and the captions of `snakemake --report`. Physics lives in
# cradle.analysis.boundaries / cradle.report.claims; drawing in cradle.plot.figures; the scripts only adapt.
#
# Everything is driven by the `figures:` section of config/config.yaml, validated at parse
# time (before any job) with the rest of the config (cradle.config.validate).

FIG_NAMES = list(FIGURE_SETTINGS)
# report labels; zero-padded because the report sorts labels as text
FIG_TITLES = {f: f"Figure {f[3:]}" for f in FIG_NAMES}

if FIG_CFG is not None:

    # Each job's params are its own slice of the `figures:` section (common.smk, FIGURE_SETTINGS):
    # editing one figure's settings re-runs that figure only.
    _study_nc = lambda name: STUDIES[name].dataset_path(RESULTS)  # noqa: E731

    FIG_INPUTS = {
        "fig05": [_study_nc(FIG_CFG.threebody_study), f"{FIG_DATA}/critical.nc"],
        "fig06": [f"{FIG_DATA}/fig06_boundaries.nc"],
        "fig07": [_study_nc(s) for s in FIG_CFG.twobody_studies]
        + [f"{FIG_DATA}/critical_two_body.nc"],
        "fig08": [_study_nc(FIG_CFG.threebody_study), f"{FIG_DATA}/critical.nc"],
        "fig09": [f"{FIG_DATA}/fig09_boundaries.nc"],
        "fig10": [_study_nc(FIG_CFG.threebody_study), f"{FIG_DATA}/critical.nc"],
        "fig11": [_study_nc(FIG_CFG.threebody_study), f"{FIG_DATA}/critical.nc"],
        "fig12": [_study_nc(FIG_CFG.threebody_study), f"{FIG_DATA}/critical.nc"],
    }

    rule figure_critical:
        input:
            kernels=kernels("closed_form", "ehd"),
            stale=library_stale_inputs(
                f"{FIG_DATA}/critical.nc", f"{FIG_DATA}/critical_two_body.nc"
            ),
        output:
            three_body=f"{FIG_DATA}/critical.nc",
            two_body=f"{FIG_DATA}/critical_two_body.nc",
        log:
            f"{RESULTS}/logs/figures/critical.log",
        benchmark:
            f"{RESULTS}/benchmarks/figures/critical.tsv"
        threads: 1
        resources:
            mem_mb=1000,
            runtime=10,
        params:
            library=LIBRARY_DIGEST,
            critical=canonical_json(plain(FIG_CFG.critical)),
            three_body_cases=lambda w: canonical_json(
                list(STUDIES[FIG_CFG.threebody_study].cases)
            ),
            three_body_models=lambda w: canonical_json(
                list(STUDIES[FIG_CFG.threebody_study].models)
            ),
            two_body_cases=lambda w: canonical_json(
                sorted({c for s in FIG_CFG.twobody_studies for c in STUDIES[s].cases})
            ),
            two_body_models=lambda w: canonical_json(
                sorted({m for s in FIG_CFG.twobody_studies for m in STUDIES[s].models})
            ),
        script:
            "../scripts/fig_critical.py"

    rule figure_boundaries:
        input:
            kernels=kernels("closed_form"),
            stale=library_stale_inputs(f"{FIG_DATA}/{{fig}}_boundaries.nc"),
        output:
            f"{FIG_DATA}/{{fig}}_boundaries.nc",
        log:
            f"{RESULTS}/logs/figures/{{fig}}_boundaries.log",
        benchmark:
            f"{RESULTS}/benchmarks/figures/{{fig}}_boundaries.tsv"
        wildcard_constraints:
            fig="fig06|fig09",
        threads: 1
        resources:
            mem_mb=1000,
            runtime=20,
        params:
            library=LIBRARY_DIGEST,
            fig_cfg=lambda w: canonical_json(plain(getattr(FIG_CFG, w.fig))),
        script:
            "../scripts/fig_boundaries.py"

    rule figure:
        input:
            data=lambda w: FIG_INPUTS[w.fig],
        output:
            png=report(
                f"{FIGURES}/{{fig}}.png",
                caption="../report/figure.rst",
                category="Figures",
                subcategory="Figures 5-12 of the paper",
                labels=lambda w: {"name": FIG_TITLES[w.fig]},
            ),
            pdf=f"{FIGURES}/{{fig}}.pdf",
        log:
            f"{RESULTS}/logs/figures/{{fig}}.log",
        benchmark:
            f"{RESULTS}/benchmarks/figures/{{fig}}.tsv"
        wildcard_constraints:
            fig="|".join(FIG_NAMES),
        threads: 1
        resources:
            mem_mb=1000,
            runtime=10,
        params:
            library=LIBRARY_DIGEST,
            cfg=figure_settings,
        script:
            "../scripts/fig_plot.py"

    rule reproduction_report:
        input:
            table2_csv=f"{RESULTS}/{FIG_CFG.table_study}.csv",
            table2_nc=_study_nc(FIG_CFG.table_study),
            threebody=_study_nc(FIG_CFG.threebody_study),
            twobody=[_study_nc(s) for s in FIG_CFG.twobody_studies],
            critical=f"{FIG_DATA}/critical.nc",
            critical_two_body=f"{FIG_DATA}/critical_two_body.nc",
            fig06=f"{FIG_DATA}/fig06_boundaries.nc",
            fig09=f"{FIG_DATA}/fig09_boundaries.nc",
            # claim 11 is decided from the uncertainty study when one named `table2` is configured
            uncertainty=lambda w: (
                [f"{RESULTS}/uncertainty/table2.nc"] if "table2" in UNC_STUDIES else []
            ),
            # the simultaneous model's verdict on the paper's three-body statement
            simultaneous=lambda w: (
                [f"{RESULTS}/simultaneous/claim12.md"] if SIM_CFG is not None else []
            ),
            # claim 13 (model ehd-pv) when the piezoviscous results exist or are being built
            piezoviscous=lambda w: piezoviscous_inputs(PV_CLAIM),
            # the chain studies' paragraph when their results exist or are being built
            chains=lambda w: chains_inputs(CHAIN_PARAGRAPH),
        output:
            f"{RESULTS}/reproduction.md",
        log:
            f"{RESULTS}/logs/figures/reproduction.log",
        benchmark:
            f"{RESULTS}/benchmarks/figures/reproduction.tsv"
        threads: 1
        resources:
            mem_mb=1000,
            runtime=10,
        params:
            library=LIBRARY_DIGEST,
            cfg=settings_slice(REPRODUCTION_SETTINGS),
        script:
            "../scripts/reproduction_report.py"

    DEFAULT_TARGETS += [
        f"{FIGURES}/{f}.{ext}" for f in FIG_NAMES for ext in ("png", "pdf")
    ]
    DEFAULT_TARGETS.append(f"{RESULTS}/reproduction.md")

# Chains of N bodies (cradle.physics.chain, cradle.solvers.chain_series; docs/chains.md), driven by
# the top-level `chains:` section of config/config.yaml (cradle.config.chains, validated at parse
# time). Not part of the default target; a named target of its own:
#
#   snakemake -c1 chains
#
# builds results/chains/{cradle,wall,striker,simultaneous}.nc (one job each), then the figures, the tables
# (results/chains/tables.md) and the "beyond the paper" paragraph, and results/reproduction.md
# with it (a default run takes the paragraph in whenever it exists; without it the report says
# the chains are not decided).

CHAIN_FIGURES = {
    "cradle": ["cradle_st_c", "cradle_outcomes"],
    "wall": ["wall_e_w"],
    "striker": ["striker_st_c"],
    "simultaneous": ["simultaneous_st_c", "simultaneous_outcomes"],
}


if CHAIN_CFG is not None:
    CHAIN_STUDIES = [
        s
        for s in ("cradle", "wall", "striker", "simultaneous")
        if getattr(CHAIN_CFG, s) is not None
    ]

    rule chain_study:
        input:
            chain_study_kernels,
        output:
            f"{CHAIN_DIR}/{{which}}.nc",
        log:
            f"{RESULTS}/logs/chains/{{which}}.log",
        benchmark:
            f"{RESULTS}/benchmarks/chains/{{which}}.tsv"
        wildcard_constraints:
            which="|".join(CHAIN_STUDIES),
        threads: 1
        resources:
            mem_mb=1000,
            runtime=20,
        params:
            library=lambda w: LIBRARY_DIGEST,
            settings=lambda w: canonical_json(
                {
                    k: v
                    for k, v in plain(CHAIN_CFG).items()
                    if k not in ("cradle", "wall", "striker", "simultaneous")
                    or k == w.which
                }
            ),
            validity=lambda w: canonical_json(plain(CFG.validity)),
        script:
            "../scripts/chain_study.py"

    rule chain_report:
        input:
            cradle=[f"{CHAIN_DIR}/cradle.nc"] if "cradle" in CHAIN_STUDIES else [],
            wall=[f"{CHAIN_DIR}/wall.nc"] if "wall" in CHAIN_STUDIES else [],
            striker=[f"{CHAIN_DIR}/striker.nc"] if "striker" in CHAIN_STUDIES else [],
            simultaneous=(
                [f"{CHAIN_DIR}/simultaneous.nc"]
                if "simultaneous" in CHAIN_STUDIES
                else []
            ),
        output:
            tables=f"{CHAIN_DIR}/tables.md",
            paragraph=CHAIN_PARAGRAPH,
            figures=[
                f"{CHAIN_DIR}/{f}.png" for s in CHAIN_STUDIES for f in CHAIN_FIGURES[s]
            ]
            + (
                [f"{CHAIN_DIR}/models_st_c.png"]
                if {"cradle", "simultaneous"} <= set(CHAIN_STUDIES)
                else []
            ),
        log:
            f"{RESULTS}/logs/chains/report.log",
        benchmark:
            f"{RESULTS}/benchmarks/chains/report.tsv"
        threads: 1
        resources:
            mem_mb=1000,
            runtime=10,
        script:
            "../scripts/chain_report.py"

    rule chains:
        input:
            rules.chain_report.output,
            [f"{RESULTS}/reproduction.md"] if FIG_CFG is not None else [],

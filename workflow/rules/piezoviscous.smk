# Model ehd-pv (piezoviscous elastohydrodynamics, cradle.solvers.ehd.piezoviscous) on the Table 2 cases.
# Driven by the top-level `piezoviscous:` section of config/config.yaml (cradle.config.piezoviscous,
# validated at parse time). Not part of the default target; a named target of its own:
#
#   snakemake -c2 piezoviscous
#
# builds per case the traced ehd-pv sequence and St_c (nominal alpha and the ends of the oil's
# alpha range), the two-body e_w curves beside kd2006 and the current model, the three-body e_w
# curves, then results/piezoviscous.nc, the ehd-pv table and claim 13, the three figures, and
# (through the inputs below) the ehd-pv column group of results/table2_extended.* and claim 13 in
# results/reproduction.md. Those two read the piezoviscous results whenever they exist, so a
# default run after this one keeps them; a default run without them leaves the group empty and
# claim 13 undecided.

PV_FIGURES = [
    f"{PV_DIR}/{n}.png"
    for n in (
        "two_body_ew",
        "three_body_ew",
        "st_c_viscosity",
        "alpha_sweep",
        "film_history",
    )
]


if PV_CFG is not None:
    _pv_settings = canonical_json(plain(PV_CFG))

    rule piezoviscous_case:
        input:
            kernels=kernels("closed_form", "ehd"),
            stale=library_stale_inputs(f"{PV_DIR}/cases/{{case}}.json"),
        output:
            f"{PV_DIR}/cases/{{case}}.json",
        log:
            f"{RESULTS}/logs/piezoviscous/case_{{case}}.log",
        benchmark:
            f"{RESULTS}/benchmarks/piezoviscous/case_{{case}}.tsv"
        wildcard_constraints:
            case=names_regex(PV_CFG.cases),
        threads: 1
        resources:
            mem_mb=1500,
            runtime=20,
        params:
            library=LIBRARY_DIGEST,
            settings=_pv_settings,
        script:
            "../scripts/piezoviscous_case.py"

    rule piezoviscous_two_body:
        input:
            kernels=kernels("closed_form", "ehd"),
            stale=library_stale_inputs(f"{PV_DIR}/two_body/{{case}}.json"),
        output:
            f"{PV_DIR}/two_body/{{case}}.json",
        log:
            f"{RESULTS}/logs/piezoviscous/two_body_{{case}}.log",
        benchmark:
            f"{RESULTS}/benchmarks/piezoviscous/two_body_{{case}}.tsv"
        wildcard_constraints:
            case=names_regex(PV_CFG.two_body_cases),
        threads: 1
        resources:
            mem_mb=1500,
            runtime=20,
        params:
            library=LIBRARY_DIGEST,
            settings=_pv_settings,
        script:
            "../scripts/piezoviscous_two_body.py"

    rule piezoviscous_three_body_ew:
        input:
            kernels=kernels("closed_form", "ehd"),
            stale=library_stale_inputs(f"{PV_DIR}/three_body/{{case}}.json"),
        output:
            f"{PV_DIR}/three_body/{{case}}.json",
        log:
            f"{RESULTS}/logs/piezoviscous/three_body_{{case}}.log",
        benchmark:
            f"{RESULTS}/benchmarks/piezoviscous/three_body_{{case}}.tsv"
        wildcard_constraints:
            case=names_regex(PV_CFG.three_body_cases),
        threads: 1
        resources:
            mem_mb=1500,
            runtime=20,
        params:
            library=LIBRARY_DIGEST,
            settings=_pv_settings,
        script:
            "../scripts/piezoviscous_three_body_ew.py"

    rule piezoviscous_collect:
        input:
            cases=expand(f"{PV_DIR}/cases/{{case}}.json", case=PV_CFG.cases),
            two_body=expand(
                f"{PV_DIR}/two_body/{{case}}.json", case=PV_CFG.two_body_cases
            ),
            three_body=expand(
                f"{PV_DIR}/three_body/{{case}}.json", case=PV_CFG.three_body_cases
            ),
            # the simultaneous columns whenever that study is configured (built in the same run)
            simultaneous=[SIM_TABLE] if SIM_CFG is not None else [],
        output:
            nc=PV_NC,
            csv=PV_TABLE,
            md=f"{PV_DIR}/table2_ehd_pv.md",
            alpha=f"{PV_DIR}/alpha_sweep.md",
            order=f"{PV_DIR}/order.md",
            summary=f"{PV_DIR}/summary.json",
            page=f"{PV_DIR}/results.md",
            claim=PV_CLAIM,
        log:
            f"{RESULTS}/logs/piezoviscous/collect.log",
        benchmark:
            f"{RESULTS}/benchmarks/piezoviscous/collect.tsv"
        threads: 1
        resources:
            mem_mb=1000,
            runtime=5,
        params:
            settings=_pv_settings,
        script:
            "../scripts/piezoviscous_collect.py"

    rule piezoviscous_figures:
        input:
            cases=expand(f"{PV_DIR}/cases/{{case}}.json", case=PV_CFG.cases),
            two_body=expand(
                f"{PV_DIR}/two_body/{{case}}.json", case=PV_CFG.two_body_cases
            ),
            three_body=expand(
                f"{PV_DIR}/three_body/{{case}}.json", case=PV_CFG.three_body_cases
            ),
            # the simultaneous columns whenever that study is configured (built in the same run)
            simultaneous=[SIM_TABLE] if SIM_CFG is not None else [],
        output:
            PV_FIGURES,
        log:
            f"{RESULTS}/logs/piezoviscous/figures.log",
        benchmark:
            f"{RESULTS}/benchmarks/piezoviscous/figures.tsv"
        threads: 1
        resources:
            mem_mb=1000,
            runtime=5,
        script:
            "../scripts/piezoviscous_figures.py"

    rule piezoviscous:
        input:
            PV_NC,
            PV_TABLE,
            PV_CLAIM,
            PV_FIGURES,
            [f"{RESULTS}/table2_extended.csv"] if "table2" in STUDIES else [],
            [f"{RESULTS}/reproduction.md"] if FIG_CFG is not None else [],

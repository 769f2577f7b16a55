# The Snakemake HTML report (`snakemake --report results/report.html`). Its landing page is
# workflow/report/workflow.rst (the `report:` line of the Snakefile); figures are marked with
# report() where they are made. The report shows images, PDF and HTML inline and offers CSV
# and Markdown only as downloads, so every table and text report of the run gets an HTML
# copy here, under results/report/, which is what the report shows. Included last: it lists
# the tables of the rules files above that are configured.

# name -> (source file, title of the HTML page, report category, caption, report label).
# One label key ("name") for every report item: the report turns a second label with two
# values into a toggle, which breaks a category of two items.
REPORT_TABLES = {}
for _name, _study in STUDIES.studies.items():
    if _study.table and _study.kind == "three_body":  # a chain table is no Table 2
        REPORT_TABLES[_name] = (
            f"{RESULTS}/{_name}.csv",
            f"Table 2 of study {_name}",
            "Table 2",
            "../report/table2.rst",
            f"Table 2 ({_name})",
        )
if "table2" in STUDIES:
    REPORT_TABLES["table2_extended"] = (
        f"{RESULTS}/table2_extended.csv",
        "Table 2 extended",
        "Table 2",
        "../report/table2_extended.rst",
        "Table 2 extended",
    )
for _name in UNC_STUDIES:
    REPORT_TABLES[f"uncertainty_{_name}"] = (
        f"{RESULTS}/uncertainty/{_name}_table2.md",
        f"Robustness of the outcomes over the uncertain inputs (study {_name})",
        "Uncertainty",
        "../report/uncertainty_table.rst",
        f"robustness table ({_name})",
    )
if SIM_CFG is not None:
    REPORT_TABLES["table2_simultaneous"] = (
        f"{SIM_DIR}/table2_simultaneous.csv",
        "Table 2 with the simultaneous three-body model",
        "Simultaneous model",
        "../report/simultaneous_table.rst",
        "Table 2, series against simultaneous",
    )
    REPORT_TABLES["simultaneous_claim12"] = (
        f"{SIM_DIR}/claim12.md",
        "The simultaneous model and the paper's three-body statement",
        "Simultaneous model",
        "../report/simultaneous_claim.rst",
        "claim 12 verdict",
    )
    REPORT_TABLES["simultaneous_work_precision"] = (
        f"{SIM_DIR}/work_precision.csv",
        "Work-precision of the simultaneous model's integrator",
        "Simultaneous model",
        "../report/simultaneous_work_precision.rst",
        "work-precision of the integrator (table)",
    )
if FIG_CFG is not None:
    REPORT_TABLES["reproduction"] = (
        f"{RESULTS}/reproduction.md",
        "Reproduction report",
        "Reproduction",
        "../report/reproduction.rst",
        "reproduction report",
    )
if CFG.calibration is not None:
    REPORT_TABLES["calibration"] = (
        f"{RESULTS}/calibration.md",
        "Calibration: the p_gt and x_0,2-3 region that reproduces each observed sequence",
        "Calibration",
        "../report/calibration.rst",
        "calibration region (table)",
    )

# One job renders every table: each page takes milliseconds, a job start about a second.
if REPORT_TABLES:

    rule report_tables:
        input:
            **{name: entry[0] for name, entry in REPORT_TABLES.items()},
        output:
            **{
                name: report(
                    f"{REPORT_DIR}/{name}.html",
                    caption=caption,
                    category=category,
                    labels={"name": label},
                )
                for name, (_, _, category, caption, label) in REPORT_TABLES.items()
            },
        log:
            f"{RESULTS}/logs/report/tables.log",
        benchmark:
            f"{RESULTS}/benchmarks/report/tables.tsv"
        localrule: True
        threads: 1
        resources:
            mem_mb=1000,
            runtime=5,
        params:
            titles=canonical_json(
                {name: entry[1] for name, entry in REPORT_TABLES.items()}
            ),
        script:
            "../scripts/report_html.py"

    DEFAULT_TARGETS += [f"{REPORT_DIR}/{name}.html" for name in REPORT_TABLES]

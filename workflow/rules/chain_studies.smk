# Chain studies of `studies:` (a study whose cases are chain cases, cradle.config.study): their
# datasets come from the rules of sweeps.smk like every study's; with `table: true` this rule
# writes the study's table (per contact e_w and the partition) beside the dataset.

CHAIN_TABLE_STUDIES_RE = names_regex(
    n for n in STUDIES if STUDIES[n].table and STUDIES[n].kind == "chain"
)


rule chain_table:
    input:
        f"{RESULTS}/{{study}}.nc",
    output:
        csv=f"{RESULTS}/{{study}}.csv",
        md=f"{RESULTS}/{{study}}.md",
    log:
        f"{RESULTS}/logs/{{study}}/chain_table.log",
    benchmark:
        f"{RESULTS}/benchmarks/{{study}}/chain_table.tsv"
    wildcard_constraints:
        study=CHAIN_TABLE_STUDIES_RE,
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/chain_table.py"

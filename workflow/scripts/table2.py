"""Snakemake script (rule table2): Table 2 rows from a study dataset -> CSV and Markdown."""

from _helpers import mock_snakemake, run

from cradle.io.datasets import open_dataset, write_text
from cradle.report.table2 import table_rows, title_for, to_csv, to_markdown


def main(snakemake, log):
    ds = open_dataset(snakemake.input[0])
    rows = table_rows(ds)
    write_text(to_csv(rows), snakemake.output.csv)
    write_text(to_markdown(rows, title_for(ds)), snakemake.output.md)
    flagged = sum(r["flagged"] for r in rows)
    log.info(f"{len(rows)} rows, {flagged} flagged lanes; wrote {snakemake.output.csv}, {snakemake.output.md}")


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("table2"))

"""Snakemake script (rule piezoviscous_collect): case rows -> dataset, ehd-pv table, alpha-sweep table,
order-study table, claim 13, and the results summary with the page written from it."""

import json

from _helpers import mock_snakemake, run

from cradle.config.checks import from_plain
from cradle.config.piezoviscous import PiezoviscousStudySettings
from cradle.io.datasets import write_dataset, write_text
from cradle.io.rows import read_json_rows, read_rows_by_case
from cradle.report.piezoviscous import claim_13, table_csv, table_markdown, to_dataset
from cradle.report.piezoviscous_alpha import alpha_table_markdown, claim13_details
from cradle.report.piezoviscous_order import order_table_markdown
from cradle.report.piezoviscous_pages import summary, summary_json, summary_markdown
from cradle.report.simultaneous import claim_markdown


def main(snakemake, log):
    inp = snakemake.input
    rows, two_body, three_body = (read_json_rows(p) for p in (inp.cases, inp.two_body, inp.three_body))
    simultaneous = read_rows_by_case(inp.simultaneous)
    write_dataset(
        to_dataset(
            rows, two_body, three_body, from_plain(PiezoviscousStudySettings, json.loads(snakemake.params.settings))
        ),
        snakemake.output.nc,
    )
    write_text(table_csv(rows), snakemake.output.csv)
    write_text(table_markdown(rows, simultaneous), snakemake.output.md)
    write_text(alpha_table_markdown(rows), snakemake.output.alpha)
    write_text(order_table_markdown(rows), snakemake.output.order)
    text = summary_json(summary(rows, two_body))
    write_text(text, snakemake.output.summary)
    # the page from the summary as stored (what the docs' copy is regenerated from)
    write_text(summary_markdown(json.loads(text)), snakemake.output.page)
    claim = claim_13(rows)
    write_text(claim_markdown(claim, claim13_details(rows, two_body)), snakemake.output.claim)
    log.info(f"{len(rows)} cases; claim 13: {claim.verdict}")


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("piezoviscous_collect"))

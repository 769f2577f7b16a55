"""Snakemake script (rule simultaneous_table): per-case JSON rows -> Table 2 (simultaneous) and claim 12."""

import json

from _helpers import mock_snakemake, run

from cradle.io.datasets import write_text
from cradle.report.simultaneous import (
    attribution_markdown,
    claim_markdown,
    row_from_json,
    simultaneous_claim_verdict,
    table_csv,
    table_markdown,
)


def main(snakemake, log):
    rows = [row_from_json(json.load(open(p, encoding="utf-8"))) for p in snakemake.input.rows]
    write_text(table_markdown(rows), snakemake.output.md)
    write_text(table_csv(rows), snakemake.output.csv)
    claim = simultaneous_claim_verdict(rows)
    write_text(claim_markdown(claim, attribution_markdown(rows, level=3)), snakemake.output.claim)
    cpu = sum(r["cpu_continuous_s"] for r in rows)
    log.info(
        f"{len(rows)} rows; claim 12 verdict: {claim.verdict}; the continuous-gap variant took {cpu:.2f} s CPU "
        "over all cases"
    )


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("simultaneous_table"))

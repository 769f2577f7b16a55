"""Snakemake script (rule table2_extended): Table 2 + robustness + simultaneous-model columns."""

import csv

from _helpers import mock_snakemake, run

from cradle.io.datasets import open_dataset, write_text
from cradle.report.table2 import EXTENDED_COLUMNS, extend_rows, rows_from_csv, to_csv, to_markdown
from cradle.report.uncertainty import table2_robustness


def main(snakemake, log):
    inp = snakemake.input
    with open(inp.table2, encoding="utf-8") as fh:
        rows = rows_from_csv(fh.read())
    robustness = table2_robustness(open_dataset(inp.uncertainty[0])) if inp.uncertainty else None
    simultaneous = None
    if inp.simultaneous:
        with open(inp.simultaneous[0], newline="", encoding="utf-8") as fh:
            simultaneous = list(csv.DictReader(fh))
    ehd_pv = None
    if inp.piezoviscous:
        with open(inp.piezoviscous[0], newline="", encoding="utf-8") as fh:
            ehd_pv = list(csv.DictReader(fh))
    ext = extend_rows(rows, robustness, simultaneous, ehd_pv)
    write_text(to_csv(ext, EXTENDED_COLUMNS), snakemake.output.csv)
    title = (
        "Table 2 extended: the recomputed Table 2, the robustness of its outcomes over the uncertain "
        "inputs (uncertainty study), the simultaneous three-body model's sequence and St_c, and model "
        "ehd-pv's (piezoviscous EHD; empty when its results are absent)."
    )
    write_text(to_markdown(ext, title, EXTENDED_COLUMNS), snakemake.output.md)
    log.info(
        f"{len(ext)} rows; robustness {'yes' if robustness else 'no'}; "
        f"simultaneous {'yes' if simultaneous else 'no'}; ehd-pv {'yes' if ehd_pv else 'no'}"
    )


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("table2_extended"))

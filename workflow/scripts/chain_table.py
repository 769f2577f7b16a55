"""Snakemake script (rule chain_table): the table of a chain study of `studies:` (per case, model,
p_gt and striker speed: the partition and every contact's St and e_w) -> CSV and Markdown."""

from _helpers import mock_snakemake, run

from cradle.io.datasets import open_dataset, write_text
from cradle.report.chain_study import chain_table_csv, chain_table_markdown


def main(snakemake, log):
    ds = open_dataset(snakemake.input[0])
    write_text(chain_table_csv(ds), snakemake.output.csv)
    write_text(chain_table_markdown(ds), snakemake.output.md)
    flagged = int(ds["flagged"].sum())
    log.info(f"{int(ds['flagged'].size)} lanes, {flagged} flagged; wrote {snakemake.output.csv}, {snakemake.output.md}")


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("chain_table", study="chain_sweep"))

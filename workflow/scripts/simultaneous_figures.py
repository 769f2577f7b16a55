"""Snakemake script (rule simultaneous_figure): study dataset + traced rows -> e_w figure."""

import json

from _helpers import job_case_library, mock_snakemake, run

from cradle.io.datasets import open_dataset
from cradle.plot.figures import experiments_from_library, save
from cradle.plot.simultaneous import fig_simultaneous_ew
from cradle.report.simultaneous import row_from_json


def main(snakemake, log):
    cfg = json.loads(snakemake.params.settings)
    lib = job_case_library(snakemake)
    ds = open_dataset(snakemake.input.nc)
    rows = [row_from_json(json.load(open(p, encoding="utf-8"))) for p in snakemake.input.rows]
    cases = cfg["figure_cases"]
    fig = fig_simultaneous_ew(ds, rows, cases, experiments_from_library(lib, cases), st_max=cfg["st_max_figure"])
    save(fig, snakemake.output[0])
    log.info(f"wrote {snakemake.output[0]}")


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("simultaneous_figure"))

"""Snakemake script (rule simultaneous_work_precision): tolerance sweep -> CSV + figure."""

import json

import pandas as pd
from _helpers import job_case_library, mock_snakemake, run

from cradle.analysis.simultaneous import REFERENCE_OPTIONS, work_precision
from cradle.io.datasets import write_text
from cradle.plot.figures import save
from cradle.plot.simultaneous import fig_work_precision


def main(snakemake, log):
    wp = json.loads(snakemake.params.settings)
    lib = job_case_library(snakemake)
    rows = work_precision(lib.case(wp["case"]), wp["stokes"], methods=wp["methods"], rtols=wp["rtols"])
    # NaN written "nan", as the rows hold it (a failed run), never an empty cell
    write_text(pd.DataFrame(rows).to_csv(index=False, lineterminator="\n", na_rep="nan"), snakemake.output.csv)
    ref = f"{REFERENCE_OPTIONS.method}, rtol {REFERENCE_OPTIONS.rtol:g}, atol {REFERENCE_OPTIONS.atol:g}"
    save(fig_work_precision(rows, wp["case"], ref), snakemake.output.png)
    for r in rows:
        log.info(f"{r}")


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("simultaneous_work_precision"))

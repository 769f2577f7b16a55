"""Snakemake script (rule study): a whole study in one job -> results/<study>.nc, with the
discretisation error of its grid models (formal EHD) when it has any.

For studies too small to gain from parts (``Study.single_job``): the parts are computed in
this process and merged as the aggregate merges them, so the dataset equals that of a split
run. Files derived from the dataset (its Table 2 CSV and Markdown) are removed first.
"""

import json
import os
import shutil
import sys
import tempfile

from _helpers import mock_snakemake, run

from cradle.io.datasets import (
    add_grid_error_files,
    flag_summary,
    remove_derived,
    scratch_prefix,
    stale_scratch_folders,
    write_dataset,
)
from cradle.runner.study import run_study


def main(snakemake, log):
    spec = json.loads(snakemake.params.spec)
    for path in remove_derived(json.loads(snakemake.params.derived)):
        log.info(f"removed {path} (derived from the dataset being rebuilt)")
    out = snakemake.output[0]
    folder = os.path.dirname(out) or "."
    os.makedirs(folder, exist_ok=True)
    prefix = scratch_prefix(spec["study"])
    for stale in stale_scratch_folders(folder, spec["study"]):  # left by a killed job
        shutil.rmtree(stale, ignore_errors=True)
        log.info(f"removed {stale} (scratch folder of an earlier job that did not finish)")
    with tempfile.TemporaryDirectory(prefix=prefix, dir=folder) as scratch:
        ds, lines = run_study(spec, scratch)
    ds, grid_lines = add_grid_error_files(ds, snakemake.input.grid_error)
    lines += grid_lines
    write_dataset(ds, out)
    summary = flag_summary(ds)
    log.info("\n".join(lines + summary) + f"\nwrote {out}")
    print("\n".join(summary), file=sys.stderr)


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("study", study="table2"))

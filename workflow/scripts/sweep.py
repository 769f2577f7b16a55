"""Snakemake script (rule sweep): one block of a study -> one NetCDF part, written atomically."""

import json

from _helpers import mock_snakemake, run

from cradle.io.datasets import write_dataset
from cradle.runner.study import run_part


def main(snakemake, log):
    ds, lines = run_part(json.loads(snakemake.params.spec))
    write_dataset(ds, snakemake.output[0])
    log.info("\n".join(lines) + "")
    log.info(f"wrote {snakemake.output[0]}")


if __name__ == "__main__":
    run(
        main,
        globals().get("snakemake") or mock_snakemake("sweep", study="table2", case="hmu_cs_tk", pblock="0", vblock="0"),
    )

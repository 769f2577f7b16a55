"""Snakemake script (rule aggregate): merge a study's parts into results/<study>.nc, record the
discretisation error of its grid models (formal EHD) when it has any, and report its flagged
lanes (log and terminal).

Files derived from the dataset (its Table 2 CSV and Markdown) are removed first, so that
none outlives the dataset it describes. A part that cannot be read, or that records a
job spec other than the study's, is named and refused (it is left as it is: the next run's
DAG marks it stale and its sweep job rebuilds it).
"""

import json
import sys

from _helpers import mock_snakemake, run

from cradle.io.datasets import (
    PartError,
    add_grid_error_files,
    check_part,
    flag_summary,
    merge_parts,
    open_dataset,
    remove_derived,
    write_dataset,
)


def main(snakemake, log):
    spec = json.loads(snakemake.params.spec)
    digests = json.loads(snakemake.params.digests)
    for path in remove_derived(json.loads(snakemake.params.derived)):
        log.info(f"removed {path} (derived from the dataset being rebuilt)")
    for path, digest in zip(snakemake.input.parts, digests):
        try:
            check_part(path, digest)
        except PartError as exc:
            raise PartError(exc.path, str(exc).split(": ", 1)[1] + "; run snakemake again to rebuild it") from None
    ds = merge_parts([open_dataset(p) for p in snakemake.input.parts], spec, digests)
    ds, lines = add_grid_error_files(ds, snakemake.input.grid_error)
    log.info("\n".join(lines))
    write_dataset(ds, snakemake.output[0])
    summary = flag_summary(ds)
    log.info("\n".join(summary) + f"\nwrote {snakemake.output[0]}")
    print("\n".join(summary), file=sys.stderr)


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("aggregate", study="table2"))

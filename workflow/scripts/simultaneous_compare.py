"""Snakemake script (rule simultaneous_compare): each case, series vs simultaneous -> one JSON row per case."""

import json

from _helpers import job_case_library, mock_snakemake, run

from cradle.analysis.simultaneous import compare_with_series
from cradle.io.datasets import write_text
from cradle.report.simultaneous import row_to_json


def main(snakemake, log):
    cfg = json.loads(snakemake.params.settings)
    lib = job_case_library(snakemake)
    for case, out in zip(json.loads(snakemake.params.cases), snakemake.output, strict=True):
        row = compare_with_series(
            lib.case(case),
            p_gt=float(cfg["p_gt"]),
            st_range=tuple(cfg["st_range"]),
            n_grid=int(cfg["n_grid"]),
            rtol=float(cfg["rtol"]),
        )
        doc = row_to_json(row)
        doc["data_digest"] = snakemake.params.library  # what a data edit is detected by
        write_text(json.dumps(doc, indent=1) + "\n", out)
        log.info(
            f"{row['case']}: series {row['series_full']}, simultaneous {row['simultaneous_full']}; "
            f"{row['n_collisions_traced']} simultaneous collisions, "
            f"{row['cpu_per_collision'] * 1e3:.1f} ms CPU each; {row['flagged']} flagged; series with continuous "
            f"gaps {row['continuous_full']} (St_c {row['continuous_st_c12']:.4g} / {row['continuous_st_c23']:.4g}), "
            f"{row['cpu_continuous_s']:.3f} s CPU"
        )


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("simultaneous_compare"))

"""Snakemake script (rule calibration_study): run the calibration study, write its three outputs."""

import json

from _helpers import job_case_library, mock_snakemake, run

from cradle.analysis.calibration import calibration_study
from cradle.config.calibration import settings_from_config
from cradle.io.calibration import calibration_dataset
from cradle.io.datasets import write_dataset, write_text
from cradle.plot.calibration import plot_calibration
from cradle.report.calibration import calibration_markdown


def main(snakemake, log):
    settings = settings_from_config(
        json.loads(snakemake.params.entry), job_case_library(snakemake), max_lanes=int(snakemake.params.max_lanes)
    )
    ds = calibration_dataset(calibration_study(settings))
    out = snakemake.output
    write_dataset(ds, out.nc)
    write_text(calibration_markdown(ds), out.md)
    plot_calibration(ds).savefig(out.png, dpi=150)
    for case in ds.case.values:
        d = ds.sel(case=case)
        log.info(
            f"{case}: {int(d.matched_points)}/{int(d.box_points)} points match; p_gt {d.p_gt_match_intervals.values} Pa"
        )
    log.info(f"one p_gt for all cases: {ds.attrs['one_p_gt_for_all_cases']}")
    log.info(f"total compute time {ds.attrs['total_compute_time_s']:.1f} s")


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("calibration_study"))

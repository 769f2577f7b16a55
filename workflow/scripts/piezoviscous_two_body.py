"""Snakemake script (rule piezoviscous_two_body): two-body e_w and St_c, ehd-pv beside the other models -> JSON."""

import json

from _helpers import job_case_library, mock_snakemake, run

from cradle.analysis.piezoviscous import two_body_curves
from cradle.config.checks import from_plain
from cradle.config.piezoviscous import PiezoviscousStudySettings
from cradle.io.datasets import write_text


def main(snakemake, log):
    cfg = from_plain(PiezoviscousStudySettings, json.loads(snakemake.params.settings))
    lib = job_case_library(snakemake)
    out = two_body_curves(lib.case(snakemake.wildcards.case), cfg)
    out["data_digest"] = snakemake.params.library  # what a data edit is detected by
    write_text(json.dumps(out, indent=1) + "\n", snakemake.output[0])
    log.info(
        f"{out['case']}: St_c {out['st_c']}, ehd-pv alpha band {out['ehd_pv_st_c_band']}; {out['cpu_s']:.1f} s CPU"
    )


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("piezoviscous_two_body", case="tb_hmu_ss"))

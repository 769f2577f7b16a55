"""Snakemake script (rule piezoviscous_three_body_ew): three-body e_w curves, ehd-pv and series -> JSON."""

import json

from _helpers import job_case_library, mock_snakemake, run

from cradle.analysis.piezoviscous import three_body_curves
from cradle.config.checks import from_plain
from cradle.config.piezoviscous import PiezoviscousStudySettings
from cradle.io.datasets import write_text


def main(snakemake, log):
    cfg = from_plain(PiezoviscousStudySettings, json.loads(snakemake.params.settings))
    lib = job_case_library(snakemake)
    out = three_body_curves(lib.case(snakemake.wildcards.case), cfg)
    out["data_digest"] = snakemake.params.library  # what a data edit is detected by
    write_text(json.dumps(out, indent=1) + "\n", snakemake.output[0])
    log.info(f"{out['case']}: {len(out['stokes'])} St values, {out['cpu_s']:.1f} s CPU (ehd-pv)")


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("piezoviscous_three_body_ew", case="hmu_cs_tk"))

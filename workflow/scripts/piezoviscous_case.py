"""Snakemake script (rule piezoviscous_case): one Table 2 case under model ehd-pv -> JSON row."""

import json

from _helpers import job_case_library, mock_snakemake, run

from cradle.analysis.piezoviscous import case_row
from cradle.config.checks import from_plain
from cradle.config.piezoviscous import PiezoviscousStudySettings
from cradle.io.datasets import write_text


def main(snakemake, log):
    cfg = from_plain(PiezoviscousStudySettings, json.loads(snakemake.params.settings))
    lib = job_case_library(snakemake)
    row = case_row(lib.case(snakemake.wildcards.case), cfg)
    row["data_digest"] = snakemake.params.library  # what a data edit is detected by
    write_text(json.dumps(row, indent=1) + "\n", snakemake.output[0])
    nom = row["ehd_pv"]["nominal"]
    log.info(
        f"{row['case']}: ehd-pv {nom['full']} (in range {nom['in_range']}), St_c {nom['st_c12']:.4g} / "
        f"{nom['st_c23']:.4g}; {row['n_collisions']} collisions, {row['cpu_per_collision_s']:.3f} s CPU each; "
        f"{row['flagged']} flagged"
    )


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("piezoviscous_case", case="hmu_cs_tk"))

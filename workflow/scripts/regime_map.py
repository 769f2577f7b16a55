"""Snakemake script (rule regime_map_study): one million-point regime map and its traced St_c."""

import json

import numpy as np
from _helpers import job_case_library, mock_snakemake, run

from cradle.analysis.regime import regime_study
from cradle.config.regime import regime_studies_from_config
from cradle.io.analysis_datasets import dataset_from_parts
from cradle.io.datasets import write_dataset
from cradle.plot.regime import plot_regime_map


def main(snakemake, log):
    lib = job_case_library(snakemake)
    name = snakemake.wildcards.rmap
    entry = regime_studies_from_config({name: json.loads(snakemake.params.entry)}, lib)[name]
    rm, tr, parts = regime_study(entry, lib, study=name)
    ds = dataset_from_parts(parts)
    for m in rm.messages:
        log.info(f"WARNING: {m}")
    write_dataset(ds, snakemake.output.nc)
    fig = plot_regime_map(rm, tr)
    fig.savefig(snakemake.output.png, dpi=150)
    counts = np.bincount(rm.outcome.ravel(), minlength=4)
    log.info(
        f"{rm.outcome.size} points in {rm.elapsed_s:.2f} s with {rm.workers} thread(s); "
        f"FA/NC/RNC/FS counts {counts.tolist()}; trace of {len(tr['p_gt'])} rows in "
        f"{ds.attrs['trace_elapsed_s']:.2f} s"
    )


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("regime_map_study", rmap="regime_map_lmu_cs_tn"))

"""Snakemake script (rule work_precision): run one work-precision study, write its dataset and figure."""

import json

from _helpers import job_case_library, mock_snakemake, run

from cradle.analysis.workprecision import run_work_precision, summarise
from cradle.config.work_precision import studies_from_config
from cradle.io.analysis_datasets import dataset_from_parts
from cradle.io.datasets import write_dataset
from cradle.plot.work_precision import plot_work_precision


def main(snakemake, log):
    lib = job_case_library(snakemake)
    name = snakemake.wildcards.wp
    spec, _ = studies_from_config({name: json.loads(snakemake.params.entry)}, lib, int(snakemake.params.max_lanes))[
        name
    ]
    ds = dataset_from_parts(run_work_precision(spec, library=lib))
    ds.attrs["source"] = ds.attrs["source"].replace("study work_precision", f"study {name}")
    write_dataset(ds, snakemake.output.nc)
    fig = plot_work_precision(ds)
    fig.savefig(snakemake.output.png, dpi=150)
    fig.savefig(snakemake.output.pdf)
    s = summarise(ds)
    for i, m in enumerate(ds.method.values):
        log.info(
            f"{m}: worst two-body e_w error per rtol {list(map(float, s['error'][i]))}, "
            f"failed runs {list(map(int, s['n_failed'][i]))} of {s['n_problems']}"
        )
    log.info(f"failed runs in total: {ds.attrs['n_failed_runs']}")


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("work_precision_study", wp="work_precision"))

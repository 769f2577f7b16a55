"""Snakemake script (rule uncertainty_study): run one uncertainty study, write its outputs."""

import json
import warnings

from _helpers import job_case_library, mock_snakemake, run

from cradle.config.uncertainty import study_from_config
from cradle.io.datasets import write_dataset, write_text
from cradle.io.uncertainty import uncertainty_dataset
from cradle.plot.uncertainty import plot_robust_bands
from cradle.report.uncertainty import claim_11_summary, table2_robustness_markdown


def main(snakemake, log):
    study = study_from_config(
        snakemake.wildcards.ustudy,
        json.loads(snakemake.params.entry),
        job_case_library(snakemake),
        int(snakemake.params.max_lanes),
    )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ds = uncertainty_dataset(study, progress=lambda msg: log.info(msg))
    for w in caught:
        log.info(f"WARNING: {w.message}")
    out = snakemake.output
    write_dataset(ds, out.nc)
    fig = plot_robust_bands(ds)
    fig.savefig(out.png, dpi=150)
    write_text(table2_robustness_markdown(ds), out.table)
    claim = (
        claim_11_summary(ds)
        if "x0_23_bound_sequence" in ds
        else {"verdict": "not yet decidable", "text": "the study gives x_0,2-3 no range"}
    )
    write_text(json.dumps(claim, indent=2) + "\n", out.claim11)
    log.info(claim["text"])
    log.info(f"total compute time {ds.attrs['total_compute_time_s']:.1f} s")


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("uncertainty_study", ustudy="table2"))

"""Snakemake script (rule figure_critical): St_c and traced outcome changes per case and model."""

import json

from _helpers import job_case_library, mock_snakemake, run

from cradle.analysis.boundaries import critical_table, two_body_critical_table
from cradle.config.checks import StWindow, from_plain
from cradle.io.analysis_datasets import dataset_from_parts
from cradle.io.datasets import write_dataset


def main(snakemake, log):
    lib = job_case_library(snakemake)
    c = from_plain(StWindow, json.loads(snakemake.params.critical))
    kw = dict(st_range=c.st_range, n_grid=c.n_grid, rtol=c.rtol)
    three = [lib.case(n) for n in json.loads(snakemake.params.three_body_cases)]
    ds = dataset_from_parts(
        critical_table(three, json.loads(snakemake.params.three_body_models), study="figures", **kw)
    )
    write_dataset(ds, snakemake.output.three_body)
    two = [lib.case(n) for n in json.loads(snakemake.params.two_body_cases)]
    ds2 = dataset_from_parts(
        two_body_critical_table(two, json.loads(snakemake.params.two_body_models), study="figures", **kw)
    )
    write_dataset(ds2, snakemake.output.two_body)
    log.info(f"three-body St_c:\n{ds[['st_c12', 'st_c23']].to_dataframe().to_string()}")
    log.info(f"two-body St_c:\n{ds2['st_c'].to_dataframe().to_string()}")
    if ds2.attrs.get("not_computed"):
        log.info(f"not computed (not a closed-form model): {ds2.attrs['not_computed']}")


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("figure_critical"))

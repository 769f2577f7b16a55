"""Snakemake script (rule figure_boundaries): traced regime boundaries of Figure 6 or 9."""

import json

from _helpers import job_case_library, mock_snakemake, run

from cradle.analysis.boundaries import fig06_data, fig09_data, sequences_from_boundaries
from cradle.config.checks import from_plain
from cradle.config.figures import Fig06Settings, Fig09Settings
from cradle.io.analysis_datasets import dataset_from_parts
from cradle.io.datasets import write_dataset


def main(snakemake, log):
    lib = job_case_library(snakemake)
    fig = snakemake.wildcards.fig
    build, settings = {"fig06": (fig06_data, Fig06Settings), "fig09": (fig09_data, Fig09Settings)}[fig]
    cfg = from_plain(settings, json.loads(snakemake.params.fig_cfg))
    ds = dataset_from_parts(build(lib, cfg, study=f"figures/{fig}"))
    write_dataset(ds, snakemake.output[0])
    sweep = ds.attrs["sweep"]
    for v, seq in zip(ds[sweep].values, sequences_from_boundaries(ds)):
        log.info(f"{sweep} = {v:.6g}: {', '.join(seq)}")


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("figure_boundaries", fig="fig06"))

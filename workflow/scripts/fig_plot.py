"""Snakemake script (rule figure): draw one of Figures 5-12 from its datasets, save PNG and PDF."""

import json

from _helpers import job_case_library, mock_snakemake, run

import cradle.plot.figures as plotting
from cradle.io.datasets import open_dataset


def main(snakemake, log):
    fig_name = snakemake.wildcards.fig
    cfg = json.loads(snakemake.params.cfg)
    data = [open_dataset(p) for p in snakemake.input.data]
    if fig_name in ("fig06", "fig09"):
        fig = getattr(plotting, fig_name)(data[0])
    elif fig_name == "fig07":
        lib = job_case_library(snakemake)
        labels = {n: lib.case(n).label for n in lib.two_body_cases}
        fig = plotting.fig07(data[:-1], data[-1], labels=labels, st_max=cfg["st_max_twobody"])
    else:
        ds, critical = data
        kw = dict(experiments=plotting.experiments_from_dataset(ds), st_max=cfg["st_max_threebody"])
        if fig_name == "fig05":
            fig = plotting.fig05(ds, critical, **kw)
        elif fig_name == "fig08":
            fig = plotting.fig08(ds, critical, cases=cfg["fig08_cases"], **kw)
        else:
            fig = getattr(plotting, fig_name)(ds, critical, **kw)
    plotting.save(fig, [snakemake.output.png, snakemake.output.pdf])
    log.info(f"wrote {snakemake.output.png} and {snakemake.output.pdf}")


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("figure", fig="fig05"))

"""Snakemake script (rule chain_study): one chain study of the `chains:` section -> its dataset."""

import json

from _helpers import job_case_library, mock_snakemake, run

from cradle.config.chains import ChainSettings
from cradle.config.checks import from_plain, plain
from cradle.io.chains import chain_study_dataset
from cradle.io.datasets import write_dataset
from cradle.physics.validity import ValidityThresholds


def main(snakemake, log):
    cfg = from_plain(ChainSettings, json.loads(snakemake.params.settings))
    which = snakemake.wildcards.which
    validity = ValidityThresholds(**json.loads(snakemake.params.validity))
    ds = chain_study_dataset(which, cfg, job_case_library(snakemake), validity)
    write_dataset(ds, snakemake.output[0], spec={"chains": {which: plain(getattr(cfg, which))}})
    log.info(f"chain study {which}: {dict(ds.sizes)}")


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("chain_study", which="cradle"))

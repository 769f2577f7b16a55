"""What every workflow script shares: its rule log, its data library, and a way to run it
outside Snakemake. The workflow's, not the library's: cradle itself never imports Snakemake.

A script in ``workflow/scripts/`` is a short ``main(snakemake)`` that calls cradle and
writes ``snakemake.output``; it imports these helpers as ``from _helpers import run`` (Snakemake
puts a script's folder on ``sys.path``, and so does ``python workflow/scripts/<name>.py``). It
ends with::

    if __name__ == "__main__":
        snakemake = globals().get("snakemake") or mock_snakemake("rule_name", wildcard="value")
        run(main, snakemake)

so that ``python workflow/scripts/<name>.py`` runs the same job by hand, for debugging
(the pattern of PyPSA-Eur's ``mock_snakemake``).

:func:`run` opens the rule's log file line-buffered, routes the ``cradle.*`` loggers
into it (so their warnings and progress lines land in the job's log, not on the workflow's
terminal), and writes the traceback of a failure there before re-raising it.

A job that needs the data library gets its digest as the ``library`` param (short in the
report's job-parameters panel) and reads the library itself with :func:`job_library`.
"""

# ruff: noqa: E402 (the job worker hand-off comes before the imports)
from __future__ import annotations

# first, before the imports below: a job the workflow's job worker serves runs there and exits here
from _job_worker import delegate_job

delegate_job()

import logging
import os
import sys
import traceback
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from cradle.config.study import load_raw_library
from cradle.errors import CradleInputError
from cradle.io.library import Library, build_library
from cradle.io.provenance import digest, job_provenance, params_provenance


@contextmanager
def rule_log(snakemake) -> Iterator[logging.Logger]:
    """The job's log file, line-buffered, with the ``cradle`` loggers and warnings routed to it."""
    path = Path(snakemake.log[0]) if len(snakemake.log) else None
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        stream = open(path, "w", encoding="utf-8", buffering=1)  # noqa: SIM115 - closed below
    else:
        stream = sys.stderr
    handler = logging.StreamHandler(stream)
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s", "%H:%M:%S"))
    root = logging.getLogger("cradle")
    saved = (root.level, root.propagate)
    root.addHandler(handler)
    root.setLevel(logging.INFO)
    root.propagate = False  # never to the workflow's terminal
    log = logging.getLogger(f"cradle.rule.{getattr(snakemake, 'rule', 'script')}")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("always")
            logging.captureWarnings(True)
            logging.getLogger("py.warnings").addHandler(handler)
            yield log
    except BaseException:
        stream.write(traceback.format_exc())
        raise
    finally:
        logging.captureWarnings(False)
        logging.getLogger("py.warnings").removeHandler(handler)
        root.removeHandler(handler)
        root.setLevel(saved[0])
        root.propagate = saved[1]
        if stream is not sys.stderr:
            stream.close()


def job_library(snakemake) -> dict:
    """The job's data library (materials, oils, cases as plain mappings), as the workflow validated it.

    Read from the data files the job's config names (relative to the working directory, as
    the workflow reads them) and checked against the job's ``library`` param, the digest the
    workflow planned the job with: a data file edited while the workflow runs fails the job
    (the next run plans it again) instead of computing from data its params do not record.
    """
    raw = load_raw_library(snakemake.config, base_dir=".")
    planned, found = str(snakemake.params.library), digest(raw)
    if found != planned:
        raise CradleInputError(
            "library",
            f"the data files now read {found}, but this job was planned with "
            f"{planned}: they changed while the workflow ran; run snakemake again",
        )
    return raw


def job_case_library(snakemake) -> Library:
    """The job's data library (:func:`job_library`), built: its materials, oils and cases."""
    raw = job_library(snakemake)
    return build_library(raw["materials"], raw["oils"], raw["cases"])


def run(main: Callable, snakemake) -> None:
    """Run a script's ``main(snakemake, log)`` inside its rule log.

    Every dataset the job writes records the digests of the job's params (its spec)
    and of its data library (:func:`cradle.io.provenance.job_provenance`).
    """
    params = getattr(snakemake, "params", None)
    with rule_log(snakemake) as log, job_provenance(**params_provenance(dict(params.items()) if params else {})):
        main(snakemake, log)
        log.info("done: %s", ", ".join(str(o) for o in snakemake.output))


def mock_snakemake(rule: str, root: str | os.PathLike | None = None, configfiles=None, **wildcards):
    """A ``snakemake`` object for one job of ``rule``, built from the workflow as Snakemake would.

    Parameters
    ----------
    rule
        The rule's name.
    root
        The workflow directory (default: the repository holding this script's workflow).
    configfiles
        Config files to load instead of the Snakefile's ``configfile:``.
    **wildcards
        The job's wildcard values.
    """
    from snakemake.api import (
        ConfigSettings,
        DAGSettings,
        OutputSettings,
        ResourceSettings,
        SnakemakeApi,
        StorageSettings,
    )
    from snakemake.jobs import Job
    from snakemake.script import Snakemake

    root = Path(root) if root is not None else Path(__file__).resolve().parents[2]
    here = os.getcwd()
    os.chdir(root)
    try:
        with SnakemakeApi(OutputSettings(quiet={"all"})) as api:
            wf_api = api.workflow(
                resource_settings=ResourceSettings(cores=1),
                config_settings=ConfigSettings(configfiles=[Path(c) for c in configfiles or []]),
                storage_settings=StorageSettings(),
                snakefile=root / "Snakefile",
                workdir=root,
            )
            dag_api = wf_api.dag(DAGSettings())
            workflow = dag_api.workflow_api._workflow
            workflow._prepare_dag(forceall=False, ignore_incomplete=True, lock_warn_only=True, nolock=True)
            workflow._build_dag()
            job_rule = workflow.get_rule(rule)
            job = Job(job_rule, workflow.dag, wildcards_dict=dict(wildcards))
            out = Snakemake(
                job.input,
                job.output,
                job.params,
                job.wildcards,
                job.threads,
                job.resources,
                job.log,
                workflow.config,
                job.rule.name,
                None,
            )
            _ = out.output.__dict__  # resolved now, while the workflow is alive
            return out
    finally:
        os.chdir(here)

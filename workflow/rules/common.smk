# Shared setup: config validation (before any job), the studies, and the default-target list.
#
# Validation order, all at parse time so that a bad config fails before any job is
# scheduled and nothing is written under results/:
#   1. every config file is re-read with a YAML loader that rejects duplicate keys
#      (Snakemake's loader silently keeps the last of two studies with one name);
#   2. the JSON schema (structure and types);
#   3. cradle.config.validate: materials, oils, cases and every section and study, with
#      messages naming the key path, the value and what is allowed.

import hashlib
import os
import re
import sys

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from cradle.errors import CradleInputError
from cradle.config import validate as validate_config
from cradle.config.study import canonical_json, check_config_files, schema_error_message
from cradle.io.datasets import PartError, check_part
from cradle.io.provenance import digest
from cradle.solvers.kernel_groups import (
    GROUP_FILES as KERNEL_GROUPS,
    group_sources_stamp,
    groups_of,
)
from cradle.solvers.ode import COMPILED_ODE_METHODS, PEER_ODE_METHODS

try:
    check_config_files(workflow.configfiles)
except CradleInputError as exc:
    raise WorkflowError(f"invalid config: {exc}") from None

try:
    validate(config, "../schemas/config.schema.yaml", set_default=False)
except WorkflowError as exc:
    raise WorkflowError(f"invalid config: {schema_error_message(exc)}") from None

try:
    CFG = validate_config(
        config, base_dir="."
    )  # every section, once; the library is loaded here only
except CradleInputError as exc:
    raise WorkflowError(f"invalid config: {exc}") from None

STUDIES = CFG.studies
#: The data library's digest (sha256 of its canonical JSON): the `library` param of every rule that
#: computes, so a data edit re-runs them, and short in the report; each job reads the library
#: itself and checks it against this digest (cradle.scripting.job_library).
LIBRARY_DIGEST = digest(CFG.raw_library)

RESULTS = "results"

#: Outputs a bare `snakemake` builds. Every rules file may extend it (see the Snakefile).
DEFAULT_TARGETS = []


def names_regex(names):
    """A wildcard constraint matching exactly these names (never matches when empty)."""
    names = list(names)
    return "|".join(re.escape(n) for n in names) if names else r"(?!x)x"


def benchmark_threads(wildcards):
    """Threads of a timed job: every core of a local run, so that no other job shares them.
    Where no --cores is set (a cluster run, each job in its own allocation) the profile sets
    them per rule (`set-threads` in profiles/slurm); without such a setting, 1."""
    try:
        return workflow.cores
    except WorkflowError:
        return 1


ALL_STUDIES_RE = names_regex(STUDIES)


#: Stamp of each kernel group's sources and of the warm-up script: part of the group's marker
#: name, so an edit makes a new marker (a missing file) instead of re-running an existing one,
#: which Snakemake would do for a params or code change while dropping the jobs that wait for
#: it. The jobs that run the group then run again: the code that computes them changed.
_WARMUP_SCRIPT = open(
    os.path.join(workflow.basedir, "workflow", "scripts", "compile_kernels.py"),
    encoding="utf-8",
).read()
KERNEL_STAMPS = {
    g: hashlib.sha256((group_sources_stamp(g) + _WARMUP_SCRIPT).encode()).hexdigest()[
        :16
    ]
    for g in KERNEL_GROUPS
}


def kernels(*groups):
    """The warm-up markers of numba kernel groups (rule compile_kernels): a job that runs
    compiled code waits for them, so that a cold cache is compiled once, not by every job
    that starts at the same time. `ancient`: a marker's time is never a reason to re-run.
    """
    return [ancient(f"{RESULTS}/compiled/{g}-{KERNEL_STAMPS[g]}.txt") for g in groups]


def study_kernels(wildcards):
    """The kernel groups a study's jobs run."""
    study = STUDIES[wildcards.study]
    return kernels(
        *groups_of(study.solvers, study.ode.get("method"), (*COMPILED_ODE_METHODS, *PEER_ODE_METHODS))
    )


TABLE_STUDIES_RE = names_regex(n for n in STUDIES if STUDIES[n].table)


def study_job_spec(wildcards):
    """One job's inputs as canonical JSON: a change re-runs exactly this job (params trigger)."""
    study = STUDIES[wildcards.study]
    return canonical_json(
        study.job_spec(wildcards.case, int(wildcards.pblock), int(wildcards.vblock))
    )


def study_spec(wildcards):
    return canonical_json(STUDIES[wildcards.study].spec())


def study_parts(wildcards):
    """A study's parts. A part that exists but cannot be read (truncated) or records another
    job spec (data edited under `--rerun-triggers mtime`) is removed here, while the DAG is
    built, so that its sweep job is scheduled again (nothing is removed in a dry run).
    """
    study = STUDIES[wildcards.study]
    paths = study.part_paths(RESULTS)
    for path, digest in zip(paths, study.job_digests()):
        if not os.path.exists(path):
            continue
        try:
            check_part(path, digest)
        except PartError as exc:
            if _is_dryrun():
                print(f"would rebuild {exc}", file=sys.stderr)
            else:
                print(f"rebuilding {exc}", file=sys.stderr)
                os.remove(path)
    return paths


def study_job_digests(wildcards):
    return canonical_json(STUDIES[wildcards.study].job_digests())


def study_derived(wildcards):
    """Files computed from a study's dataset: removed when the dataset is rebuilt, so that none outlives it."""
    return canonical_json(
        [f"{RESULTS}/{wildcards.study}.csv", f"{RESULTS}/{wildcards.study}.md"]
        if STUDIES[wildcards.study].table
        else []
    )


def _is_dryrun():
    try:
        return bool(workflow.dryrun)
    except Exception:  # an API without the flag: keep the files
        return True

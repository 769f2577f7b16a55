# Shared setup: config validation (before any job), the studies, every global the rules files
# share (each declared once, here), every helper function of the rules files, and the
# default-target list. Rules live in the other files; this one holds none.
#
# Validation order, all at parse time so that a bad config fails before any job is
# scheduled and nothing is written under results/:
#   1. every config file is re-read with a YAML loader that rejects duplicate keys
#      (Snakemake's loader silently keeps the last of two studies with one name);
#   2. cradle.config.validate: materials, oils, cases and every section and study (unknown
#      keys refused at every level), with messages naming the key path, the value and what
#      is allowed. It is the one description of the config: no JSON schema restates it.

import hashlib
import json
import os
import re
import sys

from snakemake.exceptions import WorkflowError

from cradle.errors import CradleInputError
from cradle.config import validate as validate_config
from cradle.config.checks import plain
from cradle.config.study import (
    canonical_json,
    check_config_files,
    spec_digest,
)
from cradle.config.grid_error import (
    grid_error_models,
    grid_error_paths,
    grid_error_spec,
)
from cradle.io.datasets import PartError, check_part, check_result
from cradle.io.provenance import digest
from cradle.solvers.compiled.groups import (
    GROUP_CALLS as KERNEL_GROUP_CALLS,
    GROUP_FILES as KERNEL_GROUPS,
    group_sources_stamp,
)
from cradle.config.chains import study_kernel_groups

try:
    check_config_files(workflow.configfiles)
except CradleInputError as exc:
    raise WorkflowError(f"invalid config: {exc}") from None

try:
    CFG = validate_config(
        config, base_dir="."
    )  # every section, once; the library is loaded here only
except CradleInputError as exc:
    raise WorkflowError(f"invalid config: {exc}") from None

STUDIES = CFG.studies
#: The data library's digest (sha256 of its canonical JSON): the `library` param of every rule that
#: reads the library; each job reads the library itself and checks it against this digest
#: (job_library of workflow/scripts/_helpers.py).
LIBRARY_DIGEST = digest(CFG.raw_library)
#: The lane budget the config was checked against; jobs that re-read a section check it again.
MAX_LANES = CFG.limits.max_lanes

RESULTS = "results"

# The optional sections, and the paths more than one rules file names.
FIG_CFG = CFG.figures
UNC_STUDIES = CFG.uncertainty
SIM_CFG = CFG.simultaneous
PV_CFG = CFG.piezoviscous
WP_STUDIES = CFG.work_precision
RM_STUDIES = CFG.regime_maps
FIGURES = f"{RESULTS}/figures"
FIG_DATA = f"{FIGURES}/data"
UNC_DIR = f"{RESULTS}/uncertainty"
SIM_DIR = f"{RESULTS}/simultaneous"
SIM_TABLE = f"{SIM_DIR}/table2_simultaneous.csv"
PV_DIR = f"{RESULTS}/piezoviscous"
PV_NC = f"{RESULTS}/piezoviscous.nc"
PV_TABLE = f"{PV_DIR}/table2_ehd_pv.csv"
PV_CLAIM = f"{PV_DIR}/claim13.md"
CHAIN_CFG = CFG.chains
CHAIN_DIR = f"{RESULTS}/chains"
CHAIN_PARAGRAPH = f"{CHAIN_DIR}/beyond_the_paper.md"
REPORT_DIR = f"{RESULTS}/report"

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
    """The warm-up markers of numba kernel groups (written by the compile_kernels rule): a job that runs
    compiled code waits for them, so that a cold cache is compiled once, not by every job
    that starts at the same time. `ancient`: a marker's time is never a reason to re-run.
    """
    return [ancient(f"{RESULTS}/compiled/{g}-{KERNEL_STAMPS[g]}.txt") for g in groups]


def called_kernels(wildcards):
    """The warm-up markers of the kernel groups that group `group`'s kernels call: warmed first."""
    return kernels(*KERNEL_GROUP_CALLS.get(wildcards.group, ()))


def chain_study_kernels(wildcards):
    """The kernel groups chain study `which` runs (cradle.config.chains)."""
    return kernels(*study_kernel_groups(CHAIN_CFG, wildcards.which))


def study_kernels(wildcards):
    """The kernel groups a study's jobs run."""
    return kernels(*STUDIES[wildcards.study].kernel_groups())


# a chain study's table has a rule of its own (chain_studies.smk)
TABLE_STUDIES_RE = names_regex(
    n for n in STUDIES if STUDIES[n].table and STUDIES[n].kind != "chain"
)


def study_job_spec(wildcards):
    """One job's inputs as canonical JSON: a change re-runs exactly this job (params trigger)."""
    study = STUDIES[wildcards.study]
    return canonical_json(
        study.job_spec(wildcards.case, int(wildcards.pblock), int(wildcards.vblock))
    )


def study_spec(wildcards):
    return canonical_json(STUDIES[wildcards.study].spec())


def study_parts(wildcards):
    """A study's parts (pure: reads nothing, removes nothing)."""
    return STUDIES[wildcards.study].part_paths(RESULTS)


#: The files the data library is read from: the config files (inline data) and the data files.
#: (The same paths cradle.config.study.load_raw_library reads.)
_DATA_DIR = config.get("data_dir", "config")
DATA_FILES = list(workflow.configfiles) + [
    config.get(f"{what}_file") or os.path.join(_DATA_DIR, f"{what}.yaml")
    for what in ("materials", "oils", "cases")
]


def _params_trigger_on():
    try:
        return any(t.name == "PARAMS" for t in workflow.rerun_triggers)
    except Exception:  # an API without the setting: Snakemake's default, every trigger
        return True


def stale_inputs(path, check):
    """Extra inputs of the job writing the result `path`, found by the result's content (this
    reads files and removes none):

    * [] when `path` is missing or `check(path)` passes;
    * the data files (DATA_FILES) when it records another spec than its job's (data edited):
      the edit made one of them newer than the result, so its job re-runs whatever
      --rerun-triggers says (`mtime` alone sees the edit);
    * a refusal when it cannot be read (truncated or corrupt: remove it), or when it is stale
      and neither a data file is newer nor the params trigger is on (nothing would re-run it).
    """
    if not os.path.exists(path):
        return []
    try:
        check(path)
    except PartError as exc:
        if "cannot be read" in str(exc):
            raise WorkflowError(
                f"{exc}; remove it and run again (the workflow removes no file while it plans)"
            )
        newer = [f for f in DATA_FILES if os.path.getmtime(f) > os.path.getmtime(path)]
        if not newer and not _params_trigger_on():
            raise WorkflowError(
                f"{exc}; no data file is newer and --rerun-triggers leaves out params, so nothing "
                "would rebuild it: remove it, or run with the default --rerun-triggers"
            )
        print(
            f"{'would rebuild' if _is_dryrun() else 'rebuilding'} {exc}",
            file=sys.stderr,
        )
        return DATA_FILES
    return []


def library_stale_inputs(*paths):
    """An input function: `stale_inputs` of NetCDF results computed from the whole data library,
    checked against the library's digest (the `library` param their jobs record)."""

    def inputs(wildcards):
        out = []
        for path in paths:
            path = path.format(**dict(wildcards.items()))
            out += stale_inputs(
                path, lambda p: check_result(p, LIBRARY_DIGEST, "data_digest")
            )
        return sorted(set(out))

    return inputs


def part_stale_inputs(wildcards):
    """`stale_inputs` of a sweep job's part, checked against the job's digest."""
    study = STUDIES[wildcards.study]
    job = (wildcards.case, int(wildcards.pblock), int(wildcards.vblock))
    path = study.part_path(*job, RESULTS)
    expected = spec_digest(study.job_spec(*job))
    return stale_inputs(path, lambda p: check_part(p, expected))


def dataset_stale_inputs(wildcards):
    """`stale_inputs` of a study's dataset, checked against the study's spec."""
    study = STUDIES[wildcards.study]
    expected = digest(json.loads(study_spec(wildcards)))
    return stale_inputs(
        study.dataset_path(RESULTS), lambda p: check_result(p, expected)
    )


def grid_error_stale_inputs(wildcards):
    """`stale_inputs` of a grid-error estimate, checked against its job's spec."""
    path = f"{RESULTS}/{wildcards.study}/grid_error/{wildcards.case}.json"
    expected = digest(json.loads(grid_error_job_spec(wildcards)))
    return stale_inputs(path, lambda p: check_result(p, expected))


def grid_error_job_spec(wildcards):
    return canonical_json(grid_error_spec(STUDIES[wildcards.study], wildcards.case))


def study_grid_error(wildcards):
    """The grid-error estimates of a study, one per case; none without a grid model."""
    return grid_error_paths(STUDIES[wildcards.study], RESULTS)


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


def piezoviscous_requested():
    """Whether this run asked for the piezoviscous results (the named target or one of its files)."""
    targets = getattr(getattr(workflow, "dag_settings", None), "targets", None) or ()
    return any(
        str(t) == "piezoviscous" or str(t).startswith(PV_DIR) or str(t) == PV_NC
        for t in targets
    )


def piezoviscous_inputs(path):
    """[path] when the piezoviscous results exist or are being built now, else [] (tables and the
    report then leave the ehd-pv group empty and claim 13 undecided)."""
    if PV_CFG is None:
        return []
    return [path] if (os.path.exists(path) or piezoviscous_requested()) else []


def chains_requested():
    """Whether this run asked for the chain results (the named target or one of its files)."""
    targets = getattr(getattr(workflow, "dag_settings", None), "targets", None) or ()
    return any(str(t) == "chains" or str(t).startswith(CHAIN_DIR) for t in targets)


def chains_inputs(path):
    """[path] when the chain results exist or are being built now, else [] (the reproduction
    report then says the chains are not decided)."""
    if CHAIN_CFG is None:
        return []
    return [path] if (os.path.exists(path) or chains_requested()) else []


#: The keys of the `figures:` section each figure's drawing reads: a figure job's params are its
#: own slice, so editing one figure's settings re-runs that figure only.
FIGURE_SETTINGS = {
    "fig05": ("st_max_threebody",),
    "fig06": (),
    "fig07": ("st_max_twobody",),
    "fig08": ("fig08_cases", "st_max_threebody"),
    "fig09": (),
    "fig10": ("st_max_threebody",),
    "fig11": ("st_max_threebody",),
    "fig12": ("st_max_threebody",),
}
#: The keys the reproduction report reads.
REPRODUCTION_SETTINGS = ("fig08_cases", "st_max_threebody")


def settings_slice(keys):
    """The `figures:` settings named by `keys`, as canonical JSON (a param)."""
    return canonical_json({k: plain(getattr(FIG_CFG, k)) for k in keys})


def figure_settings(wildcards):
    return settings_slice(FIGURE_SETTINGS[wildcards.fig])

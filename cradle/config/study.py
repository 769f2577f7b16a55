"""Studies: the ``studies:`` section of ``config/config.yaml``, validated and expanded into jobs.

A study is a grid: cases x models x p_gt x velocity (x x_f,2-3 optionally).
The workflow runs one job per (study, case, p_gt block, velocity block); each
job's inputs reach it as one canonical JSON string (``Study.job_spec``), so
Snakemake's params trigger re-runs exactly the jobs whose inputs changed:
editing a study's grid, or the material/oil/case data a job uses.

``load_studies(config)`` validates the whole config (library data and every
study) and raises :class:`~cradle.errors.CradleInputError` naming the key path,
before any job exists; :func:`cradle.runner.study.run_part` computes one job's Dataset.

Three-body, two-body and chain cases live in separate studies (a study may not mix
them): their datasets have different variables (e_w12/e_w23/outcome FA..FS
against e_w/outcome agglomerate|rebound against per-contact e_w and the partition
along a ``contact`` dimension, :mod:`cradle.io.chain_study`).
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, cast

import numpy as np

from cradle.config.checks import (
    boolean,
    grid,
    integer,
    known_keys,
    names,
    number,
    plain,
    refuse_renamed,
)
from cradle.config.checks import name as check_name
from cradle.config.validity import thresholds_from_config, thresholds_spec
from cradle.errors import CradleInputError
from cradle.io.library import Library, build_library, merge_entries
from cradle.io.yaml_strict import (  # noqa: F401 (re-exported: common.smk and tests read them here)
    MAX_CONFIG_VALUES,
    NUMERIC_STRING_RE,
    check_config_files,
    expanded_size,
    load_yaml_cached,
    load_yaml_strict,
)
from cradle.physics.chain import ChainCase
from cradle.physics.constants import P_ATM
from cradle.physics.inputs import DEFAULT_MAX_LANES, P_GT_MAX, VELOCITY_MAX, representable_stokes
from cradle.physics.models import MODELS, build_pairs, build_two_body_pair, criteria_for, get_model
from cradle.physics.parameters import ThreeBodyCase
from cradle.physics.validity import ValidityThresholds
from cradle.solvers.ode.solver import ODE_METHODS, RENAMED_ODE_METHODS, ODEOptions
from cradle.solvers.registry import chain_refusal, get_solver, kernel_groups_of

#: Keys a study may have (anything else is a typo and an error).
STUDY_KEYS = (
    "description",
    "cases",
    "models",
    "solver",
    "p_gt_Pa",
    "p_gt_blocks",
    "velocity_m_s",
    "velocity_blocks",
    "x_f23_um",
    "max_collisions",
    "cascade_shortcut",
    "ode",
    "default",
    "table",
    "jobs",
)
#: How a study is split into workflow jobs: ``auto`` runs one job for a study estimated at most
#: :data:`SINGLE_JOB_MAX_CPU_S` of CPU that sets no blocks (a job start, about a second, would
#: outweigh what parts buy); ``single``: always one; ``split``: one per case and block, and an aggregate.
JOB_MODES = ("auto", "single", "split")
SINGLE_JOB_MAX_CPU_S = 60.0
#: Top-level config keys this module reads.
LIBRARY_KEYS = ("data_dir", "materials_file", "oils_file", "cases_file", "materials", "oils", "cases")
ODE_KEYS = ("method", "rtol", "atol", "v_threshold", "t_max", "jacobian")
#: The kinds of case a study may hold (one kind per study).
STUDY_KINDS = ("three_body", "two_body", "chain")
#: The compiled kernel group of the chain series' bookkeeping, which every chain study runs.
CHAIN_KERNEL_GROUP = "chains"
#: Former spellings of study keys (refused, naming the new one).
RENAMED_STUDY_KEYS = {"p_gt": "p_gt_Pa", "velocity": "velocity_m_s", "x_f23": "x_f23_um"}


# --------------------------------------------------------------------------- value helpers


def _blocks(key: str, value: Any, n: int, what: str) -> int:
    b = integer(key, value, minimum=1)
    if b > n:
        raise CradleInputError(key, f"{b} blocks is more than the {n} {what} values of the study")
    return b


# --------------------------------------------------------------------------- budget and probes

#: Upper bounds of study grids: beyond them a value is a typo, not an experiment.
#: (VELOCITY_MAX, P_GT_MAX: cradle.physics.inputs, the bounds of every door)
X_F23_MAX_UM = 1e5  # um (10 cm)
#: Memory of a job: a base, plus per lane the dataset variables and the solver's work arrays.
JOB_BASE_MB = 1000
BYTES_PER_LANE = 2000
#: The keys of the budget (``limits:`` in the config overrides the defaults of :class:`Limits`).
LIMIT_KEYS = ("max_lanes", "max_cpu_hours")


@dataclass(frozen=True)
class Limits:
    """The ``limits:`` section: the budget every study is estimated against at parse time."""

    max_lanes: int = DEFAULT_MAX_LANES
    max_cpu_hours: float = 48.0


def check_limits(cfg: Any) -> Limits:
    """The ``limits:`` section (absent: the defaults)."""
    if cfg is None:
        return Limits()
    if not isinstance(cfg, Mapping):
        raise CradleInputError("limits", f"must be a mapping {{{', '.join(LIMIT_KEYS)}}}, got {cfg!r}")
    known_keys(cfg, LIMIT_KEYS, "limits")
    out = Limits()
    if "max_lanes" in cfg:
        out = replace(out, max_lanes=integer("limits.max_lanes", cfg["max_lanes"], minimum=1))
    if "max_cpu_hours" in cfg:
        out = replace(
            out, max_cpu_hours=number("limits.max_cpu_hours", cfg["max_cpu_hours"], above=0.0, above_text="0")
        )
    return out


def _probe(p: str, cases, models, p_gt: np.ndarray, velocity: np.ndarray, x_f23) -> None:
    """Build what every job will build (pairs, criteria, Stokes numbers) at the grids' extremes,
    so that a value no computation can represent is refused here, not inside a job."""
    x_rows = [None] if x_f23 is None else [x_f23[0], x_f23[-1]]
    ends = np.array([velocity[0], velocity[-1]])
    with np.errstate(all="raise"):
        for case in cases:
            for m in models:
                model = get_model(m)
                try:
                    if isinstance(case, ChainCase):
                        _probe_chain(p, case, model, p_gt, ends)
                        continue
                    if isinstance(case, ThreeBodyCase):
                        for xf in x_rows:
                            for pair in build_pairs(case, model, x_f23=xf):
                                criteria_for(pair, model, np.array([p_gt[0], p_gt[-1]]))
                        stokes_pair = build_pairs(case, get_model("current"))[0]  # St of the 1-2 pair (eq 1)
                    else:
                        stokes_pair = build_two_body_pair(case, model)
                        criteria_for(stokes_pair, model, np.array([p_gt[0], p_gt[-1]]))
                except CradleInputError as exc:
                    raise CradleInputError(f"{p}.{exc.key}", str(exc).split(": ", 1)[-1]) from None
                except (ArithmeticError, FloatingPointError) as exc:
                    raise CradleInputError(p, f"case {case.name!r}, model {m!r}: not representable ({exc})") from None
                # the Stokes number as the API checks it (cradle.physics.inputs)
                representable_stokes(f"{p}.velocity_m_s", ends, stokes_pair.stokes_velocity, f"case {case.name!r}")


def _probe_chain(p: str, case: ChainCase, model, p_gt: np.ndarray, ends: np.ndarray) -> None:
    """The probe of a chain case: every wetted contact's pair and criteria at the p_gt extremes,
    and its Stokes number at the speed extremes (as :func:`cradle.collide` checks it)."""
    for pair in case.pairs(model):
        if pair is not None:
            criteria_for(pair, model, np.array([p_gt[0], p_gt[-1]]))
    for c in range(len(case.contacts)):
        K = case.stokes_velocity(c)
        if K < math.inf:
            representable_stokes(f"{p}.velocity_m_s", ends, K, f"case {case.name!r}")


def _check_chain_models(p: str, cases: Sequence[str], library: Library, models: Sequence[str], solvers) -> None:
    """Refuse a model whose solver cannot run every chain of the study
    (:func:`cradle.solvers.registry.chain_refusal`: no model on chains, a chain longer than its
    ``chain_max_contacts``, a dry contact where it integrates films), naming the models that can."""
    for i, (m, s) in enumerate(zip(models, solvers)):
        for j, c in enumerate(cases):
            case = cast(ChainCase, library.cases[c])
            shape = (len(case.contacts), case.first_dry_contact)
            why = chain_refusal(s, *shape)
            if why is None:
                continue
            allowed = [n for n, mm in MODELS.items() if chain_refusal(mm.solver, *shape) is None]
            raise CradleInputError(
                f"{p}.models[{i}]",
                f"model {m!r} (solver {s!r}) {why}; case {c!r} ({p}.cases[{j}]) is a chain of "
                f"{case.n_bodies} bodies; models that run it: {', '.join(allowed)}",
            )


# --------------------------------------------------------------------------- studies


@dataclass(frozen=True)
class Study:
    """One validated study. Grids in SI: p_gt in Pa, velocity in m/s, x_f23 in m."""

    name: str
    kind: str  # "three_body" | "two_body" | "chain"
    cases: tuple[str, ...]
    models: tuple[str, ...]
    solvers: tuple[str, ...]  # one per model
    p_gt: tuple[float, ...]
    p_gt_blocks: int
    velocity: tuple[float, ...]
    velocity_blocks: int
    x_f23: tuple[float, ...] | None
    max_collisions: int | None  # None: a chain study's default, per chain (cradle.solvers.chain_series)
    cascade_shortcut: bool
    ode: Mapping[str, Any]
    default: bool
    table: bool
    description: str
    library: Mapping[str, Any] = field(repr=False)  # raw config data of the cases it uses
    single_job: bool = False  # the whole study in one workflow job (no parts, no aggregate)
    estimated_cpu_s: float = 0.0  # from the solvers' lane_seconds: the budget check and the job split
    #: thresholds of the validity checks (the config's ``validity:`` section; cradle.physics.validity)
    validity: Mapping[str, float] = field(default_factory=lambda: thresholds_spec(ValidityThresholds()))

    def kernel_groups(self) -> list[str]:
        """The compiled kernel groups its jobs run (a chain study also the chain series')."""
        groups = kernel_groups_of(self.solvers, self.spec())
        if self.kind == "chain":
            groups = sorted({*groups, CHAIN_KERNEL_GROUP})
        return groups

    # ----- blocks and jobs
    def p_gt_block(self, i: int) -> list[float]:
        return _block(self.p_gt, self.p_gt_blocks, i)

    def velocity_block(self, j: int) -> list[float]:
        return _block(self.velocity, self.velocity_blocks, j)

    def jobs(self) -> list[tuple[str, int, int]]:
        """(case, p_gt block, velocity block) of every job, in dataset order."""
        return [(c, i, j) for c in self.cases for i in range(self.p_gt_blocks) for j in range(self.velocity_blocks)]

    def part_path(self, case: str, p_block: int, v_block: int, results_dir: str = "results") -> str:
        return f"{results_dir}/{self.name}/parts/{case}/p{p_block}_v{v_block}.nc"

    def part_paths(self, results_dir: str = "results") -> list[str]:
        return [self.part_path(c, i, j, results_dir) for c, i, j in self.jobs()]

    def dataset_path(self, results_dir: str = "results") -> str:
        return f"{results_dir}/{self.name}.nc"

    @property
    def n_lanes(self) -> int:
        return (
            len(self.cases)
            * len(self.models)
            * len(self.p_gt)
            * len(self.velocity)
            * (1 if self.x_f23 is None else len(self.x_f23))
        )

    def job_mem_mb(self) -> int:
        """Memory (MB) a sweep job declares: its lanes' share of the study, plus a base."""
        per_job = math.ceil(self.n_lanes / (len(self.cases) * self.p_gt_blocks * self.velocity_blocks))
        return int(JOB_BASE_MB + math.ceil(per_job * BYTES_PER_LANE / 1e6))

    def single_job_runtime_min(self) -> int:
        """Minutes a one-job study declares: three times its estimated CPU, at least ten."""
        return max(10, math.ceil(3 * self.estimated_cpu_s / 60))

    def aggregate_mem_mb(self) -> int:
        """Memory (MB) the aggregate declares: every part and the merged dataset at once."""
        return int(2 * JOB_BASE_MB + math.ceil(3 * self.n_lanes * BYTES_PER_LANE / 10 / 1e6))

    # ----- what a job or the aggregate needs, as canonical JSON
    def _common(self) -> dict:
        return {
            "study": self.name,
            "kind": self.kind,
            "description": self.description,
            "models": list(self.models),
            "solvers": list(self.solvers),
            "max_collisions": self.max_collisions,
            "cascade_shortcut": self.cascade_shortcut,
            "ode": dict(self.ode),
            "validity": dict(self.validity),
        }

    def job_spec(self, case: str, p_block: int, v_block: int) -> dict:
        if case not in self.cases:
            raise CradleInputError(f"studies.{self.name}.cases", f"has no case {case!r}")
        if not (0 <= p_block < self.p_gt_blocks and 0 <= v_block < self.velocity_blocks):
            raise CradleInputError(f"studies.{self.name}", f"has no block p{p_block}_v{v_block}")
        return job_spec_of(self.spec(), case, p_block, v_block)

    def job_digests(self) -> list[str]:
        """The digest of every job's spec, in :meth:`jobs` order (what each part must record)."""
        return [spec_digest(self.job_spec(*job)) for job in self.jobs()]

    def spec(self) -> dict:
        """The whole study (the aggregate's params; stored in the dataset as ``cradle_study``)."""
        return {
            **self._common(),
            "cases": list(self.cases),
            "library": dict(self.library),
            "p_gt": list(self.p_gt),
            "p_gt_blocks": self.p_gt_blocks,
            "velocity": list(self.velocity),
            "velocity_blocks": self.velocity_blocks,
            "x_f23": None if self.x_f23 is None else list(self.x_f23),
            "table": self.table,
        }


def _block(values: Sequence[float], blocks: int, i: int) -> list[float]:
    """Block ``i`` of ``blocks`` near-equal consecutive blocks of ``values``."""
    return [values[k] for k in np.array_split(np.arange(len(values)), blocks)[i]]


def job_spec_of(study_spec: Mapping[str, Any], case: str, p_block: int, v_block: int) -> dict:
    """One job's spec from the study's (:meth:`Study.spec`): the part (case, p_gt block,
    velocity block) and only the data that case needs."""
    common = ("study", "kind", "description", "models", "solvers", "max_collisions", "cascade_shortcut", "ode")
    return {
        **{k: study_spec[k] for k in common},
        "validity": dict(study_spec.get("validity", thresholds_spec(ValidityThresholds()))),
        "case": case,
        "library": library_subset(study_spec["library"], [case]),
        "p_gt_block": p_block,
        "velocity_block": v_block,
        "p_gt": _block(study_spec["p_gt"], study_spec["p_gt_blocks"], p_block),
        "velocity": _block(study_spec["velocity"], study_spec["velocity_blocks"], v_block),
        "x_f23": None if study_spec["x_f23"] is None else list(study_spec["x_f23"]),
    }


def job_specs_of(study_spec: Mapping[str, Any]) -> list[dict]:
    """Every job's spec, in dataset order (case, then p_gt block, then velocity block)."""
    return [
        job_spec_of(study_spec, c, i, j)
        for c in study_spec["cases"]
        for i in range(study_spec["p_gt_blocks"])
        for j in range(study_spec["velocity_blocks"])
    ]


def spec_digest(spec: Mapping[str, Any]) -> str:
    """SHA-256 of a spec's canonical JSON: what a part records of the job it was computed from."""
    return hashlib.sha256(canonical_json(plain(spec)).encode("utf-8")).hexdigest()


def canonical_json(obj: Any) -> str:
    """Deterministic JSON (sorted keys, full float precision): a Snakemake param and a dataset attr."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"))


def library_subset(raw: Mapping[str, Any], case_names: Sequence[str]) -> dict:
    """The raw materials/oils/cases entries that ``case_names`` need, nothing else."""
    out: dict[str, dict[str, Any]] = {"materials": {}, "oils": {}, "cases": {"three_body": {}, "two_body": {}}}
    for kind in ("three_body", "two_body"):
        for name, d in (raw["cases"].get(kind) or {}).items():
            if name in case_names:
                out["cases"][kind][name] = d
                out["materials"][d["material"]] = raw["materials"][d["material"]]
                out["oils"][d["oil"]] = raw["oils"][d["oil"]]
    chains = {n: d for n, d in (raw["cases"].get("chains") or {}).items() if n in case_names}
    if chains:  # only then: the specs of two- and three-body studies stay as they were
        out["cases"]["chains"] = chains
        for d in chains.values():
            for body in d["bodies"]:
                out["materials"][body["material"]] = raw["materials"][body["material"]]
            for contact in d["contacts"]:
                if contact.get("oil") is not None:
                    out["oils"][contact["oil"]] = raw["oils"][contact["oil"]]
    return out


@dataclass(frozen=True)
class Studies:
    """A validated config: the library of cases and all studies."""

    library: Library
    raw_library: Mapping[str, Any]
    studies: Mapping[str, Study]

    def __getitem__(self, name: str) -> Study:
        if name not in self.studies:
            raise CradleInputError("studies", f"no study {name!r}; defined: {', '.join(self.studies) or '(none)'}")
        return self.studies[name]

    def __contains__(self, name: str) -> bool:
        return name in self.studies

    def __iter__(self):
        return iter(self.studies)


def load_raw_library(config: Mapping[str, Any], base_dir: str | Path = ".") -> dict:
    """Materials, oils and cases from the data files, with the config's inline entries merged over them.

    File paths (``data_dir``, ``materials_file``, ...) are relative to ``base_dir``
    (the workflow's working directory).
    """
    base = Path(base_dir)
    data_dir = config.get("data_dir", "config")
    if not isinstance(data_dir, str):
        raise CradleInputError("data_dir", f"must be a directory path, got {data_dir!r}")
    raw = {}
    for what in ("materials", "oils", "cases"):
        key = f"{what}_file"
        fname = config.get(key) or str(Path(data_dir) / f"{what}.yaml")
        if not isinstance(fname, str):
            raise CradleInputError(key, f"must be a file path, got {fname!r}")
        path = Path(fname) if Path(fname).is_absolute() else base / fname
        where = key if config.get(key) else "data_dir"
        if not path.exists():
            raise CradleInputError(where, f"file not found: {path}")
        data = load_yaml_cached(path, where)
        extra = config.get(what)
        if extra is not None and not isinstance(extra, Mapping):
            raise CradleInputError(what, f"must be a mapping of inline {what}, got {extra!r}")
        raw[what] = plain(merge_entries(data, extra))
    return raw


def load_studies(config: Mapping[str, Any], base_dir: str | Path = ".") -> Studies:
    """Validate a whole workflow config and return its studies. Raises CradleInputError."""
    raw = load_raw_library(config, base_dir)
    library = build_library(raw["materials"], raw["oils"], raw["cases"])
    studies_cfg = config.get("studies")
    if studies_cfg is None:
        studies_cfg = {}
    if not isinstance(studies_cfg, Mapping):
        raise CradleInputError("studies", f"must be a mapping of study name to study, got {studies_cfg!r}")
    limits = check_limits(config.get("limits"))
    for name in studies_cfg:
        if not isinstance(name, str):
            raise CradleInputError(
                f"studies.{name!r}", f"a study name must be text, got {type(name).__name__} {name!r}"
            )
    validity = thresholds_spec(thresholds_from_config(config.get("validity")))
    studies = {
        name: replace(_study(name, d, library, raw, limits), validity=validity) for name, d in studies_cfg.items()
    }
    return Studies(library=library, raw_library=raw, studies=studies)


def _study(name: str, d: Any, library: Library, raw: Mapping[str, Any], limits: Limits) -> Study:
    p = f"studies.{name}"
    check_name(p, name, "study name")  # matched whole (a `$` would pass "nl\n")
    if not isinstance(d, Mapping):
        raise CradleInputError(p, f"must be a mapping, got {d!r}")
    refuse_renamed(d, RENAMED_STUDY_KEYS, p)
    known_keys(d, STUDY_KEYS, p)
    for req in ("cases", "models", "velocity_m_s"):
        if req not in d:
            raise CradleInputError(f"{p}.{req}", "is required but missing")

    cases = names(f"{p}.cases", d["cases"])
    kinds = set()
    for i, c in enumerate(cases):
        if c not in library.cases:
            raise CradleInputError(f"{p}.cases[{i}]", f"unknown case {c!r}; available: {', '.join(library.cases)}")
        check_name(f"{p}.cases[{i}]", c, "case name")
        kinds.add(library.cases[c].kind)
    if len(kinds) > 1:
        words = {"three_body": "three-body", "two_body": "two-body", "chain": "chain"}
        mixed = " and ".join(words[k] for k in STUDY_KINDS if k in kinds)
        raise CradleInputError(
            f"{p}.cases",
            f"mixes {mixed} cases; put them in separate studies ("
            + "; ".join(
                f"{words[k]}: {', '.join(c for c in cases if library.cases[c].kind == k)}"
                for k in STUDY_KINDS
                if k in kinds
            )
            + ")",
        )
    kind = kinds.pop()

    models = names(f"{p}.models", d["models"])
    for i, m in enumerate(models):
        if m not in MODELS:
            raise CradleInputError(f"{p}.models[{i}]", f"unknown model {m!r}; available: {', '.join(MODELS)}")
        if kind == "three_body" and not get_solver(MODELS[m].solver).solves_three_body:
            three = [n for n, mm in MODELS.items() if get_solver(mm.solver).solves_three_body]
            raise CradleInputError(
                f"{p}.models[{i}]", f"model {m!r} is a two-body model; three-body studies run {', '.join(three)}"
            )
    solver = d.get("solver")
    if solver is not None and not isinstance(solver, str):
        raise CradleInputError(f"{p}.solver", f"must be a solver name, got {solver!r}")
    solvers = []
    for m in models:
        s = solver or MODELS[m].solver
        if s not in get_model(m).solvers:
            raise CradleInputError(
                f"{p}.solver",
                f"model {m!r} runs with {' or '.join(get_model(m).solvers)}, not {s!r} "
                "(leave solver out to use each model's own solver)",
            )
        solvers.append(s)
    if kind == "chain":
        _check_chain_models(p, cases, library, models, solvers)

    max_points = limits.max_lanes
    # speeds, then pressures: the order in which the API and the command line check them
    velocity = grid(
        f"{p}.velocity_m_s", d["velocity_m_s"], "m/s", 0.0, "0 m/s", upper=VELOCITY_MAX, max_points=max_points
    )
    p_gt = grid(
        f"{p}.p_gt_Pa",
        d.get("p_gt_Pa", [5.5e8]),
        "Pa",
        P_ATM,
        f"atmospheric pressure {P_ATM:g} Pa",
        upper=P_GT_MAX,
        max_points=max_points,
    )
    p_blocks = _blocks(f"{p}.p_gt_blocks", d.get("p_gt_blocks", 1), p_gt.size, "p_gt")
    v_blocks = _blocks(f"{p}.velocity_blocks", d.get("velocity_blocks", 1), velocity.size, "velocity")

    x_f23 = None
    if d.get("x_f23_um") is not None:
        if kind == "chain":
            raise CradleInputError(
                f"{p}.x_f23_um", "sweeps the 2-3 film of three-body cases; this study is a chain study"
            )
        if kind != "three_body":
            raise CradleInputError(f"{p}.x_f23_um", "sweeps the 2-3 film of three-body cases; this study is two-body")
        x_um = grid(f"{p}.x_f23_um", d["x_f23_um"], "um", 0.0, "0 um", upper=X_F23_MAX_UM, max_points=max_points)
        x_f23 = tuple(float(x) * 1e-6 for x in x_um)
        for c in cases:
            x0 = cast(ThreeBodyCase, library.cases[c]).x0_23  # a three-body study (checked above)
            if not x_f23[0] >= x0:  # in SI, exactly as the job compares
                raise CradleInputError(
                    f"{p}.x_f23_um", f"x_f,2-3 = {x_um[0]!r} um is below x_0,2-3 = {x0 * 1e6:.12g} um of case {c!r}"
                )

    max_coll: int | None
    if kind == "chain" and "max_collisions" not in d:
        max_coll = None  # each chain's own cap, per contact (cradle.solvers.chain_series)
    else:
        max_coll = integer(f"{p}.max_collisions", d.get("max_collisions", 500), minimum=2)
    ode = d.get("ode") or {}
    if not isinstance(ode, Mapping):
        raise CradleInputError(f"{p}.ode", f"must be a mapping of ODE options, got {ode!r}")
    known_keys(ode, ODE_KEYS, f"{p}.ode")
    ode = dict(ode)
    for k in ("rtol", "atol", "v_threshold", "t_max"):
        if k in ode and ode[k] is not None:
            ode[k] = number(f"{p}.ode.{k}", ode[k])
    if "method" in ode and ode["method"] in RENAMED_ODE_METHODS:
        raise CradleInputError(
            f"{p}.ode.method",
            f"{ode['method']!r} is now spelled "
            f"{RENAMED_ODE_METHODS[ode['method']]!r} (compiled methods are named compiled_*)",
        )
    if "method" in ode and ode["method"] not in ODE_METHODS:
        raise CradleInputError(
            f"{p}.ode.method", f"unknown method {ode['method']!r}; allowed: {', '.join(ODE_METHODS)}"
        )
    try:
        ODEOptions(**ode)
    except CradleInputError as exc:
        raise CradleInputError(
            f"{p}.{exc.key}" if exc.key.startswith("ode.") else f"{p}.ode.{exc.key}", str(exc).split(": ", 1)[1]
        ) from None
    except TypeError as exc:
        raise CradleInputError(f"{p}.ode", str(exc)) from None

    n_lanes = len(cases) * len(models) * p_gt.size * velocity.size * (1 if x_f23 is None else len(x_f23))
    if n_lanes > limits.max_lanes:
        raise CradleInputError(
            p,
            f"has {n_lanes:,} lanes ({len(cases)} cases x {len(models)} models x "
            f"{p_gt.size} p_gt x {velocity.size} velocities"
            + ("" if x_f23 is None else f" x {len(x_f23)} x_f23")
            + f"), over the budget limits.max_lanes = {limits.max_lanes:,}",
        )
    # a chain lane costs about one pair collision per contact
    case_work = sum(len(cast(ChainCase, library.cases[c]).contacts) for c in cases) if kind == "chain" else len(cases)
    cpu_h = (
        sum(
            case_work * p_gt.size * velocity.size * (1 if x_f23 is None else len(x_f23)) * get_solver(s).lane_seconds
            for s in solvers
        )
        / 3600.0
    )
    if cpu_h > limits.max_cpu_hours:
        raise CradleInputError(
            p,
            f"needs about {cpu_h:.3g} CPU hours ({n_lanes:,} lanes; solvers "
            f"{', '.join(sorted(set(solvers)))}), over the budget limits.max_cpu_hours = "
            f"{limits.max_cpu_hours:g}",
        )
    _probe(p, [library.cases[c] for c in cases], models, p_gt, velocity, x_f23)

    jobs = d.get("jobs", "auto")
    if jobs not in JOB_MODES:
        raise CradleInputError(f"{p}.jobs", f"must be one of {', '.join(JOB_MODES)}, got {jobs!r}")
    blocked = p_blocks > 1 or v_blocks > 1
    if jobs == "single" and blocked:
        raise CradleInputError(
            f"{p}.jobs",
            f"is 'single', but the study sets {p_blocks} p_gt block(s) and "
            f"{v_blocks} velocity block(s); a single job has no blocks (drop the blocks or use 'split')",
        )
    single_job = jobs == "single" or (jobs == "auto" and not blocked and cpu_h * 3600.0 <= SINGLE_JOB_MAX_CPU_S)

    table = boolean(f"{p}.table", d.get("table", False))
    if table and kind == "two_body":
        raise CradleInputError(f"{p}.table", "Table 2 rows are three-body cases; this study is two-body")
    description = d.get("description", "")
    if not isinstance(description, str):
        raise CradleInputError(f"{p}.description", f"must be text, got {description!r}")
    return Study(
        name=name,
        kind=kind,
        cases=cases,
        models=models,
        solvers=tuple(solvers),
        p_gt=tuple(float(x) for x in p_gt),
        p_gt_blocks=p_blocks,
        velocity=tuple(float(v) for v in velocity),
        velocity_blocks=v_blocks,
        x_f23=x_f23,
        max_collisions=max_coll,
        cascade_shortcut=boolean(f"{p}.cascade_shortcut", d.get("cascade_shortcut", True)),
        ode=ode,
        default=boolean(f"{p}.default", d.get("default", True)),
        table=table,
        description=description,
        library=library_subset(raw, cases),
        single_job=single_job,
        estimated_cpu_s=cpu_h * 3600.0,
    )


# --------------------------------------------------------------------------- computing a job


def library_from_spec(spec: Mapping[str, Any]) -> Library:
    lib = spec["library"]
    return build_library(lib["materials"], lib["oils"], lib["cases"])

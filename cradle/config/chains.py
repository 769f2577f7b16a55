"""Validation of the ``chains:`` section (the chain studies; workflow/rules/chains.smk).

Four studies, each optional:

* ``cradle``: chains of n like spheres with a three-body case's films
  (:func:`cradle.physics.chain.cradle_chain`) for each n of ``n_bodies``;
* ``wall``: a sphere-on-wall chain case beside a two-body case (the same sphere on a like sphere);
* ``striker``: a three-body case with the striker's radius scaled by each of ``radius_ratios``;
* ``simultaneous``: the ``cradle`` chains under a second model (default the simultaneous one, all
  N - 1 films at once), on the St grid and search tolerance of its solver's registry entry
  (``critical_search``), beside the series model.

Defaults filled in; every error names the key path, the value and what is allowed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from cradle.config.checks import float_tuple, integer, mapping, st_range, tolerance
from cradle.errors import CradleInputError
from cradle.physics.chain import MAX_SPHERES
from cradle.physics.constants import P_GT_DEFAULT
from cradle.physics.models import get_model
from cradle.physics.parameters import check_p_gt
from cradle.solvers.registry import get_solver, kernel_groups_of

CONFIG_DEFAULTS: dict[str, Any] = {
    "model": "current",
    "p_gt_Pa": P_GT_DEFAULT,
    "st_range": [0.01, 1.0e4],
    "n_grid": 240,
    "rtol": 1e-8,
    "cradle": {"case": "hmu_cs_tk", "n_bodies": [2, 3, 4, 5, 6, 7, 8]},
    "wall": {"case": "wall_tb_hmu_ss", "beside": "tb_hmu_ss"},
    "striker": {"case": "hmu_cs_tk", "radius_ratios": [0.5, 0.625, 0.75, 0.875, 1.0, 1.25, 1.5, 1.75, 2.0]},
    "simultaneous": {"case": "hmu_cs_tk", "n_bodies": [2, 3, 4, 5, 6, 7, 8], "model": "simultaneous"},
}
STUDIES = ("cradle", "wall", "striker", "simultaneous")


@dataclass(frozen=True)
class CradleChainSettings:
    """Chains of n like spheres with a three-body case's films, for each n of ``n_bodies``."""

    case: str
    n_bodies: tuple[int, ...]


@dataclass(frozen=True)
class WallChainSettings:
    """A sphere-on-wall chain case, beside a two-body case."""

    case: str
    beside: str


@dataclass(frozen=True)
class StrikerChainSettings:
    """A three-body case with the striker's radius scaled by each of ``radius_ratios``."""

    case: str
    radius_ratios: tuple[float, ...]


@dataclass(frozen=True)
class SimultaneousChainSettings:
    """The ``cradle`` chains of ``case`` under a second ``model``."""

    case: str
    n_bodies: tuple[int, ...]
    model: str


@dataclass(frozen=True)
class ChainSettings:
    """The validated ``chains:`` section; a study set to null is ``None`` (not run)."""

    model: str
    p_gt_Pa: float
    st_range: tuple[float, float]
    n_grid: int
    rtol: float
    cradle: CradleChainSettings | None = None
    wall: WallChainSettings | None = None
    striker: StrikerChainSettings | None = None
    simultaneous: SimultaneousChainSettings | None = None

    def studies(self) -> tuple[str, ...]:
        """The chain studies this section runs."""
        return tuple(s for s in STUDIES if getattr(self, s) is not None)


def _case(library, name: Any, kind: str, p: str) -> str:
    if library is None:
        return name
    if not isinstance(name, str) or name not in library.cases:
        raise CradleInputError(p, f"unknown case {name!r}; available: {', '.join(library.cases)}")
    if library.cases[name].kind != kind:
        raise CradleInputError(p, f"case {name!r} is a {library.cases[name].kind} case; a {kind} case is needed")
    return name


def _study_settings(section: Any, which: str, p: str) -> dict | None:
    """A study's settings over its defaults; ``None`` where the section sets it to null."""
    if which in section and section[which] is None:
        return None
    return {**CONFIG_DEFAULTS[which], **mapping(f"{p}.{which}", section.get(which, {}), CONFIG_DEFAULTS[which])}


def _n_bodies(value: Any, key: str) -> tuple[int, ...]:
    if not isinstance(value, list) or not value:
        raise CradleInputError(key, f"must be a non-empty list of integers, got {value!r}")
    ns = [integer(f"{key}[{i}]", k, 2, MAX_SPHERES) for i, k in enumerate(value)]
    if len(set(ns)) != len(ns):
        raise CradleInputError(key, f"repeats a value: {ns!r}")
    return tuple(sorted(ns))


def _chain_model(name: Any, key: str, n_bodies: int):
    """The model ``name`` if its solver runs on chains of ``n_bodies`` bodies."""
    if not isinstance(name, str):
        raise CradleInputError(key, f"must be a model name, got {name!r}")
    model = get_model(name)
    entry = get_solver(model.solver)
    if entry.chain is None or (entry.chain_max_contacts is not None and n_bodies - 1 > entry.chain_max_contacts):
        raise CradleInputError(
            key, f"model {model.name!r} (solver {model.solver!r}) does not run on chains of {n_bodies} bodies"
        )
    return model


def check_config(section: Any, library=None) -> ChainSettings:
    """The ``chains:`` section with defaults filled in (``library``: to check case names)."""
    p = "chains"
    if not isinstance(section, dict):
        raise CradleInputError(p, f"must be a mapping, got {section!r}")
    mapping(p, section, CONFIG_DEFAULTS)
    cfg = {**CONFIG_DEFAULTS, **{k: v for k, v in section.items() if k not in STUDIES}}
    model = get_model(cfg["model"]) if isinstance(cfg["model"], str) else None
    if model is None:
        raise CradleInputError(f"{p}.model", f"must be a model name, got {cfg['model']!r}")
    entry = get_solver(model.solver)
    if entry.chain is None:
        raise CradleInputError(
            f"{p}.model", f"model {model.name!r} has no series model on chains (solver {model.solver!r})"
        )
    p_gt = check_p_gt(cfg["p_gt_Pa"], f"{p}.p_gt_Pa")
    window = st_range(f"{p}.st_range", cfg["st_range"])
    n_grid = integer(f"{p}.n_grid", cfg["n_grid"], 8, 100_000)
    rtol = tolerance(f"{p}.rtol", cfg["rtol"])
    cradle = wall = striker = simultaneous = None
    c = _study_settings(section, "cradle", p)
    if c is not None:
        _case(library, c["case"], "three_body", f"{p}.cradle.case")
        cradle = CradleChainSettings(case=c["case"], n_bodies=_n_bodies(c["n_bodies"], f"{p}.cradle.n_bodies"))
    sim = _study_settings(section, "simultaneous", p)
    if sim is not None:
        _case(library, sim["case"], "three_body", f"{p}.simultaneous.case")
        ns = _n_bodies(sim["n_bodies"], f"{p}.simultaneous.n_bodies")
        _chain_model(sim["model"], f"{p}.simultaneous.model", max(ns))
        simultaneous = SimultaneousChainSettings(case=sim["case"], n_bodies=ns, model=sim["model"])
    w = _study_settings(section, "wall", p)
    if w is not None:
        _case(library, w["case"], "chain", f"{p}.wall.case")
        _case(library, w["beside"], "two_body", f"{p}.wall.beside")
        if library is not None and len(library.cases[w["case"]].contacts) != 1:
            raise CradleInputError(f"{p}.wall.case", "must be a chain of one sphere and a wall (one contact)")
        wall = WallChainSettings(case=w["case"], beside=w["beside"])
    s = _study_settings(section, "striker", p)
    if s is not None:
        _case(library, s["case"], "three_body", f"{p}.striker.case")
        if not isinstance(s["radius_ratios"], list):
            raise CradleInputError(
                f"{p}.striker.radius_ratios", f"must be a non-empty list, got {s['radius_ratios']!r}"
            )
        ratios = float_tuple(f"{p}.striker.radius_ratios", s["radius_ratios"])
        striker = StrikerChainSettings(case=s["case"], radius_ratios=tuple(sorted(ratios)))
    if entry.chain_max_contacts is not None:
        needed = {
            "cradle": None if cradle is None else max(cradle.n_bodies) - 1,
            "striker": None if striker is None else 2,
        }
        for study, contacts in needed.items():
            if contacts is not None and contacts > entry.chain_max_contacts:
                raise CradleInputError(
                    f"{p}.model",
                    f"model {model.name!r} (solver {model.solver!r}) runs on chains of at most "
                    f"{entry.chain_max_contacts} contact(s); the {study} study needs {contacts} "
                    f"(set chains.{study}: null to skip it)",
                )
    return ChainSettings(
        model=cfg["model"],
        p_gt_Pa=p_gt,
        st_range=window,
        n_grid=n_grid,
        rtol=rtol,
        cradle=cradle,
        wall=wall,
        striker=striker,
        simultaneous=simultaneous,
    )


def study_kernel_groups(cfg: ChainSettings, which: str) -> list[str]:
    """The compiled kernel groups chain study ``which`` of a checked section runs: the chain
    series', and for the ``simultaneous`` study those of its model's solver."""
    groups = {"chains"}
    if which == "simultaneous" and cfg.simultaneous is not None:
        groups.update(kernel_groups_of([get_model(cfg.simultaneous.model).solver]))
    return sorted(groups)


__all__ = ["CONFIG_DEFAULTS", "STUDIES", "ChainSettings", "check_config", "study_kernel_groups"]

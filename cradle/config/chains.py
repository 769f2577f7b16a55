"""Validation of the ``chains:`` section (the chain studies; workflow/rules/chains.smk).

Three studies, each optional:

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

import copy
from typing import Any

from cradle.errors import CradleInputError
from cradle.physics.chain import MAX_SPHERES
from cradle.physics.constants import P_GT_DEFAULT
from cradle.physics.models import get_model
from cradle.physics.parameters import check_p_gt, positive_number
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


def _keys(d: Any, allowed, p: str) -> dict:
    if not isinstance(d, dict):
        raise CradleInputError(p, f"must be a mapping, got {d!r}")
    for k in d:
        if k not in allowed:
            raise CradleInputError(f"{p}.{k}", f"unknown key; allowed: {', '.join(sorted(allowed))}")
    return d


def _case(library, name: Any, kind: str, p: str) -> str:
    if library is None:
        return name
    if not isinstance(name, str) or name not in library.cases:
        raise CradleInputError(p, f"unknown case {name!r}; available: {', '.join(library.cases)}")
    if library.cases[name].kind != kind:
        raise CradleInputError(p, f"case {name!r} is a {library.cases[name].kind} case; a {kind} case is needed")
    return name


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


def check_config(section: Any, library=None) -> dict:
    """The ``chains:`` section with defaults filled in (``library``: to check case names)."""
    p = "chains"
    _keys(section, CONFIG_DEFAULTS, p)
    cfg = copy.deepcopy(CONFIG_DEFAULTS)
    for k, v in section.items():
        if k in STUDIES:
            if v is None:
                cfg[k] = None
                continue
            cfg[k] = {**cfg[k], **_keys(v, CONFIG_DEFAULTS[k], f"{p}.{k}")}
        else:
            cfg[k] = v
    model = get_model(cfg["model"]) if isinstance(cfg["model"], str) else None
    if model is None:
        raise CradleInputError(f"{p}.model", f"must be a model name, got {cfg['model']!r}")
    entry = get_solver(model.solver)
    if entry.chain is None:
        raise CradleInputError(
            f"{p}.model", f"model {model.name!r} has no series model on chains (solver {model.solver!r})"
        )
    cfg["p_gt_Pa"] = check_p_gt(cfg["p_gt_Pa"], f"{p}.p_gt_Pa")
    sr = cfg["st_range"]
    if not (isinstance(sr, (list, tuple)) and len(sr) == 2):
        raise CradleInputError(f"{p}.st_range", f"must be [st_min, st_max], got {sr!r}")
    lo, hi = positive_number(f"{p}.st_range[0]", sr[0]), positive_number(f"{p}.st_range[1]", sr[1])
    if not hi > lo:
        raise CradleInputError(f"{p}.st_range", f"st_max must exceed st_min, got {sr!r}")
    cfg["st_range"] = [lo, hi]
    n = cfg["n_grid"]
    if isinstance(n, bool) or not isinstance(n, int) or not 8 <= n <= 100_000:
        raise CradleInputError(f"{p}.n_grid", f"must be an integer in [8, 100000], got {n!r}")
    rtol = positive_number(f"{p}.rtol", cfg["rtol"])
    if not rtol < 0.1:
        raise CradleInputError(f"{p}.rtol", f"must lie in (0, 0.1), got {cfg['rtol']!r}")
    cfg["rtol"] = rtol
    for study in ("cradle", "simultaneous"):
        if cfg[study] is None:
            continue
        c = cfg[study]
        _case(library, c["case"], "three_body", f"{p}.{study}.case")
        ns = c["n_bodies"]
        if not isinstance(ns, list) or not ns:
            raise CradleInputError(f"{p}.{study}.n_bodies", f"must be a non-empty list of integers, got {ns!r}")
        for i, k in enumerate(ns):
            if isinstance(k, bool) or not isinstance(k, int) or not 2 <= k <= MAX_SPHERES:
                raise CradleInputError(
                    f"{p}.{study}.n_bodies[{i}]", f"must be an integer in [2, {MAX_SPHERES}], got {k!r}"
                )
        if len(set(ns)) != len(ns):
            raise CradleInputError(f"{p}.{study}.n_bodies", f"repeats a value: {ns!r}")
        c["n_bodies"] = sorted(ns)
    if cfg["simultaneous"] is not None:
        _chain_model(cfg["simultaneous"]["model"], f"{p}.simultaneous.model", max(cfg["simultaneous"]["n_bodies"]))
    if cfg["wall"] is not None:
        _case(library, cfg["wall"]["case"], "chain", f"{p}.wall.case")
        _case(library, cfg["wall"]["beside"], "two_body", f"{p}.wall.beside")
        if library is not None and len(library.cases[cfg["wall"]["case"]].contacts) != 1:
            raise CradleInputError(f"{p}.wall.case", "must be a chain of one sphere and a wall (one contact)")
    if cfg["striker"] is not None:
        s = cfg["striker"]
        _case(library, s["case"], "three_body", f"{p}.striker.case")
        rr = s["radius_ratios"]
        if not isinstance(rr, list) or not rr:
            raise CradleInputError(f"{p}.striker.radius_ratios", f"must be a non-empty list, got {rr!r}")
        s["radius_ratios"] = sorted(positive_number(f"{p}.striker.radius_ratios[{i}]", r) for i, r in enumerate(rr))
    if entry.chain_max_contacts is not None:
        needed = {
            "cradle": None if cfg["cradle"] is None else max(cfg["cradle"]["n_bodies"]) - 1,
            "striker": None if cfg["striker"] is None else 2,
        }
        for study, contacts in needed.items():
            if contacts is not None and contacts > entry.chain_max_contacts:
                raise CradleInputError(
                    f"{p}.model",
                    f"model {model.name!r} (solver {model.solver!r}) runs on chains of at most "
                    f"{entry.chain_max_contacts} contact(s); the {study} study needs {contacts} "
                    f"(set chains.{study}: null to skip it)",
                )
    return cfg


def study_kernel_groups(cfg: dict, which: str) -> list[str]:
    """The compiled kernel groups chain study ``which`` of a checked section runs: the chain
    series', and for the ``simultaneous`` study those of its model's solver."""
    groups = {"chains"}
    if which == "simultaneous":
        groups.update(kernel_groups_of([get_model(cfg["simultaneous"]["model"]).solver]))
    return sorted(groups)


__all__ = ["CONFIG_DEFAULTS", "STUDIES", "check_config", "study_kernel_groups"]

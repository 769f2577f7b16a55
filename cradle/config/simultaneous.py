"""Validation of the ``simultaneous:`` section (defaults filled in, errors name the key)."""

from __future__ import annotations

from typing import Any

from cradle.errors import CradleInputError
from cradle.physics.parameters import positive_number
from cradle.solvers.simultaneous.model import SIM_METHODS

#: The ``simultaneous:`` section of config/config.yaml (workflow/rules/simultaneous.smk) and defaults.
CONFIG_DEFAULTS: dict[str, Any] = {
    "study": "simultaneous",
    "figure_cases": ["hmu_cs_tk", "lmu_cs_tn"],
    "st_range": [0.1, 1000.0],
    "n_grid": 400,
    "rtol": 1e-6,
    "st_max_figure": 20.0,
    "work_precision": {
        "case": "hmu_cs_tk",
        "stokes": [1.0, 3.0, 4.2, 6.0, 15.0],
        "methods": ["compiled_radau", "LSODA", "Radau", "BDF", "RK45"],
        "rtols": [1e-4, 1e-6, 1e-8, 1e-10],
    },
}


def check_config(section, studies=None, library=None) -> dict:
    """Validate the ``simultaneous:`` config section; return it with defaults filled in.

    Raises :class:`CradleInputError` naming the key path, the value and what is allowed.
    ``studies``: :class:`cradle.config.study.Studies` (the named study must exist, hold three-body
    cases and the models ``current`` and ``simultaneous``); ``library``: to check case names.
    """
    p = "simultaneous"
    if not isinstance(section, dict):
        raise CradleInputError(p, f"must be a mapping, got {section!r}")
    allowed = set(CONFIG_DEFAULTS)
    for k in section:
        if k not in allowed:
            raise CradleInputError(f"{p}.{k}", f"unknown key; allowed: {', '.join(sorted(allowed))}")
    cfg = {**CONFIG_DEFAULTS, **section}
    wp_in = section.get("work_precision")
    if wp_in is not None and not isinstance(wp_in, dict):
        raise CradleInputError(f"{p}.work_precision", f"must be a mapping, got {wp_in!r}")
    cfg["work_precision"] = {**CONFIG_DEFAULTS["work_precision"], **(wp_in or {})}
    for key, value in (("figure_cases", cfg["figure_cases"]),) + tuple(
        (f"work_precision.{k}", cfg["work_precision"][k]) for k in ("stokes", "methods", "rtols")
    ):
        if not isinstance(value, list) or not value:
            raise CradleInputError(f"{p}.{key}", f"must be a non-empty list, got {value!r}")
    for key in ("study",):
        if not isinstance(cfg[key], str):
            raise CradleInputError(f"{p}.{key}", f"must be a study name, got {cfg[key]!r}")
    if not isinstance(cfg["work_precision"]["case"], str):
        raise CradleInputError(
            f"{p}.work_precision.case", f"must be a case name, got {cfg['work_precision']['case']!r}"
        )

    sr = cfg["st_range"]
    if not (isinstance(sr, (list, tuple)) and len(sr) == 2):
        raise CradleInputError(f"{p}.st_range", f"must be [st_min, st_max], got {sr!r}")
    lo, hi = positive_number(f"{p}.st_range[0]", sr[0]), positive_number(f"{p}.st_range[1]", sr[1])
    if not hi > lo:
        raise CradleInputError(f"{p}.st_range", f"st_max must exceed st_min, got {sr!r}")
    cfg["st_range"] = [lo, hi]
    n = cfg["n_grid"]
    if not (isinstance(n, int) and not isinstance(n, bool) and 3 <= n <= 10000):
        raise CradleInputError(f"{p}.n_grid", f"must be an integer in [3, 10000], got {n!r}")
    cfg["rtol"] = positive_number(f"{p}.rtol", cfg["rtol"])
    if not cfg["rtol"] < 0.1:
        raise CradleInputError(f"{p}.rtol", f"must lie in (0, 0.1), got {cfg['rtol']!r}")
    cfg["st_max_figure"] = positive_number(f"{p}.st_max_figure", cfg["st_max_figure"])
    wp = cfg["work_precision"]
    for k in wp:
        if k not in CONFIG_DEFAULTS["work_precision"]:
            raise CradleInputError(f"{p}.work_precision.{k}", "unknown key; allowed: case, stokes, methods, rtols")
    wp["stokes"] = [positive_number(f"{p}.work_precision.stokes[{i}]", s) for i, s in enumerate(wp["stokes"])]
    wp["rtols"] = [positive_number(f"{p}.work_precision.rtols[{i}]", s) for i, s in enumerate(wp["rtols"])]
    if not (wp["stokes"] and wp["rtols"]):
        raise CradleInputError(f"{p}.work_precision", "stokes and rtols must not be empty")
    for i, m in enumerate(wp["methods"]):
        if m not in SIM_METHODS:
            raise CradleInputError(
                f"{p}.work_precision.methods[{i}]", f"unknown method {m!r}; allowed: {', '.join(SIM_METHODS)}"
            )
    if studies is not None:
        name = cfg["study"]
        if name not in studies:
            raise CradleInputError(f"{p}.study", f"no study named {name!r} in studies:")
        st = studies[name]
        for m in ("current", "simultaneous"):
            if m not in st.models:
                raise CradleInputError(f"{p}.study", f"study {name!r} must run model {m!r} (has {list(st.models)})")
        if st.kind != "three_body":
            raise CradleInputError(f"{p}.study", f"study {name!r} must hold three-body cases")
        if len(st.p_gt) != 1:
            raise CradleInputError(f"{p}.study", f"study {name!r} must have one p_gt value, has {len(st.p_gt)}")
        cfg["p_gt"] = float(st.p_gt[0])
        cfg["cases"] = list(st.cases)
        for i, c in enumerate(cfg["figure_cases"]):
            if c not in st.cases:
                raise CradleInputError(
                    f"{p}.figure_cases[{i}]", f"case {c!r} is not in study {name!r} ({list(st.cases)})"
                )
    if library is not None:
        c = cfg["work_precision"]["case"]
        if c not in library.three_body_cases:
            raise CradleInputError(
                f"{p}.work_precision.case",
                f"unknown three-body case {c!r}; available: {', '.join(library.three_body_cases)}",
            )
    return cfg

"""Validation of the ``simultaneous:`` section (defaults filled in, errors name the key)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from cradle.config.checks import float_tuple, integer, mapping, names, number, st_range, tolerance
from cradle.errors import CradleInputError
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


@dataclass(frozen=True)
class SimultaneousWorkPrecision:
    """The simultaneous model's work-precision runs: one case at these St, methods and rtols."""

    case: str
    stokes: tuple[float, ...]
    methods: tuple[str, ...]
    rtols: tuple[float, ...]


@dataclass(frozen=True)
class SimultaneousSettings:
    """The validated ``simultaneous:`` section; ``p_gt`` (Pa) and ``cases`` are the study's."""

    study: str
    figure_cases: tuple[str, ...]
    st_range: tuple[float, float]
    n_grid: int
    rtol: float
    #: upper bound of the figure's St axis (a single number: an axis limit, not a window)
    st_max_figure: float
    work_precision: SimultaneousWorkPrecision
    p_gt: float | None = None
    cases: tuple[str, ...] = ()


def check_config(section, studies=None, library=None) -> SimultaneousSettings:
    """Validate the ``simultaneous:`` config section; return it with defaults filled in.

    Raises :class:`CradleInputError` naming the key path, the value and what is allowed.
    ``studies``: :class:`cradle.config.study.Studies` (the named study must exist, hold three-body
    cases and the models ``current`` and ``simultaneous``); ``library``: to check case names.
    """
    p = "simultaneous"
    mapping(p, section, CONFIG_DEFAULTS)
    cfg = {**CONFIG_DEFAULTS, **section}
    wp_in = section.get("work_precision")
    if wp_in is not None and not isinstance(wp_in, Mapping):
        raise CradleInputError(f"{p}.work_precision", f"must be a mapping, got {wp_in!r}")
    mapping(f"{p}.work_precision", wp_in or {}, CONFIG_DEFAULTS["work_precision"])
    wp = {**CONFIG_DEFAULTS["work_precision"], **(wp_in or {})}
    figure_cases = names(f"{p}.figure_cases", cfg["figure_cases"], what="case name", one=False)
    if not isinstance(cfg["study"], str):
        raise CradleInputError(f"{p}.study", f"must be a study name, got {cfg['study']!r}")
    if not isinstance(wp["case"], str):
        raise CradleInputError(f"{p}.work_precision.case", f"must be a case name, got {wp['case']!r}")
    window = st_range(f"{p}.st_range", cfg["st_range"])
    n_grid = integer(f"{p}.n_grid", cfg["n_grid"], 3, 10000)
    rtol = tolerance(f"{p}.rtol", cfg["rtol"])
    st_max_figure = number(f"{p}.st_max_figure", cfg["st_max_figure"], above=0.0, above_text="0")
    methods = names(f"{p}.work_precision.methods", wp["methods"], SIM_METHODS, "method", one=False)
    work_precision = SimultaneousWorkPrecision(
        case=wp["case"],
        stokes=float_tuple(f"{p}.work_precision.stokes", wp["stokes"]),
        methods=methods,
        rtols=float_tuple(f"{p}.work_precision.rtols", wp["rtols"]),
    )
    p_gt, cases = None, ()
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
        p_gt, cases = float(st.p_gt[0]), tuple(st.cases)
        for i, c in enumerate(figure_cases):
            if c not in st.cases:
                raise CradleInputError(
                    f"{p}.figure_cases[{i}]", f"case {c!r} is not in study {name!r} ({list(st.cases)})"
                )
    if library is not None and work_precision.case not in library.three_body_cases:
        raise CradleInputError(
            f"{p}.work_precision.case",
            f"unknown three-body case {work_precision.case!r}; available: {', '.join(library.three_body_cases)}",
        )
    return SimultaneousSettings(
        study=cfg["study"],
        figure_cases=figure_cases,
        st_range=window,
        n_grid=n_grid,
        rtol=rtol,
        st_max_figure=st_max_figure,
        work_precision=work_precision,
        p_gt=p_gt,
        cases=cases,
    )

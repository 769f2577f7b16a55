"""Validation of the ``figures:`` section (which studies and settings Figures 5-12 use).

Every key is checked here, at parse time, for what it is: study names for a study of the
right kind, case names for a three-body case, numbers finite and in range, grids with
``min < max``; an error names the full key path.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from cradle.errors import CradleInputError
from cradle.physics.constants import P_ATM
from cradle.physics.inputs import integer, known_keys, number
from cradle.physics.models import MODELS
from cradle.solvers.registry import get_solver

FIGURE_KEYS = (
    "threebody_study",
    "twobody_studies",
    "table_study",
    "fig08_cases",
    "st_max_threebody",
    "st_max_twobody",
    "critical",
    "fig06",
    "fig09",
)
CRITICAL_KEYS = ("st_min", "st_max", "n_grid", "rtol")
STOKES_KEYS = ("min", "max", "n_grid", "rtol")
FIG06_KEYS = ("case", "model", "p_gt", "x_f23_um", "stokes")
FIG09_KEYS = ("case", "model", "p_gt", "stokes")
#: Models whose three-body St axis is traced with the closed form (the boundary figures): exact solvers.
BOUNDARY_MODELS = tuple(n for n, m in MODELS.items() if get_solver(m.solver).exact)
ST_LIMITS = (1e-8, 1e8)
#: The case pairs Figures 10-12 compare (the paper's panels), drawn under model "current".
EFFECT_PAIRS = {
    "fig10": (("hmu_cs_tk", "lmu_cs_tk"), ("hmu_ss_tn", "lmu_ss_tn")),
    "fig11": (("hmu_cs_tk", "hmu_ss_tk"), ("lmu_cs_tn", "lmu_ss_tn")),
    "fig12": (("hmu_cs_tk", "hmu_cs_tn"), ("lmu_ss_tk", "lmu_ss_tn")),
}
#: The case and models Figure 5 draws (with and without the 2-3 bridge).
FIG05_CASE, FIG05_MODELS = "hmu_cs_tk", ("current", "no-bridge")
#: The model Figures 8 and 10-12 draw.
EFFECT_MODEL = "current"


def figure_needs(fig08_cases) -> dict[str, tuple[tuple[str, ...], tuple[str, ...]]]:
    """Figure -> (cases, models) it reads from the three-body study."""
    needs = {"fig05": ((FIG05_CASE,), FIG05_MODELS), "fig08": (tuple(fig08_cases), (EFFECT_MODEL,))}
    for fig, pairs in EFFECT_PAIRS.items():
        needs[fig] = (tuple(c for pair in pairs for c in pair), (EFFECT_MODEL,))
    return needs


MAX_GRID = 100_000


def _num(key: str, v: Any, lo: float = 0.0, hi: float = math.inf, lo_text: str = "0") -> float:
    return number(key, v, above=lo, at_most=hi, above_text=lo_text)


def _keys(key: str, d: Any, allowed, required=()) -> Mapping:
    if not isinstance(d, Mapping):
        raise CradleInputError(key, f"must be a mapping with keys {', '.join(allowed)}, got {d!r}")
    known_keys(d, allowed, key, required)
    return d


def _st_window(key: str, d: Any, keys=STOKES_KEYS, lo_name="min", hi_name="max") -> dict:
    d = _keys(key, d, keys, keys)
    lo = _num(f"{key}.{lo_name}", d[lo_name], ST_LIMITS[0] / 10, ST_LIMITS[1])
    hi = _num(f"{key}.{hi_name}", d[hi_name], ST_LIMITS[0] / 10, ST_LIMITS[1])
    if not hi > lo:
        raise CradleInputError(
            f"{key}.{hi_name}", f"must exceed {lo_name} = {lo:g} (empty or reversed range), got {hi:g}"
        )
    out = dict(d)
    out.update(
        {
            lo_name: lo,
            hi_name: hi,
            "n_grid": integer(f"{key}.n_grid", d["n_grid"], 2, MAX_GRID),
            "rtol": _num(f"{key}.rtol", d["rtol"], 0.0, 0.1),
        }
    )
    return out


def _rows(key: str, d: Any, lo_bound: float, lo_text: str, hi_bound: float) -> dict:
    d = _keys(key, d, ("min", "max", "count"), ("min", "max", "count"))
    lo = _num(f"{key}.min", d["min"], lo_bound, hi_bound, lo_text)
    hi = _num(f"{key}.max", d["max"], lo_bound, hi_bound, lo_text)
    if not hi > lo:
        raise CradleInputError(f"{key}.max", f"must exceed min = {lo:g} (empty or reversed range), got {hi:g}")
    return {"min": lo, "max": hi, "count": integer(f"{key}.count", d["count"], 2, 4000)}


def _case(key: str, name: Any, library) -> str:
    if library is None:
        return name
    if not isinstance(name, str) or name not in library.three_body_cases:
        raise CradleInputError(
            key, f"unknown three-body case {name!r}; available: {', '.join(library.three_body_cases)}"
        )
    return name


def _model(key: str, name: Any) -> str:
    if not isinstance(name, str) or name not in BOUNDARY_MODELS:
        raise CradleInputError(
            key, f"must be a closed-form three-body model ({', '.join(BOUNDARY_MODELS)}), got {name!r}"
        )
    return name


def _study(key: str, name: Any, studies, kind: str, table: bool = False):
    if studies is None:
        return name
    if not isinstance(name, str) or name not in studies:
        raise CradleInputError(key, f"no study {name!r}; defined: {', '.join(studies) or '(none)'}")
    st = studies[name]
    if st.kind != kind:
        raise CradleInputError(
            key, f"study {name!r} is {st.kind.replace('_', '-')}; this figure needs a {kind.replace('_', '-')} study"
        )
    if table and not st.table:
        raise CradleInputError(key, f"study {name!r} has no Table 2 (set table: true in it)")
    return st


def check_figure_config(cfg, studies=None, library=None) -> dict:
    """Validate the ``figures:`` section of config.yaml; errors name the key path."""
    p = "figures"
    cfg = _keys(p, cfg, FIGURE_KEYS, FIGURE_KEYS)
    out = dict(cfg)
    three = _study(f"{p}.threebody_study", cfg["threebody_study"], studies, "three_body")
    _study(f"{p}.table_study", cfg["table_study"], studies, "three_body", table=True)
    tb = cfg["twobody_studies"]
    if isinstance(tb, str) or not isinstance(tb, (list, tuple)) or not tb:
        raise CradleInputError(f"{p}.twobody_studies", f"must be a non-empty list of study names, got {tb!r}")
    for i, s in enumerate(tb):
        _study(f"{p}.twobody_studies[{i}]", s, studies, "two_body")
    f8 = cfg["fig08_cases"]
    if not isinstance(f8, (list, tuple)) or len(f8) != 2:
        raise CradleInputError(f"{p}.fig08_cases", f"must be a list of two three-body cases, got {f8!r}")
    for i, c in enumerate(f8):
        _case(f"{p}.fig08_cases[{i}]", c, library)
        if studies is not None and c not in three.cases:
            raise CradleInputError(
                f"{p}.fig08_cases[{i}]",
                f"case {c!r} is not in study {cfg['threebody_study']!r} ({', '.join(three.cases)})",
            )
    if studies is not None:
        for fig, (cases, models) in figure_needs(f8).items():
            lacking = [c for c in cases if c not in three.cases] + [m for m in models if m not in three.models]
            if lacking:
                raise CradleInputError(
                    f"{p}.threebody_study",
                    f"study {cfg['threebody_study']!r} lacks "
                    f"{', '.join(map(repr, lacking))}, which {fig} draws (it needs cases "
                    f"{', '.join(cases)} and models {', '.join(models)}); add them to the study",
                )
    for key in ("st_max_threebody", "st_max_twobody"):
        out[key] = _num(f"{p}.{key}", cfg[key], 0.0, ST_LIMITS[1])
    out["critical"] = _st_window(f"{p}.critical", cfg["critical"], CRITICAL_KEYS, "st_min", "st_max")
    f6 = _keys(f"{p}.fig06", cfg["fig06"], FIG06_KEYS, FIG06_KEYS)
    case6 = _case(f"{p}.fig06.case", f6["case"], library)
    rows6 = _rows(f"{p}.fig06.x_f23_um", f6["x_f23_um"], 0.0, "0 um", 1e5)
    if library is not None and not rows6["min"] * 1e-6 >= library.case(case6).x0_23:  # in SI, as the job
        raise CradleInputError(
            f"{p}.fig06.x_f23_um.min",
            f"x_f,2-3 = {rows6['min']!r} um is below x_0,2-3 = "
            f"{library.case(case6).x0_23 * 1e6:.12g} um of case {case6!r}",
        )
    out["fig06"] = {
        "case": case6,
        "model": _model(f"{p}.fig06.model", f6["model"]),
        "p_gt": _num(f"{p}.fig06.p_gt", f6["p_gt"], P_ATM, 1e11, f"atmospheric pressure {P_ATM:g} Pa"),
        "x_f23_um": rows6,
        "stokes": _st_window(f"{p}.fig06.stokes", f6["stokes"]),
    }
    f9 = _keys(f"{p}.fig09", cfg["fig09"], FIG09_KEYS, FIG09_KEYS)
    out["fig09"] = {
        "case": _case(f"{p}.fig09.case", f9["case"], library),
        "model": _model(f"{p}.fig09.model", f9["model"]),
        "p_gt": _rows(f"{p}.fig09.p_gt", f9["p_gt"], P_ATM, f"atmospheric pressure {P_ATM:g} Pa", 1e11),
        "stokes": _st_window(f"{p}.fig09.stokes", f9["stokes"]),
    }
    return out

"""Validation of the ``figures:`` section (which studies and settings Figures 5-12 use).

Every key is checked here, at parse time, for what it is: study names for a study of the
right kind, case names for a three-body case, numbers finite and in range, grids with
``min < max``; an error names the full key path.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from cradle.config.checks import Axis, StWindow, axis, mapping, number, refuse_renamed, st_window
from cradle.errors import CradleInputError
from cradle.physics.constants import P_ATM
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
FIG06_KEYS = ("case", "model", "p_gt_Pa", "x_f23_um", "stokes")
FIG09_KEYS = ("case", "model", "p_gt_Pa", "stokes")
#: Former spellings (refused, naming the new one).
RENAMED_FIGURE_KEYS = {"p_gt": "p_gt_Pa"}
#: Models whose three-body St axis is traced with the closed form (the boundary figures): exact solvers.
BOUNDARY_MODELS = tuple(n for n, m in MODELS.items() if get_solver(m.solver).exact)
ST_LIMITS = (1e-8, 1e8)
#: The most points of a Stokes grid the figures search.
MAX_GRID = 100_000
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


@dataclass(frozen=True)
class Fig06Settings:
    """Figure 6: regime boundaries against x_f,2-3 (log rows in um) at one p_gt."""

    case: str
    model: str
    p_gt_Pa: float
    x_f23_um: Axis
    stokes: StWindow


@dataclass(frozen=True)
class Fig09Settings:
    """Figure 9: regime boundaries against p_gt (log rows in Pa)."""

    case: str
    model: str
    p_gt_Pa: Axis
    stokes: StWindow


@dataclass(frozen=True)
class FigureSettings:
    """The validated ``figures:`` section."""

    threebody_study: str
    twobody_studies: tuple[str, ...]
    table_study: str
    fig08_cases: tuple[str, ...]
    #: upper bounds of the figures' St axes (single numbers: an axis limit, not a window)
    st_max_threebody: float
    st_max_twobody: float
    critical: StWindow
    fig06: Fig06Settings
    fig09: Fig09Settings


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


def _stokes(key: str, value: Any) -> StWindow:
    return st_window(key, value, max_grid=MAX_GRID)


def check_figure_config(cfg, studies=None, library=None) -> FigureSettings:
    """Validate the ``figures:`` section of config.yaml; errors name the key path."""
    p = "figures"
    cfg = mapping(p, cfg, FIGURE_KEYS, FIGURE_KEYS)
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
    st_max = {
        key: number(f"{p}.{key}", cfg[key], above=0.0, at_most=ST_LIMITS[1], above_text="0")
        for key in ("st_max_threebody", "st_max_twobody")
    }
    critical = _stokes(f"{p}.critical", cfg["critical"])
    atm = f"atmospheric pressure {P_ATM:g} Pa"
    if isinstance(cfg["fig06"], dict):
        refuse_renamed(cfg["fig06"], RENAMED_FIGURE_KEYS, f"{p}.fig06")
    f6 = mapping(f"{p}.fig06", cfg["fig06"], FIG06_KEYS, FIG06_KEYS)
    case6 = _case(f"{p}.fig06.case", f6["case"], library)
    rows6 = axis(f"{p}.fig06.x_f23_um", f6["x_f23_um"], 0.0, 1e5, "0 um")
    if library is not None and not rows6.min * 1e-6 >= library.case(case6).x0_23:  # in SI, as the job
        raise CradleInputError(
            f"{p}.fig06.x_f23_um.min",
            f"x_f,2-3 = {rows6.min!r} um is below x_0,2-3 = "
            f"{library.case(case6).x0_23 * 1e6:.12g} um of case {case6!r}",
        )
    fig06 = Fig06Settings(
        case=case6,
        model=_model(f"{p}.fig06.model", f6["model"]),
        p_gt_Pa=number(f"{p}.fig06.p_gt_Pa", f6["p_gt_Pa"], above=P_ATM, at_most=1e11, above_text=atm),
        x_f23_um=rows6,
        stokes=_stokes(f"{p}.fig06.stokes", f6["stokes"]),
    )
    if isinstance(cfg["fig09"], dict):
        refuse_renamed(cfg["fig09"], RENAMED_FIGURE_KEYS, f"{p}.fig09")
    f9 = mapping(f"{p}.fig09", cfg["fig09"], FIG09_KEYS, FIG09_KEYS)
    fig09 = Fig09Settings(
        case=_case(f"{p}.fig09.case", f9["case"], library),
        model=_model(f"{p}.fig09.model", f9["model"]),
        p_gt_Pa=axis(f"{p}.fig09.p_gt_Pa", f9["p_gt_Pa"], P_ATM, 1e11, atm),
        stokes=_stokes(f"{p}.fig09.stokes", f9["stokes"]),
    )
    return FigureSettings(
        threebody_study=cfg["threebody_study"],
        twobody_studies=tuple(tb),
        table_study=cfg["table_study"],
        fig08_cases=tuple(f8),
        st_max_threebody=st_max["st_max_threebody"],
        st_max_twobody=st_max["st_max_twobody"],
        critical=critical,
        fig06=fig06,
        fig09=fig09,
    )

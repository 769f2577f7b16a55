"""Validation of the ``piezoviscous:`` section (model ehd-pv on the Table 2 cases; defaults filled in,
errors name the key)."""

from __future__ import annotations

from dataclasses import dataclass

from cradle.config.checks import (
    Axis,
    boolean,
    float_tuple,
    integer,
    mapping,
    names,
    number,
    st_axis,
    st_range,
    tolerance,
)
from cradle.errors import CradleInputError
from cradle.physics.piezoviscosity import LAWS

TABLE2_CASES = ("hmu_cs_tk", "hmu_cs_tn", "hmu_ss_tk", "hmu_ss_tn", "lmu_cs_tk", "lmu_cs_tn", "lmu_ss_tk", "lmu_ss_tn")

#: The ``piezoviscous:`` section of config/config.yaml (workflow/rules/piezoviscous.smk) and defaults.
CONFIG_DEFAULTS = {
    "cases": TABLE2_CASES,
    "law": "barus",
    # three-body traces: log St grid, bisection tolerance (relative in St)
    "st_range": [0.1, 100.0],
    "n_grid": 16,
    "rtol": 0.01,
    # the same traces at the ends of each oil's alpha range (coarser)
    "alpha_band": True,
    "alpha_band_n_grid": 8,
    # Figure 7 analogue: two-body e_w against St (linear St grid) and two-body St_c
    "two_body_cases": ["tb_hmu_ss", "tb_lmu_cs"],
    "two_body_models": ["ehd-pv", "kd2006", "current"],
    "two_body_stokes": {"st_range": [0.5, 30.0], "count": 16},
    # Figure 8 analogue: three-body e_w,12 and e_w,23 against St (linear St grid)
    "three_body_cases": ["hmu_cs_tk", "lmu_cs_tn"],
    "three_body_stokes": {"st_range": [0.5, 20.0], "count": 16},
    # grid refinement (half and twice the default radial cells): three-body St_c and in-range
    # outcomes of these cases (null: the three_body_cases), two-body e_w at these St and St_c;
    # false: none
    "grid_error": True,
    "grid_error_cases": None,
    "grid_error_points": 5,
    "grid_error_rtol": 5e-4,
    "grid_error_two_body_stokes": [3.0, 10.0],
    # the inverse question: every case traced at these alpha (Barus; 0 = isoviscous) and with
    # Roelands at the nominal alpha; false: not run
    "alpha_sweep": True,
    "alpha_sweep_per_GPa": [0.0, 5.0, 10.0, 15.0, 20.0, 30.0, 40.0],
    "alpha_sweep_n_grid": 8,
    "alpha_sweep_roelands": True,
}

_TWO_BODY_MODELS = ("ehd-pv", "kd2006", "current", "drg2002")


@dataclass(frozen=True)
class PiezoviscousStudySettings:
    """The validated ``piezoviscous:`` section (the keys of :data:`CONFIG_DEFAULTS`; St grids
    as :class:`~cradle.config.checks.Axis`, linear between ``min`` and ``max``)."""

    cases: tuple[str, ...]
    law: str
    st_range: tuple[float, float]
    n_grid: int
    rtol: float
    alpha_band: bool
    alpha_band_n_grid: int
    two_body_cases: tuple[str, ...]
    two_body_models: tuple[str, ...]
    two_body_stokes: Axis
    three_body_cases: tuple[str, ...]
    three_body_stokes: Axis
    grid_error: bool
    grid_error_cases: tuple[str, ...]
    grid_error_points: int
    grid_error_rtol: float
    grid_error_two_body_stokes: tuple[float, ...]
    alpha_sweep: bool
    alpha_sweep_per_GPa: tuple[float, ...]
    alpha_sweep_n_grid: int
    alpha_sweep_roelands: bool


def _alpha(key: str, value) -> float:
    v = number(key, value, at_most=200.0, unit="1/GPa")
    if v < 0:
        raise CradleInputError(key, f"must be a number in [0, 200] (1/GPa), got {value!r}")
    return v


def check_config(section, library=None) -> PiezoviscousStudySettings:
    """Validate the ``piezoviscous:`` config section; return it with defaults filled in.

    Raises :class:`CradleInputError` naming the key path, the value and what is allowed. With
    ``library``, case names are checked and every oil a case uses must give alpha (and, for the
    alpha band, its range).
    """
    p = "piezoviscous"
    mapping(p, section, CONFIG_DEFAULTS)
    cfg = {**CONFIG_DEFAULTS, **section}
    if cfg["law"] not in LAWS:
        raise CradleInputError(f"{p}.law", f"unknown viscosity law {cfg['law']!r}; allowed: {', '.join(LAWS)}")
    three = library.three_body_cases if library is not None else None
    two = library.two_body_cases if library is not None else None
    cases = names(f"{p}.cases", cfg["cases"], three, "three-body case")
    three_body_cases = names(f"{p}.three_body_cases", cfg["three_body_cases"], cases, "case of piezoviscous.cases")
    two_body_models = names(f"{p}.two_body_models", cfg["two_body_models"], _TWO_BODY_MODELS, "model")
    if "ehd-pv" not in two_body_models:
        raise CradleInputError(f"{p}.two_body_models", f"must include 'ehd-pv', got {list(two_body_models)!r}")
    grid_error_cases = cfg["grid_error_cases"]
    grid_error_cases = names(
        f"{p}.grid_error_cases",
        three_body_cases if grid_error_cases is None else grid_error_cases,
        cases,
        "case of piezoviscous.cases",
    )
    sweep = float_tuple(f"{p}.alpha_sweep_per_GPa", cfg["alpha_sweep_per_GPa"], _alpha)
    if len(set(sweep)) != len(sweep):
        raise CradleInputError(f"{p}.alpha_sweep_per_GPa", f"lists a value twice: {cfg['alpha_sweep_per_GPa']!r}")
    out = PiezoviscousStudySettings(
        cases=cases,
        law=cfg["law"],
        st_range=st_range(f"{p}.st_range", cfg["st_range"]),
        n_grid=integer(f"{p}.n_grid", cfg["n_grid"], 3, 10000),
        rtol=tolerance(f"{p}.rtol", cfg["rtol"]),
        alpha_band=boolean(f"{p}.alpha_band", cfg["alpha_band"]),
        alpha_band_n_grid=integer(f"{p}.alpha_band_n_grid", cfg["alpha_band_n_grid"], 3, 10000),
        two_body_cases=names(f"{p}.two_body_cases", cfg["two_body_cases"], two, "two-body case"),
        two_body_models=two_body_models,
        two_body_stokes=st_axis(f"{p}.two_body_stokes", cfg["two_body_stokes"], 2000),
        three_body_cases=three_body_cases,
        three_body_stokes=st_axis(f"{p}.three_body_stokes", cfg["three_body_stokes"], 2000),
        grid_error=boolean(f"{p}.grid_error", cfg["grid_error"]),
        grid_error_cases=grid_error_cases,
        grid_error_points=integer(f"{p}.grid_error_points", cfg["grid_error_points"], 2, 100),
        grid_error_rtol=tolerance(f"{p}.grid_error_rtol", cfg["grid_error_rtol"], 0.01),
        grid_error_two_body_stokes=float_tuple(f"{p}.grid_error_two_body_stokes", cfg["grid_error_two_body_stokes"]),
        alpha_sweep=boolean(f"{p}.alpha_sweep", cfg["alpha_sweep"]),
        alpha_sweep_per_GPa=tuple(sorted(sweep)),
        alpha_sweep_n_grid=integer(f"{p}.alpha_sweep_n_grid", cfg["alpha_sweep_n_grid"], 3, 10000),
        alpha_sweep_roelands=boolean(f"{p}.alpha_sweep_roelands", cfg["alpha_sweep_roelands"]),
    )
    if library is not None:
        for key in ("cases", "two_body_cases"):
            for i, name in enumerate(getattr(out, key)):
                oil = library.case(name).oil
                if oil.pressure_viscosity is None:
                    raise CradleInputError(
                        f"{p}.{key}[{i}]",
                        f"case {name!r}: oil {oil.name!r} has no "
                        "pressure_viscosity_coefficient_per_GPa (model ehd-pv needs it)",
                    )
                if out.alpha_band and oil.pressure_viscosity_range is None:
                    raise CradleInputError(
                        f"{p}.alpha_band",
                        f"case {name!r}: oil {oil.name!r} has no "
                        "pressure_viscosity_coefficient_range_per_GPa (set alpha_band: false)",
                    )
    return out


__all__ = ["CONFIG_DEFAULTS", "TABLE2_CASES", "PiezoviscousStudySettings", "check_config"]

"""Validation of the ``piezoviscous:`` section (model ehd-pv on the Table 2 cases; defaults filled in,
errors name the key)."""

from __future__ import annotations

import math

from cradle.errors import CradleInputError
from cradle.physics.inputs import integer
from cradle.physics.parameters import positive_number
from cradle.physics.piezoviscosity import LAWS

TABLE2_CASES = ["hmu_cs_tk", "hmu_cs_tn", "hmu_ss_tk", "hmu_ss_tn", "lmu_cs_tk", "lmu_cs_tn", "lmu_ss_tk", "lmu_ss_tn"]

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
    "two_body_stokes": {"min": 0.5, "max": 30.0, "count": 16},
    # Figure 8 analogue: three-body e_w,12 and e_w,23 against St (linear St grid)
    "three_body_cases": ["hmu_cs_tk", "lmu_cs_tn"],
    "three_body_stokes": {"min": 0.5, "max": 20.0, "count": 16},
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


def _names(key, v, available, what):
    if isinstance(v, str):
        v = [v]
    if not (isinstance(v, list) and v):
        raise CradleInputError(key, f"must be a non-empty list of {what}, got {v!r}")
    for i, name in enumerate(v):
        if available is not None and name not in available:
            raise CradleInputError(f"{key}[{i}]", f"unknown {what} {name!r}; available: {', '.join(available)}")
    if len(set(v)) != len(v):
        raise CradleInputError(key, f"lists a name twice: {v!r}")
    return list(v)


def _stokes_grid(key, spec):
    if not isinstance(spec, dict) or set(spec) - {"min", "max", "count"} or not {"min", "max", "count"} <= set(spec):
        raise CradleInputError(key, f"must be {{min, max, count}}, got {spec!r}")
    lo, hi = positive_number(f"{key}.min", spec["min"]), positive_number(f"{key}.max", spec["max"])
    if not hi > lo:
        raise CradleInputError(key, f"max must exceed min, got {spec!r}")
    return {"min": lo, "max": hi, "count": integer(f"{key}.count", spec["count"], 2, 2000)}


def check_config(section, library=None) -> dict:
    """Validate the ``piezoviscous:`` config section; return it with defaults filled in.

    Raises :class:`CradleInputError` naming the key path, the value and what is allowed. With
    ``library``, case names are checked and every oil a case uses must give alpha (and, for the
    alpha band, its range).
    """
    p = "piezoviscous"
    if not isinstance(section, dict):
        raise CradleInputError(p, f"must be a mapping, got {section!r}")
    for k in section:
        if k not in CONFIG_DEFAULTS:
            raise CradleInputError(f"{p}.{k}", f"unknown key; allowed: {', '.join(sorted(CONFIG_DEFAULTS))}")
    cfg = {**CONFIG_DEFAULTS, **section}
    if cfg["law"] not in LAWS:
        raise CradleInputError(f"{p}.law", f"unknown viscosity law {cfg['law']!r}; allowed: {', '.join(LAWS)}")
    sr = cfg["st_range"]
    if not (isinstance(sr, (list, tuple)) and len(sr) == 2):
        raise CradleInputError(f"{p}.st_range", f"must be [st_min, st_max], got {sr!r}")
    lo, hi = positive_number(f"{p}.st_range[0]", sr[0]), positive_number(f"{p}.st_range[1]", sr[1])
    if not hi > lo:
        raise CradleInputError(f"{p}.st_range", f"st_max must exceed st_min, got {sr!r}")
    cfg["st_range"] = [lo, hi]
    cfg["n_grid"] = integer(f"{p}.n_grid", cfg["n_grid"], 3, 10000)
    cfg["alpha_band_n_grid"] = integer(f"{p}.alpha_band_n_grid", cfg["alpha_band_n_grid"], 3, 10000)
    cfg["rtol"] = positive_number(f"{p}.rtol", cfg["rtol"])
    if not cfg["rtol"] < 0.1:
        raise CradleInputError(f"{p}.rtol", f"must lie in (0, 0.1), got {cfg['rtol']!r}")
    if not isinstance(cfg["alpha_band"], bool):
        raise CradleInputError(f"{p}.alpha_band", f"must be true or false, got {cfg['alpha_band']!r}")
    three = library.three_body_cases if library is not None else None
    two = library.two_body_cases if library is not None else None
    cfg["cases"] = _names(f"{p}.cases", cfg["cases"], three, "three-body case")
    cfg["three_body_cases"] = _names(
        f"{p}.three_body_cases", cfg["three_body_cases"], cfg["cases"], "case of piezoviscous.cases"
    )
    cfg["two_body_cases"] = _names(f"{p}.two_body_cases", cfg["two_body_cases"], two, "two-body case")
    cfg["two_body_models"] = _names(f"{p}.two_body_models", cfg["two_body_models"], _TWO_BODY_MODELS, "model")
    if "ehd-pv" not in cfg["two_body_models"]:
        raise CradleInputError(f"{p}.two_body_models", f"must include 'ehd-pv', got {cfg['two_body_models']!r}")
    if not isinstance(cfg["grid_error"], bool):
        raise CradleInputError(f"{p}.grid_error", f"must be true or false, got {cfg['grid_error']!r}")
    if cfg["grid_error_cases"] is None:
        cfg["grid_error_cases"] = list(cfg["three_body_cases"])
    cfg["grid_error_cases"] = _names(
        f"{p}.grid_error_cases", cfg["grid_error_cases"], cfg["cases"], "case of piezoviscous.cases"
    )
    cfg["grid_error_points"] = integer(f"{p}.grid_error_points", cfg["grid_error_points"], 2, 100)
    cfg["grid_error_rtol"] = positive_number(f"{p}.grid_error_rtol", cfg["grid_error_rtol"])
    if not cfg["grid_error_rtol"] < 0.01:
        raise CradleInputError(f"{p}.grid_error_rtol", f"must lie in (0, 0.01), got {cfg['grid_error_rtol']!r}")
    gs = cfg["grid_error_two_body_stokes"]
    if not (isinstance(gs, (list, tuple)) and gs):
        raise CradleInputError(f"{p}.grid_error_two_body_stokes", f"must be a non-empty list of St, got {gs!r}")
    cfg["grid_error_two_body_stokes"] = [
        positive_number(f"{p}.grid_error_two_body_stokes[{i}]", x) for i, x in enumerate(gs)
    ]
    for key in ("alpha_sweep", "alpha_sweep_roelands"):
        if not isinstance(cfg[key], bool):
            raise CradleInputError(f"{p}.{key}", f"must be true or false, got {cfg[key]!r}")
    sw = cfg["alpha_sweep_per_GPa"]
    if not (isinstance(sw, (list, tuple)) and sw):
        raise CradleInputError(f"{p}.alpha_sweep_per_GPa", f"must be a non-empty list of alpha (1/GPa), got {sw!r}")
    vals = []
    for i, a in enumerate(sw):
        if isinstance(a, bool) or not isinstance(a, (int, float)) or not (math.isfinite(a) and 0 <= a <= 200):
            raise CradleInputError(f"{p}.alpha_sweep_per_GPa[{i}]", f"must be a number in [0, 200] /GPa, got {a!r}")
        vals.append(float(a))
    if len(set(vals)) != len(vals):
        raise CradleInputError(f"{p}.alpha_sweep_per_GPa", f"lists a value twice: {sw!r}")
    cfg["alpha_sweep_per_GPa"] = sorted(vals)
    cfg["alpha_sweep_n_grid"] = integer(f"{p}.alpha_sweep_n_grid", cfg["alpha_sweep_n_grid"], 3, 10000)
    cfg["two_body_stokes"] = _stokes_grid(f"{p}.two_body_stokes", cfg["two_body_stokes"])
    cfg["three_body_stokes"] = _stokes_grid(f"{p}.three_body_stokes", cfg["three_body_stokes"])
    if library is not None:
        for key in ("cases", "two_body_cases"):
            for i, name in enumerate(cfg[key]):
                oil = library.case(name).oil
                if oil.pressure_viscosity is None:
                    raise CradleInputError(
                        f"{p}.{key}[{i}]",
                        f"case {name!r}: oil {oil.name!r} has no "
                        "pressure_viscosity_coefficient_per_GPa (model ehd-pv needs it)",
                    )
                if cfg["alpha_band"] and oil.pressure_viscosity_range is None:
                    raise CradleInputError(
                        f"{p}.alpha_band",
                        f"case {name!r}: oil {oil.name!r} has no "
                        "pressure_viscosity_coefficient_range_per_GPa (set alpha_band: false)",
                    )
    return cfg

"""Validation of the ``work_precision:`` section into work-precision study specs."""

from __future__ import annotations

from dataclasses import fields

from cradle.analysis.workprecision import WorkPrecisionSpec
from cradle.config.checks import boolean, integer, known_keys, refuse_renamed, size_guard
from cradle.errors import CradleInputError
from cradle.physics.inputs import DEFAULT_MAX_LANES
from cradle.physics.models import get_model

#: Config keys that differ from the :class:`WorkPrecisionSpec` field they set (units as suffix).
CONFIG_NAMES = {"p_gt": "p_gt_Pa"}
#: Every key an entry may hold.
ENTRY_KEYS = ("default",) + tuple(CONFIG_NAMES.get(f.name, f.name) for f in fields(WorkPrecisionSpec))


def studies_from_config(cfg, library, max_lanes: int = DEFAULT_MAX_LANES) -> dict[str, tuple[WorkPrecisionSpec, bool]]:
    """Validate the ``work_precision:`` mapping of config/config.yaml.

    Each entry: the :class:`WorkPrecisionSpec` fields plus ``default`` (bool: a default
    workflow target). Returns name -> (spec, default). Errors name the key path; ``repeats``
    is an integer and the collisions a study runs (problems x methods x rtols x repeats)
    fit the budget ``max_lanes``.
    """
    if not isinstance(cfg, dict) or not cfg:
        raise CradleInputError("work_precision", "must be a mapping of study name -> settings")
    out = {}
    for name, entry in cfg.items():
        where = f"work_precision.{name}"
        if not isinstance(entry, dict):
            raise CradleInputError(where, f"must be a mapping, got {entry!r}")
        refuse_renamed(entry, {old: new for old, new in CONFIG_NAMES.items()}, where)
        known_keys(entry, ENTRY_KEYS, where)
        entry = dict(entry)
        default = boolean(f"{where}.default", entry.pop("default", False))
        for field_name, key in CONFIG_NAMES.items():
            if key in entry:
                entry[field_name] = entry.pop(key)
        for key, value in entry.items():
            field = WorkPrecisionSpec.__dataclass_fields__.get(key)
            if field is not None and isinstance(field.default, tuple) and not isinstance(value, list):
                raise CradleInputError(f"{where}.{CONFIG_NAMES.get(key, key)}", f"must be a list, got {value!r}")
        for key in ("repeats", "timing_min_runs"):
            if key in entry:
                integer(f"{where}.{key}", entry[key], minimum=1)
        try:
            spec = WorkPrecisionSpec.from_config(entry)
        except CradleInputError as exc:
            key = CONFIG_NAMES.get(str(exc.key), exc.key)
            raise CradleInputError(f"{where}.{key}", str(exc)[len(str(exc.key)) + 2 :]) from None
        except (TypeError, ValueError) as exc:  # a value of the wrong type for its field
            raise CradleInputError(where, f"bad settings: {exc}") from None
        try:
            get_model(spec.model)
        except CradleInputError as exc:
            raise CradleInputError(f"{where}.model", str(exc).split(": ", 1)[-1]) from None
        for c in spec.cases:
            if not isinstance(c, str) or c not in library.cases or library.cases[c].kind != "three_body":
                raise CradleInputError(
                    f"{where}.cases",
                    f"unknown three-body case {c!r}; available: "
                    f"{', '.join(n for n, k in library.cases.items() if k.kind == 'three_body')}",
                )
        for c in spec.three_body_cases:
            if not isinstance(c, str) or c not in library.cases or library.cases[c].kind != "three_body":
                raise CradleInputError(f"{where}.three_body_cases", f"unknown three-body case {c!r}")
        problems = 2 * len(spec.cases) * len(spec.stokes_factors) + len(spec.three_body_cases) * len(
            spec.three_body_stokes
        )
        n_methods = len(spec.methods) + len(spec.optional_methods)  # the optional ones count where installed
        size_guard(
            f"{where}.repeats",
            problems * n_methods * len(spec.rtols) * int(spec.repeats),
            max_lanes,
            f"{problems} problems x {n_methods} methods x {len(spec.rtols)} rtols x "
            f"{spec.repeats} repeats, each a timed collision",
        )
        out[name] = (spec, default)
    return out

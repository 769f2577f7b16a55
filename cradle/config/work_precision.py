"""Validation of the ``work_precision:`` section into work-precision study specs."""

from __future__ import annotations

from cradle.analysis.workprecision import WorkPrecisionSpec
from cradle.errors import CradleInputError
from cradle.physics.inputs import DEFAULT_MAX_LANES, integer, size_guard
from cradle.physics.models import get_model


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
        entry = dict(entry)
        default = entry.pop("default", False)
        if not isinstance(default, bool):
            raise CradleInputError(f"{where}.default", f"must be true or false, got {default!r}")
        for key, value in entry.items():
            field = WorkPrecisionSpec.__dataclass_fields__.get(key)
            if field is not None and isinstance(field.default, tuple) and not isinstance(value, list):
                raise CradleInputError(f"{where}.{key}", f"must be a list, got {value!r}")
        if "repeats" in entry:
            integer(f"{where}.repeats", entry["repeats"], minimum=1)
        try:
            spec = WorkPrecisionSpec.from_config(entry)
        except CradleInputError as exc:
            raise CradleInputError(f"{where}.{exc.key}", str(exc)[len(str(exc.key)) + 2 :]) from None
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

"""The one input model: bounds, types, names and sizes that every door checks alike.

The workflow config, the data files, the ``cradle`` command line and the Python API
(:func:`cradle.collide` and the functions behind it) all validate their input with the
functions here, so the same value gets the same answer or the same refusal whichever way
it comes in. Every refusal is a :class:`~cradle.errors.CradleInputError` naming the key
(config path, command-line option or argument name), the value and what is allowed.

Types
    Numbers are real: ``int``, ``float`` and NumPy integer or floating scalars and arrays.
    Refused: ``bool`` (``True`` is not 1 m/s), complex numbers, masked arrays (a mask is
    information the solvers would drop), datetimes and timedeltas, text and objects.
Bounds
    Impact speeds lie in (0, :data:`VELOCITY_MAX`] m/s and their Stokes number must be
    representable (finite, positive, not subnormal); glass-transition pressures lie in
    (p_atm, :data:`P_GT_MAX`] Pa.
Names
    A name (study, case, figure, ...) becomes a file name and a workflow target: it matches
    :data:`NAME_PATTERN` as a whole. Text (labels, descriptions) holds no control
    characters (a NUL would truncate it in a dataset), descriptions may hold line breaks.
Sizes
    Every section that allocates (study lanes, uncertainty samples x inputs, calibration
    grids, work-precision repeats) is measured against the same budget
    (``limits.max_lanes``, default :data:`DEFAULT_MAX_LANES`) before anything is built.
"""

from __future__ import annotations

import datetime
import math
import numbers
import re
import unicodedata
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from cradle.errors import CradleInputError
from cradle.physics.constants import P_ATM

#: Upper bounds of speeds and pressures: beyond them a value is a typo, not an experiment.
VELOCITY_MAX = 1e3  # m/s
P_GT_MAX = 1e11  # Pa
#: The default budget of points a section may allocate (``limits.max_lanes`` overrides it).
DEFAULT_MAX_LANES = 20_000_000
#: Names that become file names and workflow targets (matched as a whole: no trailing newline).
NAME_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.\-]*")
#: A number written as text (PyYAML reads ``5.5e8``, without a sign in the exponent, as text).
NUMERIC_TEXT = re.compile(r"\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*")
#: Text characters allowed in a description beside printable ones.
_MULTILINE = frozenset("\n\t")


# --------------------------------------------------------------------------- types


def _kind_refusal(value: Any) -> str | None:
    """Why ``value`` (a scalar) is not a real number, or None if it is one."""
    if isinstance(value, (bool, np.bool_)):
        return "a boolean is not a number"
    if isinstance(value, (datetime.timedelta, datetime.datetime, datetime.date, np.timedelta64, np.datetime64)):
        return "a time or duration is not a number in SI units; give the value in the unit asked"
    if isinstance(value, (complex, np.complexfloating)):
        return "a complex number is not a real number"
    if isinstance(value, (str, bytes)):
        return "text is not a number"
    if not isinstance(value, (numbers.Real, np.integer, np.floating)):
        return f"a {type(value).__name__} is not a number"
    return None


def real_number(key: str, value: Any, unit: str = "") -> float:
    """``value`` as a finite float: a real number (``int``, ``float``, NumPy real scalar)."""
    if isinstance(value, np.ndarray) and value.ndim == 0 and not isinstance(value, np.ma.MaskedArray):
        value = value[()]
    why = _kind_refusal(value)
    if why is not None:
        raise CradleInputError(key, f"must be a real number{_in(unit)}, got {value!r} ({why})")
    v = float(value)
    if not math.isfinite(v):
        raise CradleInputError(key, f"must be finite{_in(unit)}, got {value!r}")
    return v


def real_array(key: str, value: Any, unit: str = "", allow_empty: bool = False) -> np.ndarray:
    """``value`` (a scalar or a 1-D sequence or array of real numbers) as a 1-D float array, finite."""
    if isinstance(value, np.ma.MaskedArray):
        raise CradleInputError(
            key,
            "a masked array is refused (its mask would be dropped); pass the values to compute, e.g. arr.compressed()",
        )
    if isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            if isinstance(item, (list, tuple, np.ndarray)):
                raise CradleInputError(key, f"must be a scalar or 1-D, got a nested sequence at item {i}")
            why = _kind_refusal(item)
            if why is not None:
                raise CradleInputError(key, f"must be real numbers{_in(unit)}; item {i} is {item!r} ({why})")
    elif not isinstance(value, np.ndarray):
        return np.array([real_number(key, value, unit)])
    arr = np.asarray(value)
    if arr.dtype.kind not in "iuf":
        what = {
            "b": "booleans",
            "c": "complex numbers",
            "m": "durations",
            "M": "dates",
            "U": "text",
            "S": "bytes",
            "O": "objects",
        }.get(arr.dtype.kind, str(arr.dtype))
        raise CradleInputError(key, f"must be real numbers{_in(unit)}, got an array of {what} ({arr.dtype})")
    arr = np.atleast_1d(arr.astype(float))
    if arr.ndim != 1:
        raise CradleInputError(key, f"must be a scalar or 1-D, got shape {arr.shape}")
    if arr.size == 0 and not allow_empty:
        raise CradleInputError(key, "must hold at least one value, got none")
    bad = ~np.isfinite(arr)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise CradleInputError(key, f"must be finite{_in(unit)}; item {i} is {arr[i]!r}")
    return arr


def integer(key: str, value: Any, minimum: int | None = None, maximum: int | None = None) -> int:
    """``value`` as an int (Python or NumPy integer, not a bool, not 2.0) within [minimum, maximum]."""
    allowed = (
        ""
        if minimum is None and maximum is None
        else f" >= {minimum}"
        if maximum is None
        else f" <= {maximum:,}"
        if minimum is None
        else f" in [{minimum}, {maximum:,}]"
    )
    # (NumPy's timedelta64 is an integer type: a duration is refused all the same)
    if isinstance(value, (bool, np.bool_, np.timedelta64)) or not isinstance(value, (int, np.integer)):
        raise CradleInputError(key, f"must be an integer{allowed}, got {value!r}")
    v = int(value)
    if (minimum is not None and v < minimum) or (maximum is not None and v > maximum):
        raise CradleInputError(key, f"must be an integer{allowed}, got {value!r}")
    return v


def number(
    key: str,
    value: Any,
    above: float | None = None,
    at_most: float | None = None,
    above_text: str | None = None,
    unit: str = "",
) -> float:
    """A finite real number from a config (a number written as text, as PyYAML reads ``5.5e8``,
    is a number), optionally in (above, at_most]; ``above_text`` says what ``above`` is."""
    if isinstance(value, str) and NUMERIC_TEXT.fullmatch(value):
        value = float(value)
    why = _kind_refusal(value)
    if why is not None:
        raise CradleInputError(key, f"must be a number, got {value!r} ({why})")
    v = float(value)
    if not math.isfinite(v):
        raise CradleInputError(key, f"must be finite, got {value!r}")
    if (above is not None and not v > above) or (at_most is not None and not v <= at_most):
        lo = above_text or (f"{above:g}" if above is not None else "")
        rule = (
            f"must exceed {lo} and not exceed {at_most:g}"
            if above is not None and at_most is not None
            else f"must exceed {lo}"
            if above is not None
            else f"must not exceed {at_most:g}"
        )
        raise CradleInputError(key, f"{rule}{_in(unit)}, got {value!r}")
    return v


def known_keys(d: Mapping[str, Any], allowed: Iterable[str], path: str, required: Iterable[str] = ()) -> None:
    """Refuse a key of ``d`` not in ``allowed`` (a misspelling is not ignored) and a missing required one."""
    allowed = tuple(allowed)
    unknown = sorted(str(k) for k in set(d) - set(allowed))
    if unknown:
        raise CradleInputError(
            f"{path}.{unknown[0]}",
            f"unknown key{'s ' + ', '.join(map(repr, unknown)) if len(unknown) > 1 else ''}; "
            f"allowed keys are {', '.join(allowed)}",
        )
    for k in required:
        if k not in d:
            raise CradleInputError(f"{path}.{k}", "is required but missing")


def boolean(key: str, value: Any) -> bool:
    """``value`` as a bool: ``True`` or ``False`` (text such as "no" and numbers are refused)."""
    if not isinstance(value, (bool, np.bool_)):
        raise CradleInputError(key, f"must be true or false, got {value!r}")
    return bool(value)


# --------------------------------------------------------------------------- bounds


def speeds(key: str, value: Any) -> np.ndarray:
    """Impact speeds (m/s) as a 1-D float array, each in (0, VELOCITY_MAX]."""
    v = real_array(key, value, "m/s")
    bad = ~((v > 0) & (v <= VELOCITY_MAX))
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise CradleInputError(
            key,
            f"impact speeds must lie in (0, {VELOCITY_MAX:g}] m/s; "
            f"{'item ' + str(i) + ' is ' if v.size > 1 else 'got '}{float(v[i])!r} m/s",
        )
    return v


def representable_stokes(key: str, v: np.ndarray, stokes_velocity: float, what: str) -> None:
    """Refuse speeds whose Stokes number ``v / stokes_velocity`` is not representable: zero,
    subnormal (an underflow: every digit of precision lost) or infinite."""
    lo, hi = float(np.min(v)), float(np.max(v))
    span = f"{lo:g}" if lo == hi else f"{lo:g}-{hi:g}"
    with np.errstate(all="raise"):
        try:
            st = np.asarray(v, dtype=float) / stokes_velocity
        except FloatingPointError as exc:
            raise CradleInputError(
                key,
                f"{what}: the Stokes number of speed {span} m/s is not representable "
                f"({exc}; St = v / {stokes_velocity:g} m/s)",
            ) from None
    if not np.all(np.isfinite(st) & (st >= np.finfo(float).tiny)):
        raise CradleInputError(
            key, f"{what}: speed {span} m/s gives Stokes numbers {np.min(st):g}-{np.max(st):g}, not finite and positive"
        )


def p_gt_value(key: str, value: Any) -> float:
    """A glass-transition pressure (absolute, Pa) in (p_atm, P_GT_MAX]."""
    v = real_number(key, value, "Pa")
    if not P_ATM < v <= P_GT_MAX:
        raise CradleInputError(
            key, f"must exceed atmospheric pressure {P_ATM} Pa and not exceed {P_GT_MAX:g} Pa, got {value!r} Pa"
        )
    return v


def p_gt_values(key: str, value: Any, n: int | None = None) -> float | np.ndarray:
    """A pressure or one per lane: a scalar stays a float, an array is checked element-wise and,
    when ``n`` is given, must hold 1 or ``n`` values."""
    if np.ndim(value) == 0 and not isinstance(value, np.ma.MaskedArray):
        return p_gt_value(key, value)
    arr = real_array(key, value, "Pa")
    if n is not None and arr.size not in (1, n):
        raise CradleInputError(key, f"holds {arr.size} values; give one pressure or one per speed ({n})")
    bad = ~((arr > P_ATM) & (arr <= P_GT_MAX))
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise CradleInputError(
            key,
            f"must exceed atmospheric pressure {P_ATM} Pa and not exceed {P_GT_MAX:g} Pa; "
            f"item {i} is {float(arr[i])!r} Pa",
        )
    return arr


# --------------------------------------------------------------------------- names and text


def name(key: str, value: Any, what: str = "name") -> str:
    """A name that becomes a file name and a target: NAME_PATTERN as a whole."""
    if not isinstance(value, str):
        raise CradleInputError(key, f"a {what} must be text, got {type(value).__name__} {value!r}")
    if not NAME_PATTERN.fullmatch(value):
        raise CradleInputError(
            key,
            f"{what} {value!r} may hold letters, digits, '_', '.', '-' only, "
            "starting with a letter or digit (it names files)",
        )
    return value


def text(key: str, value: Any, multiline: bool = False) -> str:
    """Text without control characters (line breaks and tabs too, unless ``multiline``)."""
    if not isinstance(value, str):
        raise CradleInputError(key, f"must be text, got {type(value).__name__} {value!r}")
    for i, ch in enumerate(value):
        if unicodedata.category(ch) in ("Cc", "Cs") and not (multiline and ch in _MULTILINE):
            raise CradleInputError(
                key,
                f"holds the control character {ch!r} at position {i} "
                f"(text is stored as written; remove it), got {value!r}",
            )
    return value


# --------------------------------------------------------------------------- sizes


def size_guard(key: str, n: int, max_points: int, what: str) -> None:
    """Refuse a section that would allocate more than ``max_points`` points (``what`` says how
    ``n`` was counted), before it is built."""
    if n > max_points:
        raise CradleInputError(
            key, f"asks for {n:,} points ({what}); at most {max_points:,} fit the budget (limits.max_lanes)"
        )


def _in(unit: str) -> str:
    return f" ({unit})" if unit else ""

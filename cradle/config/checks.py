"""The checks every config section is validated with.

One place for what a key may hold: numbers, integers, booleans, names, mappings of known
keys, grids, Stokes-number windows and former spellings. Each check returns the value in
its validated form or raises :class:`~cradle.errors.CradleInputError` naming the key path,
the value and what is allowed.

Conventions every section follows (docs/configuration.md):

* a dimensional key carries its unit as a suffix: ``p_gt_Pa``, ``x0_23_um``, ``x_f23_um``,
  ``velocity_m_s``, ``alpha_per_GPa``; a dimensionless key has none (``n_grid``, ``rtol``);
* a window of Stokes numbers is ``st_range: [lower, upper]``; a grid over one adds its
  number of points beside it (``{st_range: [...], count: n}``); a single upper bound of a
  figure's axis (``st_max_threebody``) is a number, not a window;
* a key whose spelling changed is refused with the new spelling (:func:`refuse_renamed`).
"""

from __future__ import annotations

import math
import types
import typing
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass, fields, is_dataclass
from typing import Any, TypeVar

import numpy as np

from cradle.errors import CradleInputError
from cradle.physics.inputs import boolean, integer, known_keys, name, number, size_guard, text
from cradle.physics.parameters import finite_number, positive_number

__all__ = [
    "Axis",
    "StWindow",
    "axis",
    "boolean",
    "finite_number",
    "float_tuple",
    "from_plain",
    "grid",
    "grid_size",
    "integer",
    "known_keys",
    "mapping",
    "name",
    "names",
    "number",
    "plain",
    "positive_number",
    "refuse_renamed",
    "size_guard",
    "sub_mapping",
    "st_axis",
    "st_range",
    "st_window",
    "text",
    "tolerance",
]

#: Stokes numbers a window may reach: beyond them a value is a typo, not an experiment.
ST_LIMITS = (1e-9, 1e8)
#: The shape every Stokes window takes (quoted in the refusal of a former one).
ST_RANGE_SHAPE = "st_range: [lower, upper]"
SPACINGS = ("log", "linear")


def mapping(key: str, value: Any, allowed: Iterable[str], required: Iterable[str] = ()) -> Mapping[str, Any]:
    """``value`` as a mapping whose keys are all in ``allowed`` (and hold ``required``)."""
    allowed = tuple(allowed)
    if not isinstance(value, Mapping):
        raise CradleInputError(key, f"must be a mapping with keys {', '.join(allowed)}, got {value!r}")
    known_keys(value, allowed, key, required)
    return value


def sub_mapping(d: Mapping[str, Any], key: str, allowed: Iterable[str], path: str) -> dict[str, Any]:
    """``d[key]`` as a mapping of ``allowed`` keys (absent or null: empty)."""
    return dict(mapping(f"{path}.{key}", d.get(key) or {}, allowed))


def refuse_renamed(d: Mapping[str, Any], renamed: Mapping[str, str], path: str) -> None:
    """Refuse a key of ``d`` spelled the former way: the message names the key, its new
    spelling and the section (``renamed`` maps former to new spellings)."""
    for old, new in renamed.items():
        if old in d:
            section = path.split(".", 1)[0]
            raise CradleInputError(
                f"{path}.{old}",
                f"is now spelled {new!r} in the {section}: section (dimensional keys carry their unit "
                f"as a suffix, a Stokes window is {ST_RANGE_SHAPE}); rename {old!r} to {new!r}",
            )


def names(
    key: str, value: Any, available: Iterable[str] | None = None, what: str = "name", one: bool = True
) -> tuple[str, ...]:
    """A non-empty list of distinct names (one name alone where ``one``), each in ``available``."""
    if one and isinstance(value, str):
        value = [value]
    if not isinstance(value, (list, tuple)) or not value:
        raise CradleInputError(key, f"must be a non-empty list of {what}s, got {value!r}")
    pool = None if available is None else tuple(available)
    out: list[str] = []
    for i, v in enumerate(value):
        if not isinstance(v, str):
            raise CradleInputError(f"{key}[{i}]", f"must be a {what}, got {v!r}")
        if pool is not None and v not in pool:
            raise CradleInputError(f"{key}[{i}]", f"unknown {what} {v!r}; available: {', '.join(pool)}")
        if v in out:
            raise CradleInputError(f"{key}[{i}]", f"{v!r} is listed twice")
        out.append(v)
    return tuple(out)


def tolerance(key: str, value: Any, upper: float = 0.1) -> float:
    """A relative tolerance: a number in (0, ``upper``)."""
    v = positive_number(key, value)
    if not v < upper:
        raise CradleInputError(key, f"must lie in (0, {upper:g}), got {value!r}")
    return v


# --------------------------------------------------------------------------- Stokes windows


def st_range(key: str, value: Any, lower: float = ST_LIMITS[0], upper: float = ST_LIMITS[1]) -> tuple[float, float]:
    """A Stokes window ``[lower, upper]``: two numbers, positive, the second above the first."""
    if isinstance(value, Mapping):
        raise CradleInputError(key, f"must be a list [lower, upper] ({ST_RANGE_SHAPE}), got {value!r}")
    if not (isinstance(value, (list, tuple)) and len(value) == 2):
        raise CradleInputError(key, f"must be [lower, upper] ({ST_RANGE_SHAPE}), got {value!r}")
    lo = number(f"{key}[0]", value[0], above=0.0, above_text="0")
    hi = number(f"{key}[1]", value[1], above=0.0, above_text="0")
    if not hi > lo:
        raise CradleInputError(key, f"upper must exceed lower (empty or reversed window), got {value!r}")
    if not (lo >= lower and hi <= upper):
        raise CradleInputError(key, f"must lie within [{lower:g}, {upper:g}], got {value!r}")
    return (lo, hi)


def _refuse_min_max_window(key: str, d: Mapping[str, Any]) -> None:
    for old in ("st_min", "st_max", "min", "max"):
        if old in d:
            raise CradleInputError(
                f"{key}.{old}",
                f"a Stokes window is now {ST_RANGE_SHAPE} (was {{min, max}} / {{st_min, st_max}}); "
                f"write st_range: [{d.get('st_min', d.get('min', 'lower'))}, "
                f"{d.get('st_max', d.get('max', 'upper'))}]",
            )


@dataclass(frozen=True)
class StWindow:
    """A Stokes window searched on a log grid of ``n_grid`` points, changes located to ``rtol``."""

    st_range: tuple[float, float]
    n_grid: int
    rtol: float


def st_window(key: str, value: Any, max_grid: int = 100_000, max_rtol: float = 0.1) -> StWindow:
    """``{st_range: [lower, upper], n_grid, rtol}``."""
    if isinstance(value, Mapping):
        _refuse_min_max_window(key, value)
    d = mapping(key, value, ("st_range", "n_grid", "rtol"), ("st_range", "n_grid", "rtol"))
    return StWindow(
        st_range=st_range(f"{key}.st_range", d["st_range"]),
        n_grid=integer(f"{key}.n_grid", d["n_grid"], 2, max_grid),
        rtol=tolerance(f"{key}.rtol", d["rtol"], max_rtol),
    )


# --------------------------------------------------------------------------- grids


@dataclass(frozen=True)
class Axis:
    """``count`` points from ``min`` to ``max`` (the unit is the key's suffix)."""

    min: float
    max: float
    count: int

    def log_values(self) -> np.ndarray:
        return np.geomspace(self.min, self.max, self.count)


def axis(
    key: str,
    value: Any,
    lower: float = 0.0,
    upper: float = math.inf,
    lower_text: str = "0",
    max_count: int = 4000,
) -> Axis:
    """``{min, max, count}`` with ``lower < min < max <= upper`` and ``2 <= count <= max_count``."""
    d = mapping(key, value, ("min", "max", "count"), ("min", "max", "count"))
    lo = number(f"{key}.min", d["min"], above=lower, at_most=upper, above_text=lower_text)
    hi = number(f"{key}.max", d["max"], above=lower, at_most=upper, above_text=lower_text)
    if not hi > lo:
        raise CradleInputError(f"{key}.max", f"must exceed min = {lo:g} (empty or reversed range), got {hi:g}")
    return Axis(lo, hi, integer(f"{key}.count", d["count"], 2, max_count))


def st_axis(key: str, value: Any, max_count: int = 4000) -> Axis:
    """A grid of Stokes numbers: ``{st_range: [lower, upper], count}``."""
    if isinstance(value, Mapping):
        _refuse_min_max_window(key, value)
    d = mapping(key, value, ("st_range", "count"), ("st_range", "count"))
    lo, hi = st_range(f"{key}.st_range", d["st_range"])
    return Axis(lo, hi, integer(f"{key}.count", d["count"], 2, max_count))


def _increasing(key: str, values: np.ndarray, unit: str) -> None:
    if values.size > 1 and not np.all(np.diff(values) > 0):
        i = int(np.flatnonzero(np.diff(values) <= 0)[0])
        raise CradleInputError(
            key,
            f"values must be strictly increasing; item {i + 1} ({values[i + 1]:g} {unit}) "
            f"does not exceed item {i} ({values[i]:g} {unit})",
        )


def grid_size(spec: Any) -> int:
    """How many points a grid spec asks for, read before the grid is built (0 if malformed)."""
    if isinstance(spec, (list, tuple)):
        return len(spec)
    if isinstance(spec, Mapping):
        if isinstance(spec.get("values"), (list, tuple)):
            return len(spec["values"])
        n = spec.get("count")
        return n if isinstance(n, int) and not isinstance(n, bool) and n > 0 else 0
    return 1


def grid(
    key: str,
    spec: Any,
    unit: str,
    lower: float,
    lower_text: str,
    allow_list: bool = True,
    upper: float = math.inf,
    max_points: int | None = None,
) -> np.ndarray:
    """A 1-D grid from ``{min, max, count, spacing}``, ``{values: [...]}`` or a plain list.

    Every value must exceed ``lower`` (``lower_text`` says what that is) and not exceed
    ``upper``; a grid of more than ``max_points`` points is refused before it is built.
    """
    if max_points is not None and grid_size(spec) > max_points:
        raise CradleInputError(
            key, f"asks for {grid_size(spec):,} points; at most {max_points:,} fit the lane budget (limits.max_lanes)"
        )
    vkey = f"{key}.values"
    if isinstance(spec, (list, tuple)):
        if not allow_list:
            raise CradleInputError(key, "must be a mapping {min, max, count, spacing} or {values: [...]}")
        spec, vkey = {"values": list(spec)}, key
    elif isinstance(spec, (int, float, str)) and not isinstance(spec, bool):
        spec, vkey = {"values": [spec]}, key
    if not isinstance(spec, Mapping):
        raise CradleInputError(key, f"must be a list or a mapping {{min, max, count, spacing}}, got {spec!r}")
    if "values" in spec:
        known_keys(spec, ("values",), key)
        vals = spec["values"]
        if not isinstance(vals, (list, tuple)) or len(vals) == 0:
            raise CradleInputError(vkey, f"must be a non-empty list, got {vals!r}")
        arr = np.array([number(f"{vkey}[{i}]", v) for i, v in enumerate(vals)])
        for i, v in enumerate(arr):
            if not v > lower:
                raise CradleInputError(f"{vkey}[{i}]", f"must exceed {lower_text}, got {v:g} {unit}")
            if not v <= upper:
                raise CradleInputError(f"{vkey}[{i}]", f"must not exceed {upper:g} {unit}, got {v:g} {unit}")
        _increasing(vkey, arr, unit)
        return arr
    known_keys(spec, ("min", "max", "count", "spacing"), key)
    for k in ("min", "max", "count"):
        if k not in spec:
            raise CradleInputError(f"{key}.{k}", "is required (or give values: [...])")
    lo = number(f"{key}.min", spec["min"])
    hi = number(f"{key}.max", spec["max"])
    n = integer(f"{key}.count", spec["count"], minimum=1)
    spacing = spec.get("spacing", "log")
    if spacing not in SPACINGS:
        raise CradleInputError(f"{key}.spacing", f"must be one of {', '.join(SPACINGS)}, got {spacing!r}")
    if not lo > lower:
        raise CradleInputError(f"{key}.min", f"must exceed {lower_text}, got {lo:g} {unit}")
    if not hi <= upper:
        raise CradleInputError(f"{key}.max", f"must not exceed {upper:g} {unit}, got {hi:g} {unit}")
    if n == 1 and hi != lo:
        raise CradleInputError(f"{key}.count", f"is 1, so min and max must be equal; got [{lo:g}, {hi:g}] {unit}")
    if n > 1 and not hi > lo:
        raise CradleInputError(
            f"{key}.max", f"must exceed min = {lo:g} {unit} (empty or reversed range), got {hi:g} {unit}"
        )
    if n == 1:
        return np.array([lo])
    arr = np.geomspace(lo, hi, n) if spacing == "log" else np.linspace(lo, hi, n)
    arr[0], arr[-1] = lo, hi  # exact end points
    if not np.all(np.diff(arr) > 0):  # the grid is a dataset coordinate: its values must be distinct
        raise CradleInputError(
            f"{key}.count",
            f"{n} {spacing} points between {lo!r} and {hi!r} {unit} are not "
            "distinct floating-point numbers; widen the range or lower the count",
        )
    return arr


# --------------------------------------------------------------------------- typed sections as JSON


def plain(obj: Any) -> Any:
    """A typed section (or part of one) as plain JSON types: a job's params, a record's attrs."""
    if is_dataclass(obj) and not isinstance(obj, type):
        return plain(asdict(obj))
    if isinstance(obj, Mapping):
        return {str(k): plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [plain(v) for v in obj.tolist()]
    return obj


def float_tuple(key: str, value: Any, check=positive_number) -> tuple[float, ...]:
    """A non-empty list of numbers, each passing ``check``."""
    if not (isinstance(value, (list, tuple)) and value):
        raise CradleInputError(key, f"must be a non-empty list of numbers, got {value!r}")
    return tuple(check(f"{key}[{i}]", v) for i, v in enumerate(value))


T = TypeVar("T")


def from_plain(cls: type[T], data: Mapping[str, Any]) -> T:
    """A typed section again from its :func:`plain` form (what a job receives as its params)."""
    hints = typing.get_type_hints(cls)
    return cls(**{f.name: _revive(hints[f.name], data[f.name]) for f in fields(cls) if f.name in data})  # type: ignore[arg-type]


def _revive(hint: Any, value: Any) -> Any:
    args = typing.get_args(hint)
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        if value is None:
            return None
        hint = next(a for a in args if a is not type(None))
        args = typing.get_args(hint)
    if isinstance(hint, type) and is_dataclass(hint):
        return from_plain(hint, value)
    if hint is np.ndarray:
        return np.asarray(value, dtype=float)
    if typing.get_origin(hint) is tuple:
        return tuple(value)
    return value

"""Provenance and CF encoding of every NetCDF file cradle writes.

:func:`cradle.io.datasets.write_dataset` calls :func:`prepare_for_netcdf` on every
Dataset just before writing it, so each file, whichever layer built it, gets:

* the CF global attributes ``Conventions``, ``source`` and an ISO 8601 ``history``
  (every line starts with a UTC time stamp);
* provenance: ``cradle_version``, ``git_commit`` and ``git_dirty`` of the source tree,
  ``spec_digest`` (the study or job specification the file was computed from) and
  ``data_digest`` (the materials, oils and cases data it used), both
  ``sha256:<hex>`` of their canonical JSON, ``date_created``, and
  ``version_<package>`` for Python and the numerical dependencies;
* the CF encoding of coordinates: no ``_FillValue`` on coordinate variables, and a
  string-valued dimension coordinate (``case``, ``model``, ...) stored as a CF
  character array (``char case(case, case_strlen)``), which the IOOS compliance
  checker accepts and which ``xarray.open_dataset`` reads back as the same string
  index, so ``ds.sel(case="lmu_ss_tn")`` works on the file as written.

Where the specification comes from, first match wins: the ``spec``/``library``
arguments of ``write_dataset``; the :func:`job_provenance` context (entered by
``run`` of ``workflow/scripts/_helpers.py`` with the Snakemake job's params); the digests the dataset
already carries (:func:`cradle.io.datasets.merge_parts` records those of the study it
merged); the ``cradle_study`` attribute of a merged study dataset. Without any of them a
digest reads ``none``.
"""

from __future__ import annotations

import contextvars
import datetime as _dt
import hashlib
import json
import re
import subprocess
import sys
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from cradle._version import __version__
from cradle.io.variables import FLAG_UNITS
from cradle.physics.constants import CF_CONVENTIONS

#: Packages whose versions every file records (``version_<name>``).
DEPENDENCIES = ("numpy", "scipy", "xarray", "netCDF4", "snakemake")

#: The global attributes that say when, where and with what a file was made, not what it holds.
PROVENANCE_ATTRS = (
    "history",
    "date_created",
    "cradle_version",
    "git_commit",
    "git_dirty",
    "spec_digest",
    "data_digest",
    *(f"version_{n}" for n in ("python", *DEPENDENCIES, "netcdf_c", "hdf5")),
)

NONE = "none"
_ISO_STAMP = re.compile(r"^\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}(\.\d+)?(Z|[+-]\d{2}:?\d{2}) ")
_DIGEST = re.compile(r"sha256:[0-9a-f]{64}")
_JOB: contextvars.ContextVar[dict | None] = contextvars.ContextVar("cradle_job_provenance", default=None)


# --------------------------------------------------------------------------- digests


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, str):
        # Snakemake params arrive as JSON text: digest what they mean, not their spacing.
        try:
            return _jsonable(json.loads(obj)) if obj[:1] in "{[" else obj
        except ValueError:
            return obj
    return obj


def is_digest(obj: Any) -> bool:
    """Whether ``obj`` is already a digest as :func:`digest` writes it (a job param may carry one)."""
    return isinstance(obj, str) and _DIGEST.fullmatch(obj) is not None


def digest(obj: Any) -> str:
    """``sha256:<hex>`` of the canonical JSON (sorted keys, no spaces) of ``obj``.

    JSON text inside ``obj`` (as Snakemake params carry it) is parsed first, so that
    the digest depends on the content only.
    """
    text = json.dumps(_jsonable(obj), sort_keys=True, separators=(",", ":"), default=str)
    return "sha256:" + hashlib.sha256(text.encode("utf-8")).hexdigest()


# --------------------------------------------------------------------------- environment


@cache
def git_state(directory: str | None = None) -> tuple[str, str]:
    """``(commit, dirty)`` of the git work tree holding ``directory`` (default: this package).

    ``dirty`` is ``"true"`` when tracked files differ from the commit or untracked,
    non-ignored files exist; both are ``"unknown"`` outside a git work tree (an
    installed wheel) or without git.
    """
    here = Path(__file__).resolve()
    where = directory or str(here.parents[2])
    try:
        top = subprocess.run(
            ["git", "-C", where, "rev-parse", "--show-toplevel"], capture_output=True, text=True, timeout=30, check=True
        ).stdout.strip()
        # An installed package inside some other repository (a venv in a checkout) is not that repository's code.
        if directory is None and (Path(top) / "cradle" / "io" / here.name).resolve() != here:
            return "unknown", "unknown"
        commit = subprocess.run(
            ["git", "-C", where, "rev-parse", "HEAD"], capture_output=True, text=True, timeout=30, check=True
        ).stdout.strip()
        status = subprocess.run(
            ["git", "-C", where, "status", "--porcelain"], capture_output=True, text=True, timeout=60, check=True
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return "unknown", "unknown"
    return commit, "true" if status.strip() else "false"


@cache
def dependency_versions() -> dict[str, str]:
    """``version_<name>`` attributes: Python, the numerical dependencies, the netCDF-C and HDF5 libraries."""
    out = {"version_python": sys.version.split()[0]}
    for name in DEPENDENCIES:
        try:
            out[f"version_{name}"] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[f"version_{name}"] = "not installed"
    try:
        import netCDF4  # noqa: PLC0415 - a dependency; imported here to read its library versions

        out["version_netcdf_c"] = str(netCDF4.__netcdf4libversion__)
        out["version_hdf5"] = str(netCDF4.__hdf5libversion__)
    except (ImportError, AttributeError):
        pass
    return out


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


# --------------------------------------------------------------------------- job context


@contextmanager
def job_provenance(spec: Any = None, library: Any = None) -> Iterator[None]:
    """Within this block, files written without an explicit ``spec``/``library`` record these."""
    token = _JOB.set({"spec": spec, "library": library})
    try:
        yield
    finally:
        _JOB.reset(token)


def params_provenance(params: Mapping[str, Any]) -> dict:
    """``spec`` and ``library`` of a Snakemake job from its params.

    The spec is the job's ``spec`` param when it has one (other params, such as the part
    digests an aggregate checks, are bookkeeping, not what the result was computed from),
    else its one param other than ``library``, or the mapping of all of them by name; the
    library is the ``library``
    param, or the ``library`` entry of a spec param that carries one.
    """
    values = {str(k): _jsonable(v) for k, v in params.items()}
    library = values.pop("library", None)
    if library is None:
        for v in values.values():
            if isinstance(v, Mapping) and "library" in v:
                library = v["library"]
                break
    if "spec" in values:
        spec = values["spec"]
    else:
        spec = next(iter(values.values())) if len(values) == 1 else (values or None)
    return {"spec": spec, "library": library}


# --------------------------------------------------------------------------- attributes and encoding


def _study_spec_attr(ds: xr.Dataset) -> dict | None:
    text = ds.attrs.get("cradle_study")
    if not isinstance(text, str):
        return None
    try:
        return json.loads(text)
    except ValueError:
        return None


def _carried(ds: xr.Dataset, key: str, fallback: Any) -> str:
    value = ds.attrs.get(key)
    if isinstance(value, str) and value.startswith("sha256:"):
        return value
    return NONE if fallback is None else digest(fallback)


def _history(existing: Any, now: str) -> str:
    lines = [ln.strip() for ln in str(existing or "").splitlines() if ln.strip()]
    lines = [ln if _ISO_STAMP.match(ln) else f"{now} {ln}" for ln in lines]
    return "\n".join(lines or [f"{now} cradle {__version__}: written"])


def provenance_attrs(ds: xr.Dataset, spec: Any = None, library: Any = None) -> dict:
    """The global attributes :func:`prepare_for_netcdf` sets (see the module docstring)."""
    job = _JOB.get() or {}
    stored = _study_spec_attr(ds)
    if spec is None:
        spec = job.get("spec")
    if library is None:
        library = job.get("library")
        if library is None and isinstance(spec, Mapping):
            library = _jsonable(spec).get("library")
    # Digests the dataset already carries (merge_parts records those of the study it merged),
    # then the study it stores.
    spec_digest = digest(spec) if spec is not None else _carried(ds, "spec_digest", stored)
    # a workflow job's library param is the library's digest already (job_library of workflow/scripts/_helpers.py)
    data_digest = (
        library
        if is_digest(library)
        else digest(library)
        if library is not None
        else _carried(ds, "data_digest", stored.get("library") if isinstance(stored, Mapping) else None)
    )
    commit, dirty = git_state()
    now = _now()
    return {
        "Conventions": ds.attrs.get("Conventions") or CF_CONVENTIONS,
        "source": ds.attrs.get("source") or f"cradle {__version__}",
        "history": _history(ds.attrs.get("history"), now),
        "date_created": now,
        "cradle_version": __version__,
        "git_commit": commit,
        "git_dirty": dirty,
        "spec_digest": spec_digest,
        "data_digest": data_digest,
        **dependency_versions(),
    }


def _is_string(var: xr.Variable) -> bool:
    return var.dtype.kind in "OUS"


def missing_cf_attributes(ds: xr.Dataset) -> list[str]:
    """Variables without ``long_name``, and numeric ones without ``units`` (``name: attr``)."""
    out = []
    for name, var in ds.variables.items():
        if not var.attrs.get("long_name"):
            out.append(f"{name}: long_name")
        if not _is_string(var) and "units" not in var.attrs:
            out.append(f"{name}: units")
    return out


def coordinate_encoding(ds: xr.Dataset) -> dict[str, dict]:
    """NetCDF encodings of the coordinates: CF char arrays for string dimension coordinates,
    no ``_FillValue`` on any coordinate without missing values (never on a dimension coordinate)."""
    enc: dict[str, dict] = {}
    for name in map(str, ds.coords):
        var = ds[name].variable
        if name in ds.dims:
            if _is_string(var):
                enc[name] = {"dtype": "S1", "char_dim_name": f"{name}_strlen", "_FillValue": None}
            else:
                enc[name] = {"_FillValue": None}
        elif not _is_string(var) and not (var.dtype.kind == "f" and np.isnan(var.values).any()):
            enc[name] = {"_FillValue": None}
    return enc


def prepare_for_netcdf(ds: xr.Dataset, spec: Any = None, library: Any = None) -> tuple[xr.Dataset, dict]:
    """``(dataset, encoding)`` ready for ``to_netcdf``: a shallow copy of ``ds`` with the
    provenance attributes set, and the coordinate encodings.

    Raises ``ValueError`` naming every variable without ``long_name`` (or, if numeric,
    without ``units``): a file the compliance checker would fail is never written.
    """
    out = ds.copy(deep=False)
    for name, var in out.variables.items():
        # xarray writes the CF ``coordinates`` attribute from the variables present now; one
        # kept from a file this dataset was read from could name coordinates since removed
        var.encoding = {k: v for k, v in var.encoding.items() if k != "coordinates"}
        # a flag is a dimensionless code: CF units "1" unless the builder said otherwise
        if ("flag_values" in var.attrs or "flag_masks" in var.attrs) and "units" not in var.attrs:
            out[name].attrs.update(FLAG_UNITS)
    missing = missing_cf_attributes(out)
    if missing:
        raise ValueError(f"CF attributes missing: {', '.join(missing)}")
    out.attrs = {**ds.attrs, **provenance_attrs(ds, spec, library)}
    return out, coordinate_encoding(out)


__all__ = [
    "PROVENANCE_ATTRS",
    "coordinate_encoding",
    "dependency_versions",
    "digest",
    "git_state",
    "is_digest",
    "job_provenance",
    "missing_cf_attributes",
    "params_provenance",
    "prepare_for_netcdf",
    "provenance_attrs",
]

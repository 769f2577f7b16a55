"""Labelled, CF-annotated xarray Datasets of a study, written to NetCDF atomically.

One function builds (:func:`build_dataset`), one merges a study's parts
(:func:`merge_parts`), one writes (:func:`write_dataset`), one loads
(:func:`load_study`). A written file opens with plain ``xarray.open_dataset``:
flags (outcome, criteria, solver status, booleans) are ``int8`` variables
with CF ``flag_values``/``flag_meanings``; strings are variable-length
NetCDF-4 strings; every variable and coordinate carries ``units`` and
``long_name`` (``units = "1"``: dimensionless, a flag or a label).

Dims: ``case``, ``model``, ``p_gt``, [``x_f23``], ``velocity``. Case
parameters travel as coordinates along ``case``.

Flagged lanes (``flagged = 1``): the collision cap was hit, the solver status
is not ``ok`` (time limit, solver failure, a root that did not converge), a
time integrator's decision was ``marginal`` (within its error of the
agglomerate/separate boundary), or an e_w is not finite. They are never dropped; :func:`flag_summary` counts them.
"""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from cradle._version import __version__
from cradle.analysis.convergence import richardson_method
from cradle.cf import cf_attrs
from cradle.io.chain_study import pad_chain_parts
from cradle.io.library import build_library
from cradle.io.provenance import digest, prepare_for_netcdf
from cradle.io.variables import (  # noqa: F401 (re-exported: the field names are the datasets' API)
    ABSENT,
    COORDINATES,
    FLAGGED_ATTRS,
    THREE_BODY_FIELDS,
    THREE_BODY_VARIABLES,
    TWO_BODY_FIELDS,
    TWO_BODY_VARIABLES,
    stokes_attrs,
)
from cradle.physics.models import MODELS
from cradle.solvers.invariants import ROUNDOFF

REFERENCES = (
    "Donahue, Hrenya, Davis, Nakagawa, Zelinskaya & Joseph (2010), Stokes' cradle: normal "
    "three-body collisions between wetted particles, J. Fluid Mech."
)
#: The results whose trustworthiness ``flagged`` and ``solver_status`` describe (CF ``ancillary_variables``).
_QUALIFIED = ("e_w12", "e_w23", "e_w", "separating_speed", "outcome", "rebound_gap")
_ANCILLARY = "flagged solver_status"


def _str_array(values) -> np.ndarray:
    return np.array([str(v) for v in values], dtype=object)


def from_si(value: float, factor: float) -> float:
    """SI value in a display unit (value / factor), rounded to 12 digits so that the config's
    numbers come back as written (219 um, not 218.99999999999997)."""
    return float(f"{value / factor:.12g}")


def _case_coords(kind: str, cases: Sequence) -> dict:
    c = {
        "case_label": ("case", _str_array(x.label or x.name for x in cases)),
        "material": ("case", _str_array(x.material.name for x in cases)),
        "oil": ("case", _str_array(x.oil.name for x in cases)),
        "viscosity": ("case", np.array([x.oil.viscosity for x in cases])),
        "radius": ("case", np.array([x.material.radius for x in cases])),
        "dry_restitution": ("case", np.array([x.material.dry_restitution for x in cases])),
    }
    if kind == "three_body":
        c.update(
            {
                "x0_12": ("case", np.array([x.x0_12 for x in cases])),
                "x0_23": ("case", np.array([x.x0_23 for x in cases])),
                "x_excess_23": ("case", np.array([x.x_excess_23 for x in cases])),
                "experimental_v_min": ("case", np.array([x.velocity_range[0] for x in cases])),
                "experimental_v_max": ("case", np.array([x.velocity_range[1] for x in cases])),
                "experimental_outcomes": ("case", _str_array(",".join(x.experimental_outcomes) for x in cases)),
                "paper_predicted_outcomes": ("case", _str_array(",".join(x.paper_predicted_outcomes) for x in cases)),
            }
        )
    else:
        c["x0"] = ("case", np.array([x.x0 for x in cases]))
    return c


def build_dataset(
    kind: str,
    cases: Sequence,
    models: Sequence[str],
    solvers: Sequence[str],
    p_gt,
    velocity,
    stokes,
    fields: Mapping[str, np.ndarray],
    x_f23=None,
    study: str = "",
    description: str = "",
    study_spec: Mapping[str, Any] | None = None,
    history: str = "",
) -> xr.Dataset:
    """A CF-labelled Dataset from per-lane arrays.

    ``fields[name]`` has shape (case, model, p_gt, [x_f23,] velocity); ``stokes``
    has shape (case, velocity). ``kind`` is ``"three_body"`` or ``"two_body"``.
    """
    if kind not in ("three_body", "two_body"):
        raise ValueError(f"kind must be three_body or two_body, got {kind!r}")
    table = THREE_BODY_VARIABLES if kind == "three_body" else TWO_BODY_VARIABLES
    missing = sorted(set(table) - set(fields))
    if missing:
        raise ValueError(f"fields missing: {', '.join(missing)}")
    dims = ("case", "model", "p_gt") + (("x_f23",) if x_f23 is not None else ()) + ("velocity",)
    data_vars: dict[str, tuple[tuple[str, ...], np.ndarray, dict[str, Any]]] = {
        "stokes": (("case", "velocity"), np.asarray(stokes, dtype=np.float64), stokes_attrs(kind)),
    }
    for name, (dtype, attrs) in table.items():
        data_vars[name] = (
            dims,
            np.asarray(fields[name]).astype(dtype),
            dict(attrs, ancillary_variables=_ANCILLARY) if name in _QUALIFIED else dict(attrs),
        )
    if kind == "three_body":
        bad = (
            (data_vars["capped"][1] != 0)
            | (data_vars["solver_status"][1] != 0)
            | (data_vars["marginal"][1] != 0)
            | ~np.isfinite(data_vars["e_w12"][1])
            | ~np.isfinite(data_vars["e_w23"][1])
            | (data_vars["invariant"][1] != 0)
            | (data_vars["outside_validity"][1] != 0)
        )
    else:
        bad = (
            (data_vars["solver_status"][1] != 0)
            | (data_vars["marginal"][1] != 0)
            | ~np.isfinite(data_vars["e_w"][1])
            | (data_vars["invariant"][1] != 0)
            | (data_vars["outside_validity"][1] != 0)
        )
    data_vars["flagged"] = (dims, bad.astype(np.int8), dict(FLAGGED_ATTRS))
    coords: dict[str, Any] = {
        "case": ("case", _str_array(c.name for c in cases)),
        "model": ("model", _str_array(models)),
        "model_description": ("model", _str_array(MODELS[m].description for m in models)),
        "solver": ("model", _str_array(solvers)),
        "p_gt": ("p_gt", np.asarray(p_gt, dtype=np.float64)),
        "velocity": ("velocity", np.asarray(velocity, dtype=np.float64)),
        **_case_coords(kind, cases),
    }
    if x_f23 is not None:
        coords["x_f23"] = ("x_f23", np.asarray(x_f23, dtype=np.float64))
    ds = xr.Dataset(data_vars, coords=coords)
    for name, attrs in COORDINATES.items():
        if name in ds.coords:
            ds[name].attrs.update(attrs)
    ds.attrs = study_attrs(kind, study, description, study_spec, history)
    return ds


#: what the title of a study dataset calls its collisions, by the study's kind
_KIND_TITLES = {"three_body": "three-body", "two_body": "two-body", "chain": "chain"}


def study_attrs(kind: str, study: str, description: str = "", study_spec=None, history: str = "") -> dict:
    attrs = {
        **cf_attrs(
            f"cradle study {study}: {_KIND_TITLES[kind]} wetted collisions",
            history or "built",
            study,
        ),
        "references": REFERENCES,
        "study": study,
        "study_description": description,
        "collision_kind": kind,
        "cradle_version": __version__,
        "comment": "flagged = 1 marks lanes that hit the collision cap, whose solver status is not ok, "
        "whose time-integrator decision is marginal, whose e_w is not finite, that break an invariant "
        "(variable invariant) or lie outside the models' validity (variable outside_validity); they are kept, "
        "never dropped",
    }
    if study_spec is not None:
        spec = {k: v for k, v in study_spec.items() if k not in ("velocity", "p_gt", "x_f23")}
        attrs["cradle_study"] = json.dumps(spec, sort_keys=True)
    return attrs


#: The global attribute of a part holding the digest of the exact job spec it was computed from.
DIGEST_ATTR = "cradle_job_digest"


class PartError(ValueError):
    """A part or result file that cannot stand for its job: unreadable, or computed from another spec."""

    def __init__(self, path: str, reason: str):
        self.path = path
        super().__init__(f"{path}: {reason}")


def part_digest(path: str | os.PathLike) -> str | None:
    """The job-spec digest a part file records; None when the file cannot be read (truncated,
    not NetCDF) or records none. Reads the header only."""
    import netCDF4

    try:
        with netCDF4.Dataset(path, "r") as nc:
            return str(nc.getncattr(DIGEST_ATTR)) if DIGEST_ATTR in nc.ncattrs() else None
    except (OSError, RuntimeError, ValueError):
        return None


def check_part(path: str | os.PathLike, digest: str) -> None:
    """Raise :class:`PartError` unless the part at ``path`` reads and records ``digest``."""
    found = part_digest(path)
    if found is None:
        raise PartError(
            str(path), f"cannot be read as a study part (truncated or corrupt NetCDF, or no {DIGEST_ATTR} attribute)"
        )
    if found != digest:
        raise PartError(
            str(path),
            f"was computed from another spec (digest {found[:12]}..., the study's job "
            f"now has {digest[:12]}...): stale physics or grid",
        )


def recorded_digest(path: str | os.PathLike, key: str = "spec_digest") -> str | None:
    """The digest ``key`` (``spec_digest`` or ``data_digest``) a result file records (a NetCDF
    global attribute, or the key of a JSON object); None when the file cannot be read or records
    none. Reads the header only."""
    import netCDF4

    path = os.fspath(path)
    try:
        if path.endswith(".json"):
            with open(path, encoding="utf-8") as fh:
                found = json.load(fh).get(key)
        else:
            with netCDF4.Dataset(path, "r") as nc:
                found = nc.getncattr(key) if key in nc.ncattrs() else None
    except (OSError, RuntimeError, ValueError, AttributeError):
        return None
    return str(found) if found is not None else None


def check_result(path: str | os.PathLike, expected: str, key: str = "spec_digest") -> None:
    """Raise :class:`PartError` unless the result file at ``path`` reads and records ``expected``
    (``sha256:<hex>``, :func:`cradle.io.provenance.digest` of the spec, or of the data library,
    it must be computed from) as ``key``."""
    found = recorded_digest(path, key)
    if found is None:
        raise PartError(str(path), f"cannot be read as a result (truncated or corrupt, or no {key} recorded)")
    if found != expected:
        what = "data" if key == "data_digest" else "spec"
        raise PartError(
            str(path),
            f"was computed from another {what} ({key} {found[7:19]}..., the job now has "
            f"{expected[7:19]}...): stale physics, data or grid",
        )


def scratch_prefix(study: str) -> str:
    """The name prefix of a one-job study's scratch folder (``tempfile.mkdtemp(prefix=...)``)."""
    return f".{study}-parts-"


#: What ``tempfile.mkdtemp`` appends to a prefix: 8 characters of its alphabet (letters, digits, _).
_MKDTEMP_SUFFIX = "[a-z0-9_]{8}"


def stale_scratch_folders(folder: str | os.PathLike, study: str) -> list[str]:
    """The scratch folders of ``study``'s earlier one-job runs in ``folder``, matched exactly
    (prefix and mkdtemp suffix), never by a prefix glob: the scratch folder of a study whose
    name starts with this one's (``tb`` and ``tb-parts-x``) is not this study's."""
    pattern = re.compile(re.escape(scratch_prefix(study)) + _MKDTEMP_SUFFIX)
    try:
        names = sorted(os.listdir(folder))
    except FileNotFoundError:
        return []
    return [os.path.join(folder, n) for n in names if pattern.fullmatch(n) and os.path.isdir(os.path.join(folder, n))]


def merge_parts(
    parts: Sequence[xr.Dataset], study_spec: Mapping[str, Any], digests: Sequence[str] | None = None
) -> xr.Dataset:
    """Merge a study's parts (in ``Study.jobs()`` order) into one Dataset and label it.

    ``digests``: the digest of each part's job spec (``Study.job_digests()``); a part that
    records another is refused with :class:`PartError`.
    """
    cases = study_spec["cases"]
    npb, nvb = study_spec["p_gt_blocks"], study_spec["velocity_blocks"]
    if len(parts) != len(cases) * npb * nvb:
        raise ValueError(f"expected {len(cases) * npb * nvb} parts, got {len(parts)}")
    if digests is not None:
        for i, (part, expected) in enumerate(zip(parts, digests)):
            if part.attrs.get(DIGEST_ATTR) != expected:
                raise PartError(
                    f"part {i}",
                    f"was computed from another spec (digest "
                    f"{str(part.attrs.get(DIGEST_ATTR))[:12]}..., expected {expected[:12]}...)",
                )
    # Fixed-width strings (as NetCDF strings come back) would be cut to the first part's
    # width on concatenation ('FA,NC,RNC,FS' -> 'FA,NC,RNC'): merge them as Python objects.
    parts = [_object_strings(p) for p in parts]
    if study_spec["kind"] == "chain":  # chains of different lengths: one contact and body dimension
        parts = pad_chain_parts(parts)
    it = iter(parts)
    nested = [[[next(it) for _ in range(nvb)] for _ in range(npb)] for _ in cases]
    ds = xr.combine_nested(
        nested,
        concat_dim=["case", "p_gt", "velocity"],
        data_vars="minimal",
        coords="minimal",
        compat="equals",
        join="exact",
        combine_attrs="drop_conflicts",
    )
    # Grids must be exactly the study's: a stale or foreign part would show here.
    if list(ds["case"].values) != list(cases):
        raise ValueError(f"parts give cases {list(ds['case'].values)}, study has {cases}")
    for name in ("p_gt", "velocity"):
        if not np.array_equal(ds[name].values, np.asarray(study_spec[name], dtype=float)):
            raise ValueError(f"parts' {name} grid differs from the study's")
    ds.attrs = study_attrs(
        study_spec["kind"],
        study_spec["study"],
        study_spec.get("description", ""),
        study_spec,
        f"merged {len(parts)} parts of study {study_spec['study']}",
    )
    ds.attrs["spec_digest"] = digest(study_spec)
    if "library" in study_spec:
        ds.attrs["data_digest"] = digest(study_spec["library"])
    return ds


def _object_strings(ds: xr.Dataset) -> xr.Dataset:
    ds = ds.copy()
    for name in list(ds.variables):
        if ds[name].dtype.kind == "U":
            ds[name] = ds[name].astype(object)
    return ds


def flag_summary(ds: xr.Dataset) -> list[str]:
    """One line per (case, model) with flagged lanes, counted by reason; one line if none."""
    lines = []
    total = int(ds["flagged"].sum())
    n = int(ds["flagged"].size)
    status_names = ds["solver_status"].attrs["flag_meanings"].split()
    for case in ds["case"].values:
        for model in ds["model"].values:
            sub = ds.sel(case=case, model=model)
            k = int(sub["flagged"].sum())
            if k == 0:
                continue
            parts = []
            if "capped" in sub:
                c = int(sub["capped"].sum())
                if c:
                    parts.append(f"{c} capped")
            st = sub["solver_status"].values
            for code, name in enumerate(status_names):
                if code and np.any(st == code):
                    parts.append(f"{int(np.sum(st == code))} {name}")
            if "marginal" in sub:
                mg = int(sub["marginal"].sum())
                if mg:
                    parts.append(f"{mg} marginal")
            ew = [v for v in ("e_w12", "e_w23", "e_w") if v in sub]
            nonfinite = int(np.sum(np.any([_nonfinite(sub, v) for v in ew], axis=0)))
            if nonfinite:
                parts.append(f"{nonfinite} non-finite e_w")
            if "valid" in sub:
                invalid = int(np.sum(sub["valid"].values == 0))
                if invalid:
                    parts.append(f"{invalid} not valid")
            parts += _bit_counts(sub, "invariant", "breaking invariant") + _bit_counts(
                sub, "outside_validity", "outside validity"
            )
            lines.append(f"FLAGGED case={case} model={model}: {k} of {sub['flagged'].size} lanes ({', '.join(parts)})")
    study = ds.attrs.get("study", "?")
    clipped = int(ds["roundoff_clipped"].sum()) if "roundoff_clipped" in ds else 0
    lines.insert(
        0,
        f"study {study}: {total} flagged lanes of {n}"
        + ("" if total else " (none)")
        + (f"; {clipped} lanes with an e_w clipped onto its bound (roundoff <= {ROUNDOFF:g})" if clipped else ""),
    )
    return lines


def _nonfinite(sub: xr.Dataset, name: str) -> np.ndarray:
    """Per lane: e_w ``name`` is not finite (a chain's: at one of the contacts its chain has)."""
    value = sub[name]
    bad = ~np.isfinite(value.values)
    if "contact" in value.dims:  # contacts the chain has, any of them
        bad = (bad & (sub["agglomerated"].values != ABSENT)).any(axis=value.dims.index("contact"))
    return bad


def _bit_counts(sub: xr.Dataset, name: str, what: str) -> list[str]:
    """'<k> <what> <meaning>' for each bit of the flag-mask variable ``name`` that some lane sets."""
    if name not in sub:
        return []
    values = sub[name].values.astype(np.int64)
    if "contact" in sub[name].dims:  # a chain's bits per contact: count lanes
        values = np.bitwise_or.reduce(values, axis=sub[name].dims.index("contact"))
    out = []
    for mask, meaning in zip(sub[name].attrs["flag_masks"], sub[name].attrs["flag_meanings"].split()):
        k = int(np.sum((values & int(mask)) != 0))
        if k:
            out.append(f"{k} {what} {meaning}")
    return out


def _stale_temps(path: Path):
    return path.parent.glob(f".{path.name}.*.tmp.nc")


def write_dataset(ds: xr.Dataset, path: str | os.PathLike, *, spec: Any = None, library: Any = None) -> Path:
    """Write ``ds`` to NetCDF-4 at ``path`` atomically, CF-encoded and with its provenance.

    Every file gets the provenance attributes and coordinate encodings of
    :func:`cradle.io.provenance.prepare_for_netcdf` (``spec`` and ``library``: the
    specification and data library it was computed from, when the caller knows them
    better than the job context does); ``ds`` itself is not changed.

    The file is written under a temporary name in the same directory and
    renamed into place (``os.replace``, atomic on POSIX), so a killed writer
    never leaves a file with the final name. Leftover temporaries of earlier
    killed writes of the same target are removed.
    """
    out, encoding = prepare_for_netcdf(ds, spec=spec, library=library)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    for stale in _stale_temps(path):
        try:
            stale.unlink()
        except FileNotFoundError:
            pass
    return _write_atomically(
        path, ".tmp.nc", lambda tmp: out.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=encoding)
    )


def _write_atomically(path: Path, suffix: str, write) -> Path:
    """``write(tmp)`` to a temporary name beside ``path``, then rename it into place (atomic on POSIX)."""
    tmp = path.parent / f".{path.name}.{os.getpid()}{suffix}"
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if tmp.exists():
            tmp.unlink()
        raise
    return path


def write_text(text: str, path: str | os.PathLike) -> Path:
    """Write a text file (a table) atomically, as :func:`write_dataset` does."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return _write_atomically(path, ".tmp", lambda tmp: tmp.write_text(text, encoding="utf-8"))


def open_dataset(path: str | os.PathLike) -> xr.Dataset:
    """Open a cradle NetCDF file fully into memory (the file is closed on return)."""
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return ds.load()


def load_study(name: str, results_dir: str | os.PathLike = "results") -> xr.Dataset:
    """The merged dataset of study ``name`` (``results/<name>.nc``), loaded into memory."""
    path = Path(results_dir) / f"{name}.nc"
    if not path.exists():
        raise FileNotFoundError(f"{path} does not exist; build it with: snakemake -c2 {path}")
    return open_dataset(path)


#: Global attribute of a study dataset holding the grid-refinement estimates of its grid models (JSON).
GRID_ERROR_ATTR = "grid_error"


def add_grid_error(ds: xr.Dataset, estimates: Sequence[Mapping[str, Any]]) -> xr.Dataset:
    """Record the discretisation error of a study's grid models (``cradle.runner.grid_error.run_grid_error``
    results, one per case) in its attributes.

    ``grid_error``: every estimate as JSON (grids, St, e_w per grid, observed orders, errors, St_c
    per grid, verdicts); per case and model the summaries ``e_w_grid_error_<case>_<model>`` (largest
    error estimate of e_w over the estimate's St), ``e_w_grid_asymptotic_<case>_<model>`` and
    ``st_c_grid_asymptotic_<case>_<model>`` (1 where every estimate passed the asymptotic check of
    :func:`cradle.analysis.convergence.richardson`, else 0: the error is then the largest difference), ``st_c_<case>_<model>`` (the default grid's
    St_c), ``st_c_grid_error_<case>_<model>`` and ``grid_error_failed_<case>_<model>`` (collisions
    of the estimate whose solver failed: their values are left out); ``grid_error_method`` says how
    they were made.
    """
    ds = ds.copy()
    rows = []
    for est in estimates:
        for model, r in est["models"].items():
            rows.append({"case": est["case"], "model": model, **r})
            key = f"{est['case']}_{model}"
            errors = np.asarray(r["e_w_error"], dtype=float)
            # NaN (undecided) where no St gave an estimate, e.g. its collisions failed
            ds.attrs[f"e_w_grid_error_{key}"] = float(np.nanmax(errors)) if np.isfinite(errors).any() else math.nan
            ds.attrs[f"st_c_{key}"] = float(r["st_c"][1])
            ds.attrs[f"st_c_grid_error_{key}"] = float(r["st_c_error"])
            ds.attrs[f"e_w_grid_asymptotic_{key}"] = int(all(r["e_w_asymptotic"]))
            ds.attrs[f"st_c_grid_asymptotic_{key}"] = int(bool(r["st_c_asymptotic"]))
            ds.attrs[f"grid_error_failed_{key}"] = int(r.get("failed", 0)) + int(r.get("st_c_failed", 0))
    if rows:
        g = rows[0]["grids"]
        ds.attrs[GRID_ERROR_ATTR] = json.dumps(rows, sort_keys=True)
        ds.attrs["grid_error_method"] = (
            f"Richardson extrapolation from {g[0]}, {g[1]} (the grid of the results) and {g[2]} radial cells: "
            + richardson_method()
            + ". St_c bisected on each grid (cradle.analysis.convergence.ehd_grid_error)"
        )
    return ds


def add_grid_error_files(ds: xr.Dataset, paths: Sequence[str | os.PathLike]) -> tuple[xr.Dataset, list[str]]:
    """:func:`add_grid_error` from the JSON files of a study's grid-error jobs (none: ``ds`` as it is).
    Returns (Dataset, log lines naming the recorded errors)."""
    if not paths:
        return ds, []
    estimates = []
    for path in paths:
        with open(path, encoding="utf-8") as fh:
            estimates.append(json.load(fh))
    ds = add_grid_error(ds, estimates)
    keys = sorted(k for k in ds.attrs if k.startswith(("e_w_grid_error_", "st_c_grid_error_", "grid_error_failed_")))
    return ds, ["grid error: " + "; ".join(f"{k} = {ds.attrs[k]:.3g}" for k in keys)]


def grid_error_of(ds: xr.Dataset) -> list[dict]:
    """The grid-refinement estimates recorded by :func:`add_grid_error` (empty when there are none)."""
    return json.loads(ds.attrs[GRID_ERROR_ATTR]) if GRID_ERROR_ATTR in ds.attrs else []


def study_spec_of(ds: xr.Dataset) -> dict:
    """The study specification stored in a merged dataset (``cradle_study`` attribute)."""
    if "cradle_study" not in ds.attrs:
        raise ValueError("dataset has no cradle_study attribute (is it a merged study?)")
    return json.loads(ds.attrs["cradle_study"])


def cases_of(ds: xr.Dataset) -> dict:
    """Case objects rebuilt from the library data stored in a merged dataset."""

    lib = study_spec_of(ds)["library"]
    library = build_library(lib["materials"], lib["oils"], lib["cases"])
    return {str(c): library.case(str(c)) for c in ds["case"].values}


__all__ = [
    "PartError",
    "check_part",
    "check_result",
    "scratch_prefix",
    "stale_scratch_folders",
    "part_digest",
    "recorded_digest",
    "DIGEST_ATTR",
    "build_dataset",
    "merge_parts",
    "write_dataset",
    "write_text",
    "open_dataset",
    "load_study",
    "flag_summary",
    "study_spec_of",
    "cases_of",
    "THREE_BODY_FIELDS",
    "TWO_BODY_FIELDS",
    "add_grid_error",
    "add_grid_error_files",
    "grid_error_of",
    "GRID_ERROR_ATTR",
]


def remove_derived(paths: Sequence[str | os.PathLike]) -> list[str]:
    """Remove the files derived from a dataset about to be rebuilt (its tables), so that none
    outlives the dataset it describes; returns the paths removed."""
    removed = []
    for path in paths:
        if os.path.exists(path):
            os.remove(path)
            removed.append(str(path))
    return removed

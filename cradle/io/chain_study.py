"""CF-labelled datasets of the chain studies of ``studies:``: one chain case per part, merged
along ``case`` (:func:`cradle.io.datasets.merge_parts`).

Dims: ``case``, ``model``, ``p_gt``, ``velocity``, and ``contact`` (per-contact e_w, state,
first criterion, rebounds and St) or ``body`` (final velocities). The body data (label,
material, radius, density, mass, wall flag) are coordinates along (``case``, ``body``), the
contact data (label, oil, viscosity, x0, x_excess, e_d, m~, a~) along (``case``, ``contact``).
A part holds one chain at its own length; :func:`pad_chain_parts` widens parts of chains of
different lengths to the study's longest before they are merged: an absent contact or body is
-1 in an integer flag, NaN in a number and "" in a label. Every variable's attributes come from
:mod:`cradle.io.variables_chains`.

``flagged = 1`` where a lane is not ``valid`` (capped, solver status not ok, energy risen,
momentum not conserved, a value not finite), an e_w of one of its contacts is not finite, or a
contact lies outside the models' validity (``outside_validity``, per contact; a bit field, 0
where a contact is absent).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import xarray as xr

from cradle.io.variables import (
    ABSENT,
    CHAIN_STUDY_COORDINATES,
    CHAIN_STUDY_VARIABLES,
    COORDINATES,
    FLAGGED_ATTRS,
)
from cradle.physics.chain import ChainCase
from cradle.physics.models import MODELS
from cradle.solvers.chain_series import ChainResult

#: the leading dims of every per-lane variable
LANE_DIMS = ("case", "model", "p_gt", "velocity")
#: the per-contact validity checks of a chain result's diagnostics (cradle.solvers.collide)
CHAIN_VALIDITY_FIELDS = (
    "outside_validity",
    "reynolds",
    "capillary",
    "gap_ratio",
    "approach_speed_first",
    "approach_speed_max",
)


def chain_lane_values(res: ChainResult) -> dict[str, np.ndarray]:
    """Per-lane arrays of a chain result by the names of the dataset's variables (leading
    dimension: the lanes, then ``contact`` or ``body`` where the variable has one)."""
    values = {
        "e_w": res.e_w,
        "agglomerated": res.agglomerated,
        "first_criterion": res.first_criterion,
        "n_rebounds": res.n_rebounds,
        "final_velocity": res.final_velocities,
        "partition": np.array(res.partitions, dtype=object),
        "n_collisions": res.n_collisions,
        "capped": res.capped,
        "shortcut": res.shortcut,
        "solver_status": res.solver_status,
        "nfev": res.nfev,
        "energy_ratio": res.energy_ratio,
        "valid": res.valid,
        **{name: res.diagnostics[name] for name in CHAIN_VALIDITY_FIELDS},
    }
    return {n: np.asarray(values[n]).astype(CHAIN_STUDY_VARIABLES[n][0]) for n in CHAIN_STUDY_VARIABLES}


def _text(values) -> np.ndarray:
    return np.array([str(v) for v in values], dtype=object)


def contact_values(case: ChainCase) -> dict[str, np.ndarray]:
    """The data of every contact of ``case``, in contact order: label, oil, viscosity (Pa s), x0 and
    x_excess (m), e_d, m~ (kg) and a~ (m); NaN (or an empty oil) where a contact is dry or has no bridge."""
    contacts, nan = case.contacts, float("nan")
    return {
        "contact_label": _text(case.contact_labels),
        "oil": _text("" if c.oil is None else c.oil.name for c in contacts),
        "viscosity": np.array([nan if c.oil is None else c.oil.viscosity for c in contacts], float),
        "x0": np.array([nan if c.x0 is None else c.x0 for c in contacts], float),
        "x_excess": np.array([c.x_excess if c.bridge else nan for c in contacts], float),
        "contact_dry_restitution": np.array([c.dry_restitution for c in contacts], float),
        "reduced_mass": np.array([case.reduced_mass(k) for k in range(len(contacts))], float),
        "reduced_radius": np.array([case.reduced_radius(k) for k in range(len(contacts))], float),
    }


def chain_case_coords(case: ChainCase) -> dict[str, tuple[tuple[str, ...], np.ndarray]]:
    """The body and contact data of ``case`` as coordinates along (case, body) and (case, contact)."""
    bodies = case.bodies

    def per_body(values) -> tuple[tuple[str, ...], np.ndarray]:
        return ("case", "body"), np.asarray([list(values)])

    return {
        "n_bodies": (("case",), np.array([case.n_bodies], np.int32)),
        "body_label": per_body(_text(case.body_labels)),
        "body_material": per_body(_text(b.material.name for b in bodies)),
        "body_radius": per_body(np.array([b.radius for b in bodies], float)),
        "body_density": per_body(np.array([b.material.density for b in bodies], float)),
        "body_mass": per_body(np.array([b.mass for b in bodies], float)),
        "body_wall": per_body(np.array([int(b.wall) for b in bodies], np.int8)),
        **{name: (("case", "contact"), np.asarray([list(values)])) for name, values in contact_values(case).items()},
    }


def chain_stokes(case: ChainCase, velocity) -> np.ndarray:
    """St of every contact at the striker speeds, shape (velocity, contact) (inf: a dry contact),
    as :class:`~cradle.solvers.chain_series.ChainResult` gives it."""
    K = np.array([case.stokes_velocity(c) for c in range(len(case.contacts))])
    return np.asarray(velocity, dtype=float)[:, None] / K[None, :]


def build_chain_dataset(
    case: ChainCase,
    models: Sequence[str],
    solvers: Sequence[str],
    p_gt,
    velocity,
    fields: Mapping[str, np.ndarray],
    attrs: Mapping[str, Any],
) -> xr.Dataset:
    """One chain case's part of a chain study: ``fields[name]`` of shape (1, model, p_gt,
    velocity[, contact | body]) for every name of :data:`CHAIN_STUDY_VARIABLES`."""
    missing = sorted(set(CHAIN_STUDY_VARIABLES) - set(fields))
    if missing:
        raise ValueError(f"fields missing: {', '.join(missing)}")
    data_vars: dict[str, Any] = {}
    for name, (dtype, var_attrs, extra) in CHAIN_STUDY_VARIABLES.items():
        dims = LANE_DIMS + ((extra,) if extra else ())
        data_vars[name] = (dims, np.asarray(fields[name]).astype(dtype), dict(var_attrs))
    data_vars["stokes"] = (
        ("case", "velocity", "contact"),
        chain_stokes(case, velocity)[None],
        dict(CHAIN_STUDY_COORDINATES["stokes"]),
    )
    bad = (
        (data_vars["valid"][1] == 0)
        | np.any(~np.isfinite(data_vars["e_w"][1]), axis=-1)
        | np.any(data_vars["outside_validity"][1] != 0, axis=-1)
    )
    data_vars["flagged"] = (LANE_DIMS, bad.astype(np.int8), dict(FLAGGED_ATTRS))
    coords: dict[str, Any] = {
        "case": ("case", _text([case.name])),
        "case_label": ("case", _text([case.label or case.name])),
        "model": ("model", _text(models)),
        "model_description": ("model", _text(MODELS[m].description for m in models)),
        "solver": ("model", _text(solvers)),
        "p_gt": ("p_gt", np.asarray(p_gt, dtype=np.float64)),
        "velocity": ("velocity", np.asarray(velocity, dtype=np.float64)),
        "contact": ("contact", np.arange(1, len(case.contacts) + 1, dtype=np.int32)),
        "body": ("body", np.arange(1, case.n_bodies + 1, dtype=np.int32)),
        **chain_case_coords(case),
    }
    ds = xr.Dataset(data_vars, coords=coords, attrs=dict(attrs))
    for coord in ds.coords:
        name = str(coord)
        table = CHAIN_STUDY_COORDINATES if name in CHAIN_STUDY_COORDINATES else COORDINATES
        ds[name].attrs.update(table[name])
    return ds


def _fill_value(var: xr.Variable) -> Any:
    if "flag_masks" in var.attrs:  # a bit field: no bit set (no check failed)
        return 0
    if var.dtype.kind == "f":
        return np.nan
    if var.dtype.kind in "iu":
        return ABSENT
    return ""


def pad_chain_parts(parts: Sequence[xr.Dataset]) -> list[xr.Dataset]:
    """The parts widened to the longest chain's ``contact`` and ``body`` dimensions (absent
    entries -1, NaN or ""), so that chains of different lengths merge along ``case``."""
    n_contact = max(p.sizes["contact"] for p in parts)
    n_body = max(p.sizes["body"] for p in parts)
    out = []
    for part in parts:
        if part.sizes["contact"] == n_contact and part.sizes["body"] == n_body:
            out.append(part)
            continue
        fill = {str(n): _fill_value(v) for n, v in part.variables.items() if {"contact", "body"} & set(v.dims)}
        widened = part.reindex(
            contact=np.arange(1, n_contact + 1, dtype=np.int32),
            body=np.arange(1, n_body + 1, dtype=np.int32),
            fill_value=fill,
        )
        for name, var in part.variables.items():  # reindex may promote an integer or drop attributes
            widened[name] = widened[name].astype(var.dtype)
            widened[name].attrs = dict(var.attrs)
        out.append(widened)
    return out


__all__ = [
    "CHAIN_VALIDITY_FIELDS",
    "LANE_DIMS",
    "build_chain_dataset",
    "chain_case_coords",
    "contact_values",
    "chain_lane_values",
    "chain_stokes",
    "pad_chain_parts",
]

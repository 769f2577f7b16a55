"""CF-labelled datasets of the chain studies: a ``contact`` dimension, the body and contact data
as coordinates (SI), the partition codes with their meaning, undecided critical St as NaN with
the reason in a flag variable.

* :func:`cradle_dataset`: chains of n like spheres (dimension ``n_bodies``), per contact St_c,
  and along St the agglomerated contacts, e_w and the partition;
* :func:`pairs_dataset`: single-contact chains side by side (sphere on wall, two spheres;
  dimension ``case``) with e_w along each contact's own St and St_c;
* :func:`striker_dataset`: a three-body case with the striker's radius scaled (dimension
  ``radius_ratio``), per contact St_c.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import xarray as xr

from cradle.analysis.chains import chain_critical_stokes, chain_sequence
from cradle.cf import cf_attrs
from cradle.io.analysis_datasets import annotate
from cradle.io.chain_study import contact_values
from cradle.io.variables import SEARCHED, partition_attrs
from cradle.physics.chain import ChainCase, chain_of, cradle_chain, striker_chain
from cradle.physics.models import get_model
from cradle.physics.validity import DEFAULT_THRESHOLDS, ValidityThresholds
from cradle.solvers.chain_series import chain_series
from cradle.solvers.collide import chain_case_validity
from cradle.solvers.registry import get_solver


def _st_c_vars(crits: Sequence[dict], n_contacts: int, dim: str) -> dict:
    """St_c, v0_c and the search flag per row and contact (NaN / 'absent' beyond a row's contacts)."""
    n = len(crits)
    st = np.full((n, n_contacts), np.nan)
    st_ref = np.full((n, n_contacts), np.nan)
    v = np.full((n, n_contacts), np.nan)
    flag = np.full((n, n_contacts), SEARCHED.index("absent"), np.int8)
    for i, c in enumerate(crits):
        k = len(c["st_c"])
        st[i, :k], st_ref[i, :k], v[i, :k] = c["st_c"], c["st_c_reference"], c["velocity_c"]
        flag[i, :k] = [SEARCHED.index(w) for w in c["searched"]]
    dims = (dim, "contact")
    return {
        "st_c": (dims, st),
        "st_c_chain": (dims, st_ref),
        "velocity_c": (dims, v),
        "st_c_searched": (dims, flag),
    }


def _st_c_validity(
    chains: Sequence[ChainCase], crits: Sequence[dict], model: str, p_gt: float, validity: ValidityThresholds, dim: str
) -> dict:
    """Per row and contact, the validity bits of the chain's lane at the contact's critical speed
    (every contact's checks, :func:`cradle.solvers.collide.chain_case_validity`; 0 where St_c is
    undecided or absent): whether a transition lies inside the models' assumptions."""
    n_contacts = max(len(c.contacts) for c in chains)
    bits = np.zeros((len(chains), n_contacts), np.int8)
    for i, (chain, crit) in enumerate(zip(chains, crits)):
        v = np.asarray(crit["velocity_c"], dtype=float)
        found = np.flatnonzero(np.isfinite(v))
        if found.size:
            r = chain_series(chain, model, v[found], p_gt=p_gt)
            bits[i, found] = chain_case_validity(chain, get_model(model), r, validity)["lane_outside_validity"]
    return {"st_c_outside_validity": ((dim, "contact"), bits)}


def _contact_coords(case: ChainCase, n_contacts: int) -> dict:
    """Film data of the contacts of ``case`` (the longest chain of a study), padded with NaN."""
    values = contact_values(case)

    def pad(name):
        out = np.full(n_contacts, np.nan)
        out[: len(values[name])] = values[name]
        return ("contact", out)

    return {
        "contact_label": ("contact", np.array([f"{i + 1}-{i + 2}" for i in range(n_contacts)], dtype=object)),
        **{name: pad(name) for name in ("x0", "x_excess", "contact_dry_restitution", "viscosity")},
    }


def cradle_dataset(
    chains: Sequence[ChainCase],
    model: str,
    p_gt: float,
    st_range,
    n_grid: int,
    rtol: float,
    study: str = "chains_cradle",
    validity: ValidityThresholds = DEFAULT_THRESHOLDS,
) -> xr.Dataset:
    """Chains of like spheres of increasing length (``chains`` sorted by length); ``validity``:
    the thresholds of each contact's validity checks (:func:`cradle.solvers.collide.chain_case_validity`)."""
    ns = [c.n_bodies for c in chains]
    nc = max(ns) - 1
    st = np.geomspace(st_range[0], st_range[1], n_grid)
    crits = [chain_critical_stokes(c, model, p_gt, st_range=tuple(st_range), n_grid=n_grid, rtol=rtol) for c in chains]
    agg = np.zeros((len(chains), n_grid, nc), np.int8)
    e_w = np.full((len(chains), n_grid, nc), np.nan)
    code = np.zeros((len(chains), n_grid), np.int16)
    last = np.zeros((len(chains), n_grid), np.int8)
    valid = np.zeros((len(chains), n_grid), np.int8)
    outside = np.zeros((len(chains), n_grid, nc), np.int8)  # absent contacts: no bit
    seqs, changes = [], []
    for i, c in enumerate(chains):
        r = chain_series(c, model, st * c.stokes_velocity(0), p_gt=p_gt)
        k = c.n_bodies - 1
        agg[i, :, :k] = r.agglomerated
        e_w[i, :, :k] = r.e_w
        code[i] = r.outcome
        last[i] = ~r.agglomerated[:, -1]
        valid[i] = r.valid
        outside[i, :, :k] = chain_case_validity(c, get_model(model), r, validity)["outside_validity"]
        s = chain_sequence(c, model, p_gt, st_range=tuple(st_range), n_grid=n_grid, rtol=rtol)
        seqs.append(", ".join(s["sequence"]))
        changes.append(", ".join(f"{x:.6g}" for x, _ in s["changes"]))
    dims3 = ("n_bodies", "stokes", "contact")
    body = chains[-1].bodies[0]
    labels = [f"{i + 1}-{i + 2}" for i in range(nc)]
    ds = xr.Dataset(
        {
            **_st_c_vars(crits, nc, "n_bodies"),
            **_st_c_validity(chains, crits, model, p_gt, validity, "n_bodies"),
            "agglomerated": (dims3, agg),
            "e_w": (dims3, e_w),
            "partition": (("n_bodies", "stokes"), code),
            "last_ball_leaves": (("n_bodies", "stokes"), last),
            "valid": (("n_bodies", "stokes"), valid),
            "outside_validity": (dims3, outside),
            "sequence": ("n_bodies", np.array(seqs, dtype=object)),
            "sequence_changes": ("n_bodies", np.array(changes, dtype=object)),
        },
        coords={
            "n_bodies": ("n_bodies", np.array(ns, np.int32)),
            "stokes": ("stokes", st),
            "contact": ("contact", np.arange(1, nc + 1, dtype=np.int32)),
            **_contact_coords(chains[-1], nc),
            "radius": ((), body.radius),
            "density": ((), body.material.density),
            "material": ((), body.material.name),
        },
        attrs={
            **cf_attrs(
                "chains of like wetted spheres: critical St per contact and outcomes along St",
                f"chain study over n_bodies {ns}, model {model}",
                study,
            ),
            "model": model,
            "p_gt_Pa": float(p_gt),
            "solver": get_model(model).solver,
            **validity.attrs(),
        },
    )
    ds["agglomerated"] = ds["agglomerated"].where(~np.isnan(ds["e_w"]), -1).astype(np.int8)
    return annotate(ds, "chain_cradle", partition=partition_attrs(labels, nc))


def pairs_dataset(
    cases: Sequence[ChainCase],
    model: str,
    p_gt: float,
    st_range,
    n_grid: int,
    rtol: float,
    study: str = "chains_wall",
    validity: ValidityThresholds = DEFAULT_THRESHOLDS,
) -> xr.Dataset:
    """Single-contact chains (a sphere on a wall, two spheres) along each one's own St."""
    st = np.geomspace(st_range[0], st_range[1], n_grid)
    crits, e_w, agg, outside = [], [], [], []
    for c in cases:
        if len(c.contacts) != 1:
            raise ValueError(f"{c.name}: one contact expected")
        crits.append(chain_critical_stokes(c, model, p_gt, st_range=tuple(st_range), n_grid=n_grid, rtol=rtol))
        r = chain_series(c, model, st * c.stokes_velocity(0), p_gt=p_gt)
        e_w.append(r.e_w[:, 0])
        agg.append(r.agglomerated[:, 0])
        outside.append(chain_case_validity(c, get_model(model), r, validity)["outside_validity"][:, 0])
    st_c = _st_c_vars(crits, 1, "case")
    ds = xr.Dataset(
        {
            **{k: (("case",), v[1][:, 0]) for k, v in st_c.items()},
            "st_c_outside_validity": (
                ("case",),
                _st_c_validity(cases, crits, model, p_gt, validity, "case")["st_c_outside_validity"][1][:, 0],
            ),
            "e_w": (("case", "stokes"), np.array(e_w)),
            "agglomerated": (("case", "stokes"), np.array(agg, np.int8)),
            "outside_validity": (("case", "stokes"), np.array(outside, np.int8)),
        },
        coords={
            "case": ("case", np.array([c.name for c in cases], dtype=object)),
            "case_label": ("case", np.array([c.label for c in cases], dtype=object)),
            "stokes": ("stokes", st),
            "wall": ("case", np.array([int(c.has_wall) for c in cases], np.int8)),
            "radius": ("case", np.array([c.bodies[0].radius for c in cases])),
            "reduced_radius": ("case", np.array([c.reduced_radius(0) for c in cases])),
            "reduced_mass": ("case", np.array([c.reduced_mass(0) for c in cases])),
            "x0": ("case", np.array([c.contacts[0].x0 for c in cases])),
            "viscosity": ("case", np.array([contact_values(c)["viscosity"][0] for c in cases])),
            "contact_dry_restitution": ("case", np.array([c.contacts[0].dry_restitution for c in cases])),
        },
        attrs={
            **cf_attrs(
                "sphere on a wetted wall beside two wetted spheres: e_w along St and St_c",
                f"chain study of {', '.join(c.name for c in cases)}, model {model}",
                study,
            ),
            "model": model,
            "p_gt_Pa": float(p_gt),
            "solver": get_model(model).solver,
            **validity.attrs(),
        },
    )
    return annotate(ds, "chain_pairs")


def striker_dataset(
    chains: Sequence[ChainCase],
    ratios: Sequence[float],
    model: str,
    p_gt: float,
    st_range,
    n_grid: int,
    rtol: float,
    study: str = "chains_striker",
    validity: ValidityThresholds = DEFAULT_THRESHOLDS,
) -> xr.Dataset:
    """Three-body chains whose striker radius is ``ratios`` times the targets'."""
    crits = [chain_critical_stokes(c, model, p_gt, st_range=tuple(st_range), n_grid=n_grid, rtol=rtol) for c in chains]
    seqs = [
        ", ".join(chain_sequence(c, model, p_gt, st_range=tuple(st_range), n_grid=n_grid, rtol=rtol)["sequence"])
        for c in chains
    ]
    ds = xr.Dataset(
        {
            **_st_c_vars(crits, 2, "radius_ratio"),
            **_st_c_validity(chains, crits, model, p_gt, validity, "radius_ratio"),
            "sequence": ("radius_ratio", np.array(seqs, dtype=object)),
        },
        coords={
            "radius_ratio": ("radius_ratio", np.asarray(ratios, float)),
            "contact": ("contact", np.array([1, 2], np.int32)),
            "contact_label": ("contact", np.array(["1-2", "2-3"], dtype=object)),
            "striker_mass": ("radius_ratio", np.array([c.bodies[0].mass for c in chains])),
            "reduced_mass_12": ("radius_ratio", np.array([c.reduced_mass(0) for c in chains])),
            "reduced_radius_12": ("radius_ratio", np.array([c.reduced_radius(0) for c in chains])),
            "target_radius": ((), chains[0].bodies[1].radius),
        },
        attrs={
            **cf_attrs(
                "three-body chains with a striker of another size: critical St per contact",
                f"striker radius ratios {list(ratios)}, model {model}",
                study,
            ),
            "model": model,
            "p_gt_Pa": float(p_gt),
            "solver": get_model(model).solver,
            **validity.attrs(),
        },
    )
    return annotate(ds, "chain_striker")


def chain_study_dataset(which: str, cfg, library, validity: ValidityThresholds = DEFAULT_THRESHOLDS) -> xr.Dataset:
    """The dataset of chain study ``which`` ("cradle", "wall", "striker" or "simultaneous") of a
    validated ``chains:`` section (:class:`cradle.config.chains.ChainSettings`); ``validity``: the
    thresholds of the config's ``validity:`` section (lanes along St and at each St_c)."""
    common = dict(model=cfg.model, p_gt=cfg.p_gt_Pa, st_range=list(cfg.st_range), n_grid=cfg.n_grid, rtol=cfg.rtol)
    if which == "cradle":
        base = library.case(cfg.cradle.case)
        return cradle_dataset([cradle_chain(base, n) for n in cfg.cradle.n_bodies], **common, validity=validity)
    if which == "wall":
        w = cfg.wall
        return pairs_dataset([library.case(w.case), chain_of(library.case(w.beside))], **common, validity=validity)
    if which == "simultaneous":
        s = cfg.simultaneous
        base = library.case(s.case)
        search = dict(get_solver(get_model(s.model).solver).critical_search)
        return cradle_dataset(
            [cradle_chain(base, n) for n in s.n_bodies],
            model=s.model,
            p_gt=cfg.p_gt_Pa,
            st_range=list(cfg.st_range),
            n_grid=int(search.get("n_grid", cfg.n_grid)),
            rtol=float(search.get("rtol", cfg.rtol)),
            study="chains_simultaneous",
            validity=validity,
        )
    if which == "striker":
        s = cfg.striker
        base = library.case(s.case)
        ratios = list(s.radius_ratios)
        return striker_dataset([striker_chain(base, r) for r in ratios], ratios, **common, validity=validity)
    raise ValueError(f"unknown chain study {which!r}")


__all__ = ["SEARCHED", "chain_study_dataset", "cradle_dataset", "pairs_dataset", "striker_dataset"]

"""Running a study: one job's Dataset (:func:`run_part`) and a whole study in one process
(:func:`run_study`), merged exactly as the workflow merges the parts of a split run.

The study was validated and planned by :mod:`cradle.config.study` (``Study.job_spec``); a job
spec is plain data, so a workflow job, a test and an API user run the same function.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from cradle.config.study import job_specs_of, library_from_spec, spec_digest
from cradle.io.datasets import (
    DIGEST_ATTR,
    THREE_BODY_FIELDS,
    TWO_BODY_FIELDS,
    build_dataset,
    flag_summary,
    merge_parts,
    open_dataset,
    write_dataset,
)
from cradle.physics.models import build_two_body_pair, get_model
from cradle.physics.parameters import Case, ThreeBodyCase
from cradle.physics.validity import ValidityThresholds
from cradle.progress import Progress, chunks, track
from cradle.runner.chain_study import run_chain_part
from cradle.solvers.collide import collide
from cradle.solvers.invariants import CHECK_FIELDS, check_fields
from cradle.solvers.registry import get_solver
from cradle.solvers.series import stokes_number


def case_stokes(case: Case, velocity) -> np.ndarray:
    """Stokes number (eq 1) of the 1-2 pair (three-body) or the pair (two-body) at striker speeds."""
    v = np.asarray(velocity, dtype=float)
    if isinstance(case, ThreeBodyCase):
        return stokes_number(case, v)
    return v / build_two_body_pair(case, get_model("current")).stokes_velocity


def _lanes(case, mname: str, solver: str, options, velocity: np.ndarray, p: float, xf, spec, names):
    """One (model, p_gt, x_f23) group of a job at some of its speeds: (per-lane values, flagged lanes, messages)."""
    model = get_model(mname)
    validity = ValidityThresholds(**spec.get("validity", {}))
    if isinstance(case, ThreeBodyCase):
        res = collide(
            case,
            model,
            velocity,
            p_gt=p,
            solver=solver,
            options=options,
            x_f23=xf,
            validity=validity,
            max_collisions=spec["max_collisions"],
            cascade_shortcut=spec["cascade_shortcut"],
        )
        values = {n: getattr(res, n) for n in names if n != "marginal" and n not in CHECK_FIELDS}
        values["marginal"] = np.zeros(velocity.size, np.int8) if res.marginal is None else res.marginal
        bad = (res.solver_status != 0) | (values["marginal"] != 0) | (check_fields(res)["invariant"] != 0)
    else:
        res = collide(case, model, velocity, p_gt=p, solver=solver, options=options, validity=validity)
        values = {
            "e_w": res.e_w,
            "separating_speed": res.separating_speed,
            "outcome": np.where(res.agglomerated, 0, 1).astype(np.int8),
            "criterion": res.criterion,
            "immediate": res.immediate,
            "rebound_gap": res.rebound_gap,
            "solver_status": res.status,
            "nfev": res.nfev,
            "marginal": np.asarray(res.diagnostics.get("marginal", np.zeros(velocity.size, bool))),
        }
        bad = (res.status != 0) | (values["marginal"] != 0) | (check_fields(res)["invariant"] != 0)
    values.update(check_fields(res))
    msgs = [] if get_solver(solver).exact else [m for m in res.messages if m]
    return values, np.asarray(bad), msgs


def run_part(spec: Mapping[str, Any]):
    """Compute one job of a study (``Study.job_spec``). Returns (Dataset, log lines)."""
    if spec["kind"] == "chain":
        return run_chain_part(spec)
    lib = library_from_spec(spec)
    case = lib.case(spec["case"])
    velocity = np.asarray(spec["velocity"], dtype=float)
    p_gt = np.asarray(spec["p_gt"], dtype=float)
    x_list = [None] if spec["x_f23"] is None else list(spec["x_f23"])
    models = list(spec["models"])
    shape = (1, len(models), p_gt.size) + ((len(x_list),) if spec["x_f23"] is not None else ()) + (velocity.size,)
    names = THREE_BODY_FIELDS if spec["kind"] == "three_body" else TWO_BODY_FIELDS
    fields = {n: None for n in names}
    log: list[str] = []
    groups = [(mi, pi, xi) for mi in range(len(models)) for pi in range(p_gt.size) for xi in range(len(x_list))]
    label = f"sweep {spec['study']} {case.name} p{spec['p_gt_block']}_v{spec['velocity_block']}"
    with Progress(label, len(groups) * velocity.size, "lanes") as progress:
        for mi, pi, xi in groups:
            mname, solver, p, xf = models[mi], spec["solvers"][mi], p_gt[pi], x_list[xi]
            options = get_solver(solver).study_options(spec)
            # lanes are independent: a slow solver runs in chunks, each reported as it ends
            pieces = [
                _lanes(case, mname, solver, options, velocity[sl], float(p), xf, spec, names)
                for sl in chunks(velocity.size, progress)
            ]
            values = {n: np.concatenate([np.asarray(piece[0][n]) for piece in pieces]) for n in pieces[0][0]}
            bad = np.concatenate([piece[1] for piece in pieces])
            msgs = [m for piece in pieces for m in piece[2]]
            idx = (0, mi, pi) + ((xi,) if spec["x_f23"] is not None else ()) + (slice(None),)
            for n, v in values.items():
                if fields[n] is None:
                    fields[n] = np.zeros(shape, dtype=v.dtype)
                fields[n][idx] = v
            where = f"model={mname} p_gt={p:g} Pa" + ("" if xf is None else f" x_f23={xf:g} m")
            n_marginal = int(np.sum(np.asarray(values["marginal"]) != 0))
            if n_marginal:
                log.append(
                    f"MARGINAL ({where}): {n_marginal} lanes decided within the integrator's "
                    "error of the agglomerate/separate boundary (flagged)"
                )
            if np.any(bad) and msgs:
                lanes = np.flatnonzero(bad)
                # ThreeBodyResult keeps messages of failed lanes only; TwoBodyResult one per lane.
                sel = msgs if isinstance(case, ThreeBodyCase) else [msgs[k] for k in lanes if k < len(msgs)]
                for m in sel[:20]:
                    log.append(f"solver message ({where}): {m}")
                if len(sel) > 20:
                    log.append(f"... {len(sel) - 20} more solver messages ({where})")
    ds = build_dataset(
        kind=spec["kind"],
        cases=[case],
        models=models,
        solvers=list(spec["solvers"]),
        p_gt=p_gt,
        velocity=velocity,
        stokes=case_stokes(case, velocity)[None, :],
        fields=fields,
        x_f23=None if spec["x_f23"] is None else np.asarray(spec["x_f23"], dtype=float),
        study=spec["study"],
        description=spec.get("description", ""),
        study_spec=None,
        history=f"part p{spec['p_gt_block']}_v{spec['velocity_block']} of case {case.name}",
    )
    ds.attrs[DIGEST_ATTR] = spec_digest(spec)
    summary = flag_summary(ds)
    head = (
        f"study {spec['study']}, case {case.name}, block p{spec['p_gt_block']}_v{spec['velocity_block']}: "
        f"{velocity.size} velocities x {p_gt.size} p_gt x {len(models)} models"
        + ("" if spec["x_f23"] is None else f" x {len(x_list)} x_f23")
    )
    return ds, [head] + summary + log


def run_study(study_spec: Mapping[str, Any], scratch_dir: str | Path):
    """Compute a whole study in this process (``Study.single_job``): every part as a sweep job
    computes it, each written to and read back from NetCDF in ``scratch_dir`` exactly as a
    part file of a split run, then merged as the aggregate merges them, so that one job and
    many give the same dataset. Returns (merged Dataset, the parts' log lines)."""
    parts, lines, digests = [], [], []
    for i, job in enumerate(track(job_specs_of(study_spec), f"study {study_spec['study']}", "parts")):
        ds, job_lines = run_part(job)
        path = write_dataset(ds, Path(scratch_dir) / f"part{i}.nc", spec=job, library=job["library"])
        parts.append(open_dataset(path))
        digests.append(spec_digest(job))
        lines += job_lines
    return merge_parts(parts, study_spec, digests), lines

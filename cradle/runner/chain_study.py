"""One job of a chain study (``studies:`` with chain cases): the chain under each model and p_gt
of the job at its striker speeds, through :func:`cradle.collide`, as a chain dataset
(:func:`cradle.io.chain_study.build_chain_dataset`). :func:`cradle.runner.study.run_part` calls it
for a job spec of kind ``chain``."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from cradle.config.study import library_from_spec, spec_digest
from cradle.io.chain_study import build_chain_dataset, chain_lane_values
from cradle.io.datasets import DIGEST_ATTR, flag_summary, study_attrs
from cradle.physics.chain import ChainCase
from cradle.physics.validity import ValidityThresholds
from cradle.progress import Progress, chunks
from cradle.solvers.collide import collide
from cradle.solvers.registry import get_solver

#: solver messages logged per (model, p_gt) group; the rest are counted
MAX_LOGGED_MESSAGES = 20


def run_chain_part(spec: Mapping[str, Any]):
    """Compute one job of a chain study (``Study.job_spec``). Returns (Dataset, log lines)."""
    case = library_from_spec(spec).case(spec["case"])
    if not isinstance(case, ChainCase):
        raise TypeError(f"case {spec['case']!r} is not a chain case")
    velocity = np.asarray(spec["velocity"], dtype=float)
    p_gt = np.asarray(spec["p_gt"], dtype=float)
    models = list(spec["models"])
    validity = ValidityThresholds(**spec.get("validity", {}))
    fields: dict[str, np.ndarray] = {}
    log: list[str] = []
    block = f"p{spec['p_gt_block']}_v{spec['velocity_block']}"
    with Progress(f"sweep {spec['study']} {case.name} {block}", len(models) * p_gt.size * velocity.size, "lanes") as pr:
        for mi, mname in enumerate(models):
            solver = spec["solvers"][mi]
            options = get_solver(solver).study_options(spec)
            # no max_collisions in the spec: the chain's own cap (per contact)
            cap = {} if spec["max_collisions"] is None else {"max_collisions": spec["max_collisions"]}
            for pi, p in enumerate(p_gt):
                results = [
                    collide(
                        case,
                        mname,
                        velocity[sl],
                        p_gt=float(p),
                        solver=solver,
                        options=options,
                        validity=validity,
                        **cap,
                        cascade_shortcut=spec["cascade_shortcut"],
                    )
                    for sl in chunks(velocity.size, pr)
                ]
                pieces = [chain_lane_values(r) for r in results]
                for name in pieces[0]:
                    values = np.concatenate([piece[name] for piece in pieces])
                    if name not in fields:
                        fields[name] = np.zeros((1, len(models), p_gt.size) + values.shape, dtype=values.dtype)
                    fields[name][0, mi, pi] = values
                messages = [m for r in results for m in r.messages if m]
                where = f"model={mname} p_gt={p:g} Pa"
                log += [f"solver message ({where}): {m}" for m in messages[:MAX_LOGGED_MESSAGES]]
                if len(messages) > MAX_LOGGED_MESSAGES:
                    log.append(f"... {len(messages) - MAX_LOGGED_MESSAGES} more solver messages ({where})")
    attrs = study_attrs("chain", spec["study"], spec.get("description", ""), None, f"part {block} of case {case.name}")
    ds = build_chain_dataset(case, models, list(spec["solvers"]), p_gt, velocity, fields, attrs)
    ds.attrs[DIGEST_ATTR] = spec_digest(spec)
    head = (
        f"study {spec['study']}, chain case {case.name} ({case.n_bodies} bodies), block {block}: "
        f"{velocity.size} velocities x {p_gt.size} p_gt x {len(models)} models"
    )
    return ds, [head] + flag_summary(ds) + log


__all__ = ["run_chain_part"]

"""Chains in words and tables: a case's summary, result rows, the chain study's tables."""

from __future__ import annotations

import math

from cradle.physics.chain import ChainCase
from cradle.solvers.base import CRITERION_NAMES, STATUS_NAMES
from cradle.solvers.chain_series import ChainResult


def chain_summary(case: ChainCase) -> str:
    """One line: the bodies and each contact's film and e_d."""
    bodies = ",".join("wall" if b.wall else f"{b.radius * 1e3:g}mm" for b in case.bodies)
    parts = []
    for lab, con in zip(case.contact_labels, case.contacts):
        if con.dry:
            parts.append(f"{lab} dry e_d={con.dry_restitution:g}")
        else:
            bridge = f"/{con.x_excess * 1e6:.6g}" if con.bridge else ""
            parts.append(f"{lab} {con.x0 * 1e6:g}{bridge} {con.oil.viscosity * 1e3:g}cP e_d={con.dry_restitution:g}")
    return f"{len(case.bodies)} ({bodies})  " + "; ".join(parts)


def chain_rows(case: ChainCase, res: ChainResult, p_gt) -> list[dict]:
    """One JSON-ready row per striker speed (the output of ``cradle collide`` on a chain)."""
    rows = []
    names = res.outcome_names
    parts = res.partitions
    for i in range(res.velocity.size):
        rows.append(dict(
            case=case.name, model=res.model, solver=res.solver, velocity=float(res.velocity[i]),
            p_gt=float(p_gt) if not hasattr(p_gt, "__len__") else float(p_gt[i]),
            contact=list(res.contact_labels), stokes=[_num(s) for s in res.stokes[i]],
            e_w=[float(e) for e in res.e_w[i]], agglomerated=[bool(a) for a in res.agglomerated[i]],
            partition=parts[i], outcome=names[i],
            final_velocities=[float(v) for v in res.final_velocities[i]],
            first_criterion=[CRITERION_NAMES[c] for c in res.first_criterion[i]],
            n_collisions=int(res.n_collisions[i]), capped=bool(res.capped[i]), shortcut=bool(res.shortcut[i]),
            energy_ratio=float(res.energy_ratio[i]), valid=bool(res.valid[i]),
            status=STATUS_NAMES[res.solver_status[i]],
        ))
    return rows


def _num(x) -> float | None:
    x = float(x)
    return None if not math.isfinite(x) else x


__all__ = ["chain_summary", "chain_rows"]

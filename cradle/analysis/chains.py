"""Outcomes of chains along St: critical Stokes numbers per contact and the partition sequence.

The St axis of a chain is the Stokes number of its first wetted contact (the striker's, unless
that one is dry) at the striker speed v0; a contact's own St at v0 is m~_c v0 / (6 pi mu_c a~_c^2).
The outcome code of a lane is the set of agglomerated contacts as bits (contact c: bit c), so
the bracketing and refinement of :mod:`cradle.analysis.transitions` apply unchanged.
"""

from __future__ import annotations

import math

import numpy as np

from cradle.analysis.transitions import ST_SEARCH_LIMITS, extended_departures, trace_rows
from cradle.errors import CradleInputError
from cradle.physics.chain import ChainCase, partition_label
from cradle.physics.constants import P_GT_DEFAULT
from cradle.physics.models import Model, get_model
from cradle.solvers.chain_series import chain_series


def reference_contact(case: ChainCase) -> int:
    """The contact whose St is the chain's St axis: the first wetted one."""
    for c, con in enumerate(case.contacts):
        if not con.dry:
            return c
    raise CradleInputError(f"cases.chains.{case.name}.contacts", "every contact is dry: there is no Stokes number")


def chain_evaluator(
    case: ChainCase, model: Model | str = "current", p_gt=P_GT_DEFAULT, max_collisions: int | None = None
):
    """St (of the reference contact) -> bits of the agglomerated contacts (int64)."""
    model = get_model(model) if isinstance(model, str) else model
    K = case.stokes_velocity(reference_contact(case))

    def evaluate(st, rows=None):
        res = chain_series(case, model, np.asarray(st, dtype=float) * K, p_gt=p_gt, max_collisions=max_collisions)
        return res.outcome

    return evaluate


def contact_separated(c: int):
    """Outcome bits -> whether contact ``c`` is no longer agglomerated."""
    return lambda codes: (np.asarray(codes) >> c) & 1 == 0


def chain_critical_stokes(
    case: ChainCase,
    model: Model | str = "current",
    p_gt=P_GT_DEFAULT,
    st_range: tuple[float, float] = (1e-2, 1e3),
    n_grid: int = 400,
    rtol: float = 1e-10,
    st_limits: tuple[float, float] = ST_SEARCH_LIMITS,
) -> dict:
    """Per contact, the first striker speed at which it is no longer agglomerated.

    Returns lists over the contacts: ``contact`` (labels), ``st_c`` (the contact's own St at that
    speed), ``st_c_reference`` (the chain's St axis there), ``velocity_c`` (m/s), ``searched``
    ("bracketed", "below", "above": NaN unless bracketed), and ``reference_contact``."""
    ref = reference_contact(case)
    ev = chain_evaluator(case, model, p_gt)
    conds = [contact_separated(c) for c in range(len(case.contacts))]
    found, limits = extended_departures(lambda st, rows: ev(st), conds, st_range, n_grid, rtol, st_limits)
    K_ref = case.stokes_velocity(ref)
    out: dict = {
        "contact": list(case.contact_labels),
        "reference_contact": case.contact_labels[ref],
        "st_limits": limits,
        "st_c": [],
        "st_c_reference": [],
        "velocity_c": [],
        "searched": [],
    }
    for c, (s, where) in enumerate(found):
        v = s * K_ref
        out["st_c_reference"].append(s)
        out["velocity_c"].append(v)
        out["st_c"].append(v / case.stokes_velocity(c) if not case.contacts[c].dry else math.nan)
        out["searched"].append(where)
    return out


def chain_sequence(
    case: ChainCase,
    model: Model | str = "current",
    p_gt=P_GT_DEFAULT,
    st_range: tuple[float, float] = (1e-2, 1e3),
    n_grid: int = 400,
    rtol: float = 1e-8,
) -> dict:
    """The partitions along the St axis: ``first`` (at st_range[0]), ``changes`` [(St, partition
    after)], ``sequence`` (the partitions in order)."""
    ev = chain_evaluator(case, model, p_gt)
    first, found = trace_rows(lambda st, rows: ev(st), 1, st_range[0], st_range[1], n_grid=n_grid, rtol=rtol, n_inner=1)
    nc = len(case.contacts)

    def name(code: int) -> str:
        return partition_label(case.body_labels, [(int(code) >> c) & 1 == 1 for c in range(nc)])

    changes = [(t.stokes, name(t.after)) for t in found[0]]
    return {
        "first": name(int(first[0])),
        "changes": changes,
        "sequence": [name(int(first[0]))] + [p for _, p in changes],
    }


def outside_stokes(st: np.ndarray, bits: np.ndarray) -> list[tuple[float, float, int]]:
    """The runs of grid points along St whose lanes are outside validity (``bits`` per St point, or
    per St point and contact): (first St, last St, the bits of the run, OR over its points)."""
    b = np.asarray(bits, dtype=int)
    if b.ndim > 1:
        b = np.bitwise_or.reduce(np.where(b > 0, b, 0), axis=-1)
    runs, start = [], None
    for j in range(b.size + 1):
        on = j < b.size and b[j] != 0
        if on and start is None:
            start = j
        elif not on and start is not None:
            runs.append((float(st[start]), float(st[j - 1]), int(np.bitwise_or.reduce(b[start:j]))))
            start = None
    return runs


__all__ = [
    "chain_critical_stokes",
    "chain_evaluator",
    "chain_sequence",
    "contact_separated",
    "outside_stokes",
    "reference_contact",
]

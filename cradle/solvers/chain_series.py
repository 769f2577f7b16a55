"""The series model on a chain of N bodies (docs/chains.md).

Bodies 1 ... N start at (v0, 0, ..., 0). Sweeps from the striker's end collide each approaching
neighbour pair in turn (each repeat of a pair is the two-body problem of that contact from its
x0 to its x_f); sweeps repeat until one collides nothing. A contact is agglomerated when its
last collision ended in agglomeration; its bodies then move together until a neighbour's
collision drives them into each other again (they can never be pulled apart: a body slows only
by hitting its right neighbour and speeds up only by being hit from the left), which starts a
fresh collision of that contact, as in the paper's three-body series. The bookkeeping and the
exact cascade shortcut are :mod:`cradle.solvers.closed_form.chain_kernel`; the closed form runs the whole
series of each lane compiled, other two-body solvers one pair collision per call
(:func:`chain_by_pairs`).

Outcome per contact: agglomerated or separated and e_w = (v_{i+1} - v_i)/v0 (0 when
agglomerated; against the wall v_{N} = 0); the chain's outcome is its partition into clusters
(``12|3|45``), for three bodies named FA (``123``), NC (``12|3``), RNC (``1|23``), FS (``1|2|3``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from cradle.errors import CradleInputError
from cradle.physics.chain import ChainCase, partition_label
from cradle.physics.constants import P_GT_DEFAULT
from cradle.physics.models import Model, criteria_for, get_model
from cradle.physics.parameters import OUTCOME_NAMES
from cradle.solvers.base import STATUS_CODE
from cradle.solvers.closed_form.chain_kernel import (
    CAP_AGGLOMERATIONS,
    I_CAPPED,
    I_NCOLL,
    I_SHORTCUT,
    N_ISTATE,
    apply_collision,
    bound_after_shortcut,
    chain_lanes,
    lane_summaries,
    next_contact,
    record_approach,
    start_lane,
)
from cradle.solvers.invariants import ROUNDOFF
from cradle.solvers.registry import SOLVERS, chain_refusal, check_solver, check_velocities, get_solver, solve_pair

#: Three-body partitions by the paper's names.
THREE_BODY_PARTITIONS = {"123": "FA", "12|3": "NC", "1|23": "RNC", "1|2|3": "FS"}
#: Relative tolerance of the momentum and energy checks of a lane.
BALANCE_RTOL = 1e-10


@dataclass
class ChainResult:
    """Per striker speed: each contact's St, e_w and state, the partition, diagnostics."""

    case: str
    body_labels: tuple[str, ...]
    contact_labels: tuple[str, ...]
    masses: np.ndarray  # (N,), kg (inf: the wall)
    velocity: np.ndarray  # striker impact speed v0, m/s
    stokes: np.ndarray  # (n, C): St of each contact at v0, m~ v0 / (6 pi mu a~^2) (inf: dry)
    e_w: np.ndarray  # (n, C): (v_{i+1} - v_i) / v0, 0 when agglomerated
    agglomerated: np.ndarray  # (n, C) bool
    final_velocities: np.ndarray  # (n, N), m/s
    n_collisions: np.ndarray
    capped: np.ndarray  # bool: the lane hit a collision cap (messages say which and why)
    shortcut: np.ndarray  # bool: ended through the exact cascade shortcut
    first_criterion: np.ndarray  # (n, C) int8 code into cradle.solvers.base.CRITERION_NAMES
    n_rebounds: np.ndarray  # (n, C)
    solver_status: np.ndarray  # int8: worst over the lane's pair collisions
    nfev: np.ndarray
    energy_ratio: np.ndarray  # final / initial kinetic energy
    valid: np.ndarray  # bool: finite, energy not risen, momentum conserved (but against a wall), not capped;
    # with one contact also e_w <= e_d
    solver: str = "closed_form"
    model: str = "current"
    messages: list[str] = field(default_factory=list)
    # (n, C) m/s: each contact's first and largest relative approach speed (NaN: never approached;
    # after the cascade shortcut the largest is a bound, chain_kernel); None where not recorded
    approach_first: np.ndarray | None = None
    approach_max: np.ndarray | None = None
    diagnostics: dict = field(default_factory=dict)  # the validity checks (cradle.solvers.collide)

    @property
    def outcome(self) -> np.ndarray:
        """Bit c set where contact c is agglomerated (int64): the partition as a number."""
        bits = 1 << np.arange(self.agglomerated.shape[1], dtype=np.int64)
        return (self.agglomerated.astype(np.int64) * bits).sum(axis=1)

    @property
    def partitions(self) -> list[str]:
        return [partition_label(self.body_labels, a) for a in self.agglomerated]

    @property
    def outcome_names(self) -> list[str]:
        """The partition; for three spheres the paper's FA, NC, RNC or FS."""
        parts = self.partitions
        if self.body_labels == ("1", "2", "3"):
            return [THREE_BODY_PARTITIONS[p] for p in parts]
        return parts

    @property
    def three_body_outcome(self) -> np.ndarray:
        """int8 code into OUTCOME_NAMES (three bodies only)."""
        if len(self.contact_labels) != 2:
            raise CradleInputError("case", f"{self.case!r} has {len(self.body_labels)} bodies, not three")
        return np.array([OUTCOME_NAMES.index(THREE_BODY_PARTITIONS[p]) for p in self.partitions], np.int8)


def chain_by_pairs(
    pairs, criteria, v0, masses, wall_last, p_gt, max_collisions, cascade_shortcut, solver, options
) -> dict[str, np.ndarray]:
    """The chain series with any two-body solver: one pair collision per call, lane by lane,
    with the bookkeeping of :mod:`cradle.solvers.closed_form.chain_kernel`. Per-lane arrays by name and
    ``messages`` (the solver's notes on collisions that did not end ok)."""
    m = np.asarray(masses, dtype=float)
    n, nc = v0.size, m.size - 1
    out = dict(
        final_velocities=np.empty((n, nc + 1)),
        agglomerated=np.empty((n, nc), np.bool_),
        first_criterion=np.zeros((n, nc), np.int8),
        n_rebounds=np.zeros((n, nc), np.int32),
        n_collisions=np.empty(n, np.int64),
        capped=np.empty(n, np.bool_),
        cap_reason=np.zeros(n, np.int8),
        shortcut=np.empty(n, np.bool_),
        solver_status=np.zeros(n, np.int8),
        nfev=np.zeros(n, np.int64),
        approach_first=np.empty((n, nc)),
        approach_max=np.empty((n, nc)),
    )
    messages: list[str] = []
    per_lane = np.ndim(p_gt) > 0
    work = np.empty((1, nc + 1))
    for i in range(n):
        vel, agg, known = np.empty(nc + 1), np.empty(nc, np.bool_), np.empty(nc)
        ist = np.zeros(N_ISTATE, np.int64)
        out["approach_first"][i] = out["approach_max"][i] = np.nan
        first = np.full(nc, -1)
        start_lane(float(v0[i]), vel, agg, known, ist)
        crit_i = [
            c if (pair is None or not per_lane or c.p_gt is None) else _with_p_gt(c, c.p_gt[i])
            for pair, c in zip(pairs, criteria)
        ]
        while True:
            k = next_contact(
                m, bool(wall_last), int(max_collisions), bool(cascade_shortcut), vel, agg, known, ist, work
            )
            if k < 0:
                break
            rel = float(vel[k] - vel[k + 1])
            record_approach(k, rel, out["approach_first"][i], out["approach_max"][i])
            if pairs[k] is None:  # dry: instantaneous, restitution e_d
                sep, a, code = float(criteria[k]) * rel, False, 0
                out["n_rebounds"][i, k] += 1
            elif rel <= known[k]:  # agglomerated before at a speed >= rel (chain_kernel)
                sep, a, code = 0.0, True, 0
            else:
                res = solve_pair(pairs[k], crit_i[k], np.array([rel]), solver=solver, options=options, final_gap=False)
                sep, a, code = float(res.separating_speed[0]), bool(res.agglomerated[0]), int(res.criterion[0])
                out["n_rebounds"][i, k] += int(np.isfinite(res.rebound_gap[0]))
                out["solver_status"][i] = max(out["solver_status"][i], int(res.status[0]))
                out["nfev"][i] += int(res.nfev[0])
                if res.status[0] != STATUS_CODE["ok"] and res.messages:
                    messages.append(f"v0={v0[i]:.6g} m/s, contact {k}: {res.messages[0]}")
            if first[k] < 0:
                first[k] = code
            apply_collision(k, rel, sep, a, m, bool(wall_last), vel, agg, known, ist)
        bound_after_shortcut(agg, ist, work[-1], out["approach_max"][i])
        out["final_velocities"][i] = vel
        out["agglomerated"][i] = agg
        out["first_criterion"][i] = np.maximum(first, 0)
        out["n_collisions"][i] = ist[I_NCOLL]
        out["capped"][i] = ist[I_CAPPED] != 0
        out["cap_reason"][i] = ist[I_CAPPED]
        out["shortcut"][i] = ist[I_SHORTCUT] != 0
    out["messages"] = messages
    return out


def chain_single_contact(
    pairs, criteria, v0, masses, wall_last, p_gt, max_collisions, cascade_shortcut, solver, options
) -> dict[str, np.ndarray]:
    """A two-body solver without a series model (formal EHD) on a chain of one contact: two
    spheres of any sizes and materials, or a sphere on a wall (one pair collision per speed)."""
    if len(pairs) != 1:
        raise CradleInputError(
            "case",
            f"solver {solver!r} runs on chains of one contact only (two spheres or a "
            f"sphere on a wall), not on {len(pairs) + 1} bodies: it has no series model",
        )
    return chain_by_pairs(
        pairs, criteria, v0, masses, wall_last, p_gt, max_collisions, cascade_shortcut, solver, options
    )


def _with_p_gt(crit, p):
    return replace(crit, p_gt=float(p))


def chain_compiled(
    pairs, criteria, v0, masses, wall_last, p_gt, max_collisions, cascade_shortcut, solver, options
) -> dict[str, np.ndarray]:
    """The chain series with the compiled closed form (it takes no options)."""
    if options is not None:
        raise CradleInputError("options", "the closed-form solver takes no options (it is exact in the gap)")
    return chain_lanes(pairs, criteria, v0, masses, wall_last, p_gt, max_collisions, cascade_shortcut)


#: Solved collisions per contact before a lane is capped (agglomerations decided without a solve
#: have a cap ``DECIDED_CAP_FACTOR`` times larger: a cluster with a light sphere between heavy ones
#: or against a wall equalises its velocities only geometrically, docs/chains.md).
MAX_COLLISIONS_PER_CONTACT = 2500


def default_max_collisions(n_bodies: int) -> int:
    """The collision cap of a chain: ``MAX_COLLISIONS_PER_CONTACT`` per contact."""
    return MAX_COLLISIONS_PER_CONTACT * (n_bodies - 1)


def chain_series(
    case: ChainCase,
    model: Model | str,
    velocities,
    p_gt=P_GT_DEFAULT,
    solver: str | None = None,
    options=None,
    max_collisions: int | None = None,
    cascade_shortcut: bool = True,
    **unknown,
) -> ChainResult:
    """The series model of chain ``case`` under ``model`` at striker speeds ``velocities`` (m/s).

    ``p_gt`` (Pa, absolute): a scalar or one per speed, for every contact.
    """
    if unknown:
        raise CradleInputError(
            sorted(unknown)[0],
            "not an option of the chain series model (it takes options, max_collisions and cascade_shortcut)",
        )
    if not isinstance(case, ChainCase):
        raise CradleInputError("case", f"not a chain case: {case!r}")
    model = get_model(model) if isinstance(model, str) else model
    solver = check_solver(model, solver)
    entry = get_solver(solver)
    if entry.chain is None:
        raise CradleInputError(
            "model",
            f"model {model.name!r} (solver {solver!r}) has no series model on chains; "
            f"chains run with solvers {', '.join(n for n, e in _chain_solvers())}",
        )
    why = chain_refusal(solver, len(case.contacts), case.first_dry_contact)
    if why is not None:  # the rule the config applies to a chain study (cradle.config.study)
        raise CradleInputError("model", f"model {model.name!r} (solver {solver!r}) {why}; case {case.name!r}")
    v0 = check_velocities(velocities, "striker impact speeds")
    max_collisions = default_max_collisions(case.n_bodies) if max_collisions is None else int(max_collisions)
    if max_collisions < 2:
        raise CradleInputError("max_collisions", f"must be >= 2, got {max_collisions!r}")
    if np.ndim(p_gt) > 0:
        p_gt = np.ascontiguousarray(np.broadcast_to(np.asarray(p_gt, dtype=float), v0.shape))
    pairs = case.pairs(model)
    criteria = [
        con.dry_restitution if pair is None else criteria_for(pair, model, p_gt)
        for pair, con in zip(pairs, case.contacts)
    ]
    gt = next((c.p_gt for c in criteria if not isinstance(c, float)), None)
    out = entry.function("chain")(
        pairs, criteria, v0, case.masses, case.has_wall, gt, max_collisions, bool(cascade_shortcut), solver, options
    )
    messages = out.pop("messages", [])
    reasons = out.pop("cap_reason", out["capped"].astype(np.int8))
    messages += [
        _cap_message(case, float(v0[i]), int(reasons[i]), int(out["n_collisions"][i])) for i in np.flatnonzero(reasons)
    ]
    return _result(case, model, solver, v0, out, messages)


def _cap_message(case: ChainCase, v0: float, reason: int, n_collisions: int) -> str:
    """Why a lane stopped at the collision cap (docs/chains.md, the collision cap)."""
    head = f"v0={v0:.6g} m/s: stopped at the collision cap after {n_collisions} collisions, flagged, not valid: "
    if reason == CAP_AGGLOMERATIONS:
        return head + (
            "an agglomerated cluster whose velocities equalise only geometrically (pairwise "
            "agglomerations through a light sphere between heavy ones or against a wall)"
        )
    if any(con.dry for con in case.contacts):
        return head + (
            "an inelastic collapse: a dry contact rebounds without end at geometrically falling "
            "speeds (infinitely many collisions in a finite time), which the series model cannot end"
        )
    return head + "rebounds without end (films that dissipate little per collision)"


def _chain_solvers():
    return [(n, e) for n, e in SOLVERS.items() if e.chain is not None]


def _result(case: ChainCase, model: Model, solver: str, v0: np.ndarray, out: dict, messages: list) -> ChainResult:
    m = np.asarray(case.masses, dtype=float)
    vel = out["final_velocities"]
    agg = out["agglomerated"]
    K = np.array([case.stokes_velocity(c) for c in range(len(case.contacts))])
    blocked = out["capped"] | (out["solver_status"] != STATUS_CODE["ok"])
    e_w, stokes, ratio, valid = lane_summaries(vel, agg, v0, m, K, case.has_wall, blocked, BALANCE_RTOL)
    if len(case.contacts) == 1:
        # one contact (two spheres, a sphere on a wall): its e_w is the pair's, bounded by e_d as a
        # two-body collision's (beyond roundoff); with more contacts a contact's e_w has no such bound
        e_d = case.contacts[0].dry_restitution
        above = e_w[:, 0] > e_d * (1.0 + ROUNDOFF)
        if above.any():
            valid = valid & ~above
            messages = messages + [
                f"v0={v:.6g} m/s: e_w = {e:.6g} above e_d = {e_d:g}, flagged, not valid"
                for v, e in zip(v0[above], e_w[above, 0], strict=True)
            ]
    return ChainResult(
        case=case.name,
        body_labels=case.body_labels,
        contact_labels=case.contact_labels,
        masses=m,
        velocity=v0,
        stokes=stokes,
        e_w=e_w,
        agglomerated=agg,
        final_velocities=vel,
        n_collisions=out["n_collisions"],
        capped=out["capped"],
        shortcut=out["shortcut"],
        first_criterion=out["first_criterion"],
        n_rebounds=out["n_rebounds"],
        solver_status=out["solver_status"],
        nfev=out["nfev"],
        energy_ratio=ratio,
        valid=valid,
        solver=solver,
        model=model.name,
        messages=messages,
        approach_first=out.get("approach_first"),
        approach_max=out.get("approach_max"),
    )


__all__ = [
    "THREE_BODY_PARTITIONS",
    "ChainResult",
    "chain_by_pairs",
    "chain_compiled",
    "chain_series",
    "chain_single_contact",
]

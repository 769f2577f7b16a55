"""Uncertainty of the regime map: which predicted outcomes survive the input ranges.

A study gives some inputs of a three-body case a range (an *input box*). For
each case and striker speed this module finds the set of outcomes the series
model gives anywhere in the box. A speed at which one outcome holds over the
whole box is *robust*; the others are *ambiguous*, with the outcomes they can
take.

Inputs that may carry a range (config keys, units in the key name, as in
``config/cases.yaml``): ``x0_12_um``, ``x0_23_um``, ``x_excess_23_um`` or
``bridge_height_um`` (eq 8; the case must give h), ``p_gt_Pa``,
``dry_restitution``, ``viscosity_cP``. A range is ``{lower, upper}``,
``{relative}`` (nominal times 1 -/+ r), ``{minus, plus}`` (nominal -/+ an
amount in the key's unit) or a mix of one lower and one upper form. The lower
bound of a film thickness may be ``roughness``: the film must stay thicker
than x_b (``ThreeBodyCase`` validates x0 > x_b), so ``roughness`` means
x_b (1 + ``ROUGHNESS_APPROACH``), the bound approached, not reached.
The paper's defaults (section 2.2 and 3.4): x_0,2-3 from x_b to its value
+ 10 um (``X0_23_MEASUREMENT_ERROR``), p_gt over ``P_GT_RANGE``.

Perturbed cases are built with ``dataclasses.replace`` on the frozen case,
material and oil, so every box point is validated like a config case. With
x_excess,2-3 given directly (Table 2) it stays fixed while x_0,2-3 varies;
with a bridge height h it is recomputed from eq 8 at every box point.

The St axis is the nominal case's 1-2 Stokes number, St = v0 / K_nominal
(eq 1): a box point is evaluated at the same striker speed v0, so a viscosity
range moves the point's own St but not the axis.

Method (how the outcome set is found, not only at the corners)
--------------------------------------------------------------
1. *Sampling.* A tensor grid of ``samples`` points per input (end points
   included, so every corner and every edge of the box is traced at that
   density), plus the nominal point and the one-at-a-time bounds (each input
   at its lower and upper value, the others nominal).
2. *Exact outcome partition per point.* For each point, the outcomes along a
   log St grid of ``n_stokes`` values over ``st_range``; every change of
   outcome between grid values is located by vectorised k-section (``k``
   interior points per bracket per round; all brackets of all points in one
   model call per round) to ``rtol`` relative in St. k-section also resolves
   any further changes it meets inside a bracket that changes (a window next
   to a transition is found when one of its k points lands in it); a window
   inside a grid cell whose two ends agree is not seen by that point, only
   by neighbouring box points where it is wider.
3. *Band.* The outcome set at St is the union over all evaluated points of
   their outcome at St; it changes only at a transition of some point, so the
   segments between changes are exact for the evaluated set.
4. *Edge refinement.* Every band edge is the extreme (lowest start or highest
   end of some outcome) of a transition over the evaluated points. Around the
   point that sets it a compass search is run: the neighbours at half the grid
   spacing (3^d stencil for d <= 3 inputs, else +/- along each input), then a
   quarter, ..., for ``refine_levels`` levels; each neighbour gets a full
   partition (2.) and joins the set. The band can only grow, and every
   outcome it holds is realised at a stored, evaluated input point.
5. *Check.* ``n_check`` quasi-random (Halton, deterministic) interior points are
   then evaluated; the fraction of the St axis (log measure) at which they add
   an outcome the band did not have is stored as ``check_added_fraction`` (and
   warned about when > 0); their outcomes are kept in the band.

What this guarantees: every reported outcome occurs at an evaluated point
(no false outcomes). An outcome is missed only where it lives in a part of
the box that holds no grid, refinement or check point (narrower than one grid
cell) or in an St window narrower than the k-section resolves, and a band
edge can be off by the variation of the transition within
grid spacing / 2**refine_levels of the point found. The grid spacing, levels
and check result are stored in the dataset, so a reader can judge both.

Performance: the closed-form series is vectorised over speeds and over p_gt
(``cradle.solvers.series.series(p_gt=array)``), so p_gt never adds model calls; every
other input needs its own pair objects (``models.build_pairs``), and the
evaluator groups the lanes of each call by those inputs.
"""

from __future__ import annotations

import dataclasses
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from cradle.physics.constants import P_GT_DEFAULT, P_GT_RANGE, X0_23_MEASUREMENT_ERROR
from cradle.physics.lubrication import excess_thickness
from cradle.physics.models import Model, build_pairs
from cradle.physics.parameters import OUTCOME_NAMES, ThreeBodyCase
from cradle.progress import track
from cradle.solvers.series import series

#: CF flag masks of an outcome set: bit i is outcome OUTCOME_NAMES[i].
OUTCOME_FLAG_MASKS = tuple(1 << i for i in range(len(OUTCOME_NAMES)))


#: Config key -> (what it perturbs, SI factor, unit of the key, long name).
INPUTS: dict[str, tuple[str, float, str, str]] = {
    "x0_12_um": ("x0_12", 1e-6, "m", "initial 1-2 film thickness x_0,1-2"),
    "x0_23_um": ("x0_23", 1e-6, "m", "initial 2-3 film thickness x_0,2-3"),
    "x_excess_23_um": ("x_excess_23", 1e-6, "m", "final 2-3 film thickness x_excess,2-3"),
    "bridge_height_um": ("bridge_height", 1e-6, "m", "2-3 bridge height h (eq 8)"),
    "p_gt_Pa": ("p_gt", 1.0, "Pa", "glass-transition pressure p_gt"),
    "dry_restitution": ("dry_restitution", 1.0, "1", "dry restitution coefficient e_d"),
    "viscosity_cP": ("viscosity", 1e-3, "Pa s", "oil viscosity mu"),
}

#: Film-thickness inputs whose lower bound may be the keyword "roughness".
FILM_INPUTS = ("x0_12_um", "x0_23_um")


#: The paper's input ranges for the Table 2 cases (sections 2.2 and 3.4).
PAPER_INPUTS = {
    "x0_23_um": {"lower": "roughness", "plus": X0_23_MEASUREMENT_ERROR * 1e6},
    "p_gt_Pa": {"lower": P_GT_RANGE[0], "upper": P_GT_RANGE[1]},
}


# --------------------------------------------------------------------------- input box


@dataclass(frozen=True)
class InputRange:
    """One uncertain input of one case: SI bounds and nominal value."""

    key: str  # config key, e.g. "x0_23_um"
    lower: float  # SI
    upper: float  # SI
    nominal: float  # SI
    samples: int
    spacing: str = "linear"  # "linear" | "log"

    @property
    def name(self) -> str:
        return INPUTS[self.key][0]

    @property
    def units(self) -> str:
        return INPUTS[self.key][2]

    def grid(self, n: int | None = None) -> np.ndarray:
        n = self.samples if n is None else n
        if self.spacing == "log":
            return np.geomspace(self.lower, self.upper, n)
        return np.linspace(self.lower, self.upper, n)

    def to_unit(self, u):
        """Physical value at normalised coordinate u in [0, 1]."""
        u = np.asarray(u, dtype=float)
        if self.spacing == "log":
            return self.lower * (self.upper / self.lower) ** u
        return self.lower + (self.upper - self.lower) * u

    def from_unit(self, x):
        x = np.asarray(x, dtype=float)
        if self.spacing == "log":
            return np.log(x / self.lower) / np.log(self.upper / self.lower)
        return (x - self.lower) / (self.upper - self.lower)


def perturbed_case(case: ThreeBodyCase, values: Mapping[str, float]) -> ThreeBodyCase:
    """``case`` with inputs replaced by SI ``values`` (keyed by config key; p_gt ignored).

    The frozen dataclasses re-validate in ``__post_init__``, so a box point
    outside the physical range raises ``CradleInputError`` naming the field.
    """
    mat_changes = {}
    if "dry_restitution" in values:
        mat_changes["dry_restitution"] = float(values["dry_restitution"])
    oil_changes = {}
    if "viscosity_cP" in values:
        oil_changes["viscosity"] = float(values["viscosity_cP"])
    material = dataclasses.replace(case.material, **mat_changes) if mat_changes else case.material
    oil = dataclasses.replace(case.oil, **oil_changes) if oil_changes else case.oil
    changes: dict[str, Any] = {"material": material, "oil": oil}
    for key in ("x0_12_um", "x0_23_um", "x_excess_23_um"):
        if key in values:
            changes[INPUTS[key][0]] = float(values[key])
    if case.bridge_height is not None:
        h = float(values.get("bridge_height_um", case.bridge_height))
        x0_23 = changes.get("x0_23", case.x0_23)
        changes["bridge_height"] = h
        changes["x_excess_23"] = float(excess_thickness(h, material.radius, x0_23))
    return dataclasses.replace(case, **changes)


# --------------------------------------------------------------------------- evaluators

#: evaluate(st_nominal (n,), theta (n, d) SI values) -> outcome codes (n,) int
Evaluator = Callable[[np.ndarray, np.ndarray], np.ndarray]


class ModelEvaluator:
    """Outcome of the series model at (nominal St, box point) lanes.

    p_gt (if uncertain) is passed per lane; the other inputs group the lanes,
    one set of pairs (cached) and one ``series`` call per group.
    """

    def __init__(self, case: ThreeBodyCase, model: Model, ranges: Sequence[InputRange], p_gt_nominal: float):
        self.case = case
        self.model = model
        self.ranges = tuple(ranges)
        self.keys = tuple(r.key for r in ranges)
        self.p_gt_nominal = p_gt_nominal
        self.p_col = self.keys.index("p_gt_Pa") if "p_gt_Pa" in self.keys else None
        self.group_cols = [i for i, k in enumerate(self.keys) if k != "p_gt_Pa"]
        self.stokes_velocity = build_pairs(case, model)[0].stokes_velocity  # K of the nominal case
        self._pairs: dict[tuple, tuple] = {}
        self.calls = 0
        self.lanes = 0
        self.capped = 0

    def pairs_for(self, values: tuple[float, ...]):
        if values not in self._pairs:
            pc = perturbed_case(self.case, {self.keys[c]: v for c, v in zip(self.group_cols, values)})
            self._pairs[values] = (build_pairs(pc, self.model), pc.particle_masses)
        return self._pairs[values]

    def __call__(self, st: np.ndarray, theta: np.ndarray) -> np.ndarray:
        st = np.asarray(st, dtype=float)
        theta = np.asarray(theta, dtype=float).reshape(st.size, len(self.keys))
        v0 = st * self.stokes_velocity
        out = np.empty(st.size, np.int8)
        if self.group_cols:
            gvals, inverse = np.unique(theta[:, self.group_cols], axis=0, return_inverse=True)
            inverse = inverse.ravel()
        else:
            gvals, inverse = np.zeros((1, 0)), np.zeros(st.size, int)
        for g, vals in enumerate(gvals):
            lanes = np.flatnonzero(inverse == g)
            (p12, p23), masses = self.pairs_for(tuple(float(x) for x in vals))
            p_gt = theta[lanes, self.p_col] if self.p_col is not None else self.p_gt_nominal
            res = series(p12, p23, self.model, v0[lanes], p_gt=p_gt, masses=masses)
            out[lanes] = res.outcome
            self.calls += 1
            self.lanes += lanes.size
            self.capped += int(np.count_nonzero(res.capped))
        return out


# --------------------------------------------------------------------------- partitions


@dataclass
class Partitions:
    """Outcome along St for each of m box points: first code, then transitions."""

    theta: np.ndarray  # (m, d) SI
    first: np.ndarray  # (m,) outcome code at st_range[0]
    sample: np.ndarray  # (t,) point index of each transition, sorted by (sample, st)
    st: np.ndarray  # (t,) transition St (geometric middle of its final bracket)
    before: np.ndarray  # (t,)
    after: np.ndarray  # (t,)
    max_width: float = 0.0  # largest relative bracket width left (> rtol only if rounds ran out)

    @property
    def m(self) -> int:
        return self.theta.shape[0]

    def of(self, i: int):
        sel = self.sample == i
        return self.st[sel], self.before[sel], self.after[sel]

    def sequence(self, i: int) -> tuple[str, ...]:
        _, _, after = self.of(i)
        return tuple(OUTCOME_NAMES[c] for c in np.concatenate([[self.first[i]], after]))

    def transitions_text(self, i: int) -> str:
        st, before, after = self.of(i)
        return "; ".join(f"{OUTCOME_NAMES[b]}>{OUTCOME_NAMES[a]}@{s:.6g}" for s, b, a in zip(st, before, after))

    def codes_at(self, st_points: np.ndarray) -> np.ndarray:
        """(m, n) outcome codes of every point at St values ``st_points`` (from the transitions)."""
        st_points = np.asarray(st_points, dtype=float)
        out = np.empty((self.m, st_points.size), np.int8)
        starts = np.searchsorted(self.sample, np.arange(self.m + 1))
        for i in range(self.m):
            a, b = starts[i], starts[i + 1]
            idx = np.searchsorted(self.st[a:b], st_points, side="right")
            out[i] = np.where(idx == 0, self.first[i], self.after[a:b][np.maximum(idx - 1, 0)])
        return out

    @staticmethod
    def concat(parts: Sequence[Partitions]) -> Partitions:
        offs = np.cumsum([0] + [p.m for p in parts])
        sample = np.concatenate([p.sample + o for p, o in zip(parts, offs)])
        st = np.concatenate([p.st for p in parts])
        order = np.lexsort((st, sample))
        return Partitions(
            theta=np.concatenate([p.theta for p in parts]),
            first=np.concatenate([p.first for p in parts]),
            sample=sample[order],
            st=st[order],
            before=np.concatenate([p.before for p in parts])[order],
            after=np.concatenate([p.after for p in parts])[order],
            max_width=max([p.max_width for p in parts] + [0.0]),
        )


def outcome_partitions(
    evaluate: Evaluator,
    theta: np.ndarray,
    st_grid: np.ndarray,
    rtol: float = 1e-6,
    k: int = 32,
    max_rounds: int = 12,
) -> Partitions:
    """Exact outcome changes along St for every box point in ``theta`` (m, d).

    One evaluator call for the grid, then one per k-section round for all
    brackets of all points together (physics-notes: closed form calls are
    cheap per lane, expensive per call).
    """
    theta = np.atleast_2d(np.asarray(theta, dtype=float))
    st_grid = np.asarray(st_grid, dtype=float)
    m, g = theta.shape[0], st_grid.size
    codes = np.asarray(evaluate(np.tile(st_grid, m), np.repeat(theta, g, axis=0)), dtype=np.int8).reshape(m, g)
    si, gi = np.nonzero(codes[:, 1:] != codes[:, :-1])
    lo, hi = st_grid[gi], st_grid[gi + 1]
    clo, chi = codes[si, gi], codes[si, gi + 1]
    done = []
    frac = np.arange(1, k + 1) / (k + 1)
    for _ in range(max_rounds):
        open_ = hi / lo - 1.0 > rtol
        done.append((si[~open_], lo[~open_], hi[~open_], clo[~open_], chi[~open_]))
        si, lo, hi, clo, chi = si[open_], lo[open_], hi[open_], clo[open_], chi[open_]
        if si.size == 0:
            break
        llo, lhi = np.log(lo), np.log(hi)
        pts = np.exp(llo[:, None] + (lhi - llo)[:, None] * frac[None, :])
        c = np.asarray(evaluate(pts.ravel(), np.repeat(theta[si], k, axis=0)), dtype=np.int8).reshape(-1, k)
        allp = np.concatenate([lo[:, None], pts, hi[:, None]], axis=1)
        allc = np.concatenate([clo[:, None], c, chi[:, None]], axis=1)
        r, j = np.nonzero(allc[:, 1:] != allc[:, :-1])
        si, lo, hi, clo, chi = si[r], allp[r, j], allp[r, j + 1], allc[r, j], allc[r, j + 1]
    max_width = float(np.max(hi / lo - 1.0)) if si.size else 0.0
    done.append((si, lo, hi, clo, chi))
    si, lo, hi, clo, chi = (np.concatenate(a) for a in zip(*done))
    st = np.sqrt(lo * hi)
    order = np.lexsort((st, si))
    return Partitions(
        theta=theta,
        first=codes[:, 0].copy(),
        sample=si[order],
        st=st[order],
        before=clo[order].astype(np.int8),
        after=chi[order].astype(np.int8),
        max_width=max(max_width, 0.0),
    )


# --------------------------------------------------------------------------- bands


@dataclass
class Band:
    """Outcome sets along St over the box: segments [edges[i], edges[i+1]) with ``masks[i]``."""

    edges: np.ndarray  # (s+1,) St
    masks: np.ndarray  # (s,) int8 flag masks
    witness: np.ndarray  # (s, 4) index of an evaluated point realising each outcome (-1: none)

    def mask_at(self, st_points) -> np.ndarray:
        idx = np.clip(
            np.searchsorted(self.edges, np.asarray(st_points, float), side="right") - 1, 0, self.masks.size - 1
        )
        return self.masks[idx]

    @property
    def robust(self) -> np.ndarray:
        return np.array([bin(int(mk)).count("1") == 1 for mk in self.masks])


def band_from_partitions(parts: Partitions, st_range: tuple[float, float]) -> Band:
    """Union over the evaluated points of their outcomes, as exact segments along St."""
    lo, hi = st_range
    bps = np.unique(np.concatenate([[lo, hi], parts.st[(parts.st > lo) & (parts.st < hi)]]))
    mids = np.sqrt(bps[:-1] * bps[1:])
    codes = parts.codes_at(mids)  # (m, n)
    bits = (1 << codes.astype(np.int16)).astype(np.int16)
    masks = np.bitwise_or.reduce(bits, axis=0).astype(np.int8)
    witness = np.full((mids.size, len(OUTCOME_NAMES)), -1, np.int64)
    for c in range(len(OUTCOME_NAMES)):
        has = codes == c
        any_ = has.any(axis=0)
        witness[any_, c] = np.argmax(has[:, any_], axis=0)
    # merge neighbours with equal sets (witness of the first piece kept)
    keep = np.concatenate([[True], masks[1:] != masks[:-1]])
    starts = np.flatnonzero(keep)
    edges = np.concatenate([bps[starts], [hi]])
    return Band(edges=edges, masks=masks[starts], witness=witness[starts])


def _edge_witnesses(parts: Partitions, band: Band) -> list[tuple[int, int, bool]]:
    """(point index, outcome code, extend_right) for every interior band edge.

    At an edge where outcome o leaves the set, the point whose o-window ends
    there sets it (to be pushed right); where o joins, the point whose
    o-window starts there (to be pushed left).
    """
    out = []
    for e in range(1, band.edges.size - 1):
        b = band.edges[e]
        left, right = int(band.masks[e - 1]), int(band.masks[e])
        at = np.flatnonzero(np.isclose(parts.st, b, rtol=1e-12, atol=0))
        for c in range(len(OUTCOME_NAMES)):
            bit = 1 << c
            if left & bit and not right & bit:
                hit = at[parts.before[at] == c]
                out += [(int(parts.sample[h]), c, True) for h in hit[:1]]
            elif right & bit and not left & bit:
                hit = at[parts.after[at] == c]
                out += [(int(parts.sample[h]), c, False) for h in hit[:1]]
    return out


def halton(n: int, d: int, skip: int = 1) -> np.ndarray:
    """First ``n`` points (after ``skip``) of the d-dimensional Halton sequence in [0, 1)^d.

    ``scipy.stats.qmc.Halton`` unscrambled: deterministic, the check points are the same on
    every run.
    """
    from scipy.stats import qmc  # lazy: scipy.stats is a heavy import only this search needs

    return qmc.Halton(d, scramble=False).random(n + skip)[skip:]


def _stencil(d: int) -> np.ndarray:
    """Compass-search moves in d dimensions (full 3^d stencil for d <= 3)."""
    if d <= 3:
        grids = np.meshgrid(*[np.array([-1.0, 0.0, 1.0])] * d, indexing="ij")
        moves = np.stack([g.ravel() for g in grids], axis=1)
        return moves[np.any(moves != 0, axis=1)]
    eye = np.eye(d)
    return np.concatenate([eye, -eye])


@dataclass
class BoxResult:
    """Everything the robust-band search found for one case."""

    band: Band
    parts: Partitions
    kind: np.ndarray  # (m,) 0 nominal, 1 one-at-a-time bound, 2 grid, 3 refinement, 4 check
    check_added_fraction: float
    unit_spacing: np.ndarray  # (d,) grid spacing in normalised coordinates
    evaluations: int = 0
    calls: int = 0
    seconds: float = 0.0
    notes: list[str] = field(default_factory=list)


POINT_KINDS = ("nominal", "one_at_a_time", "grid", "refinement", "check")


def robust_band(
    evaluate: Evaluator,
    ranges: Sequence[InputRange],
    st_range: tuple[float, float] = (0.2, 100.0),
    n_stokes: int = 160,
    rtol: float = 1e-6,
    k: int = 32,
    refine_levels: int = 3,
    n_check: int = 16,
    seed: int = 0,
) -> BoxResult:
    """The outcome sets of ``evaluate`` over the input box of ``ranges`` (method in the module doc)."""
    t0 = time.perf_counter()
    d = len(ranges)
    st_grid = np.geomspace(st_range[0], st_range[1], n_stokes)

    def to_si(u):
        u = np.atleast_2d(u)
        return np.stack([r.to_unit(u[:, i]) for i, r in enumerate(ranges)], axis=1) if d else np.zeros((u.shape[0], 0))

    nominal_u = np.array([[r.from_unit(r.nominal) for r in ranges]]) if d else np.zeros((1, 0))
    oat = []
    for i in range(d):
        for end in (0.0, 1.0):
            u = nominal_u[0].copy()
            u[i] = end
            oat.append(u)
    oat_u = np.array(oat).reshape(-1, d)
    axes = [np.linspace(0.0, 1.0, r.samples) for r in ranges]
    grid_u = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1) if d else np.zeros((0, 0))
    spacing = np.array([1.0 / (r.samples - 1) for r in ranges])

    units = [nominal_u, oat_u, grid_u]
    kinds = [np.zeros(1, np.int8), np.ones(len(oat_u), np.int8), np.full(len(grid_u), 2, np.int8)]
    u_all = np.concatenate(units)
    # SI values: exact nominal and bound values (no round trip through the unit map)
    theta = to_si(u_all)
    for i, r in enumerate(ranges):
        theta[u_all[:, i] == 0.0, i] = r.lower
        theta[u_all[:, i] == 1.0, i] = r.upper
    nominal_si = np.array([r.nominal for r in ranges])
    theta[0] = nominal_si
    for row in range(len(oat_u)):
        i, end = divmod(row, 2)
        theta[1 + row] = nominal_si
        theta[1 + row, i] = (ranges[i].lower, ranges[i].upper)[end]
    parts = outcome_partitions(evaluate, theta, st_grid, rtol=rtol, k=k)
    kind = np.concatenate(kinds)
    band = band_from_partitions(parts, st_range)
    seen = {tuple(np.round(u, 12)) for u in u_all}

    def add(new_u, new_kind):
        nonlocal parts, kind, u_all, band
        new_u = np.clip(np.asarray(new_u, float).reshape(-1, d), 0.0, 1.0)
        fresh = []
        for u in new_u:
            key = tuple(np.round(u, 12))
            if key not in seen:
                seen.add(key)
                fresh.append(u)
        if not fresh:
            return 0
        fresh = np.array(fresh)
        p_new = outcome_partitions(evaluate, to_si(fresh), st_grid, rtol=rtol, k=k)
        parts = Partitions.concat([parts, p_new])
        kind = np.concatenate([kind, np.full(len(fresh), new_kind, np.int8)])
        u_all = np.concatenate([u_all, fresh])
        band = band_from_partitions(parts, st_range)
        return len(fresh)

    if d:
        moves = _stencil(d)
        h = spacing.copy()
        for _level in range(refine_levels):
            h = h / 2.0
            cands = []
            for point, _code, _right in _edge_witnesses(parts, band):
                cands.append(u_all[point][None, :] + moves * h[None, :])
            if cands:
                add(np.concatenate(cands), 3)
    check_added = 0.0
    notes = []
    if d and n_check > 0:
        probe = np.geomspace(st_range[0], st_range[1], 4000)
        before = band.mask_at(probe)
        add(halton(n_check, d, skip=1 + seed), 4)
        after = band.mask_at(probe)
        check_added = float(np.mean(after != before))
        if check_added > 0:
            msg = (
                f"{n_check} check points added outcomes over {check_added:.2%} of the St axis: "
                "the grid and refinement alone missed them; consider more samples"
            )
            notes.append(msg)
            warnings.warn(msg, RuntimeWarning, stacklevel=2)
    if parts.max_width > rtol:
        notes.append(f"k-section stopped with a bracket of relative width {parts.max_width:.3g} > rtol")
    return BoxResult(
        band=band,
        parts=parts,
        kind=kind,
        check_added_fraction=check_added,
        unit_spacing=spacing,
        evaluations=0,
        seconds=time.perf_counter() - t0,
        notes=notes,
    )


# --------------------------------------------------------------------------- studies


@dataclass(frozen=True)
class UncertaintyStudy:
    """A validated uncertainty study (a config entry)."""

    name: str
    model: Model
    cases: tuple[ThreeBodyCase, ...]
    ranges: Mapping[str, tuple[InputRange, ...]]  # case name -> ranges
    p_gt_nominal: float = P_GT_DEFAULT
    st_range: tuple[float, float] = (0.2, 100.0)
    n_stokes: int = 160
    rtol: float = 1e-6
    k_section: int = 32
    refine_levels: int = 3
    n_check: int = 16
    n_output: int = 1200
    description: str = ""


def run_case(study: UncertaintyStudy, case: ThreeBodyCase) -> tuple[BoxResult, ModelEvaluator]:
    ranges = study.ranges[case.name]
    ev = ModelEvaluator(case, study.model, ranges, study.p_gt_nominal)
    res = robust_band(
        ev,
        ranges,
        st_range=study.st_range,
        n_stokes=study.n_stokes,
        rtol=study.rtol,
        k=study.k_section,
        refine_levels=study.refine_levels,
        n_check=study.n_check,
    )
    res.evaluations, res.calls = ev.lanes, ev.calls
    if ev.capped:
        msg = f"{case.name}: {ev.capped} lanes hit the collision cap; their outcome is the state at the cap"
        res.notes.append(msg)
        warnings.warn(msg, RuntimeWarning, stacklevel=2)
    return res, ev


def mask_names(mask: int) -> str:
    """'FA+RNC' for a flag mask."""
    return "+".join(n for i, n in enumerate(OUTCOME_NAMES) if int(mask) & (1 << i))


def _segments_text(band: Band, fmt: str = "{:.4g}") -> list[str]:
    return [
        f"{fmt.format(band.edges[i])}-{fmt.format(band.edges[i + 1])} {mask_names(band.masks[i])}"
        for i in range(band.masks.size)
    ]


def run_cases(study: UncertaintyStudy, progress: Callable[[str], None] | None = None):
    """Run every case of ``study``: a list of ``(case, BoxResult, ModelEvaluator)``
    (:func:`cradle.io.uncertainty.uncertainty_dataset` turns it into a Dataset)."""
    results = []
    for case in track(study.cases, f"uncertainty {study.name}", "cases"):
        res, ev = run_case(study, case)
        results.append((case, res, ev))
        if progress:
            progress(
                f"{case.name}: {res.seconds:.2f} s, {res.calls} model calls, {res.evaluations} lanes, "
                f"{res.parts.m} box points; " + " | ".join(_segments_text(res.band))
            )
    return results


# --------------------------------------------------------------------------- dataset


def case_bands(ds, case: str) -> list[tuple[float, float, int]]:
    """(St lower, St upper, outcome-set mask) segments of ``case`` from a dataset."""
    d = ds.sel(case=case)
    out = []
    for lo, hi, mk in zip(d.segment_st_lower.values, d.segment_st_upper.values, d.segment_outcome_set.values):
        if int(mk) != 0 and np.isfinite(lo):
            out.append((float(lo), float(hi), int(mk)))
    return out


# --------------------------------------------------------------------------- table 2 and claim 11

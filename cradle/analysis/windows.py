"""Outcome windows across the parameter space: where an outcome occurs along St, and how strongly.

:func:`windows_from_changes` reads the windows off a traced outcome sequence (the St
intervals between its outcome changes), so that two models can be compared window by
window, not only by their sequences.

A claim about what happens *within* an outcome window (the paper's "within RNC at
5120 cP, e_w,1-2 is small") can only be tested where the window exists. At the
nominal inputs it may not; :func:`outcome_windows` scans a parameter (p_gt, and
optionally x_0,2-3) with the vectorised series model and returns every place the
window is found, with e_w,1-2 and e_w,2-3 inside it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cradle.analysis.uncertainty import perturbed_case
from cradle.physics.models import build_pairs, get_model
from cradle.physics.parameters import OUTCOME_NAMES, ThreeBodyCase
from cradle.solvers.series import series


@dataclass(frozen=True)
class Window:
    """One run of consecutive St grid points with the same outcome, at one parameter point."""

    case: str
    outcome: str
    p_gt: float  # Pa
    x0_23: float  # m
    st_lower: float
    st_upper: float
    n_points: int
    e_w12_max: float
    e_w23_max: float
    capped: int  # lanes in the window that hit the collision cap

    def text(self) -> str:
        return (
            f"{self.case} at p_gt = {self.p_gt:.3g} Pa, x_0,2-3 = {self.x0_23 * 1e6:.4g} um: {self.outcome} over "
            f"St {self.st_lower:.4g}-{self.st_upper:.4g} ({self.n_points} grid points), max e_w,1-2 = "
            f"{self.e_w12_max:.3g}, max e_w,2-3 = {self.e_w23_max:.3g}"
            + (f", {self.capped} capped lanes" if self.capped else "")
        )


def outcome_windows(
    case: ThreeBodyCase,
    outcome: str,
    p_gt_values,
    x0_23_values=None,
    model: str = "current",
    st_range: tuple[float, float] = (0.5, 50.0),
    n_st: int = 2000,
) -> list[Window]:
    """Every window of ``outcome`` along a log St grid, at each (p_gt, x_0,2-3) point.

    Parameters
    ----------
    case
        A three-body case.
    outcome
        One of FA, NC, RNC, FS.
    p_gt_values
        Glass-transition pressures to scan, Pa.
    x0_23_values
        Initial 2-3 film thicknesses to scan, m (default: the case's own).
    model
        A series-model name (closed form).
    st_range, n_st
        The St grid (log-spaced); a window narrower than one grid step can be missed.
    """
    code = OUTCOME_NAMES.index(outcome)
    m = get_model(model)
    st = np.geomspace(st_range[0], st_range[1], n_st)
    out: list[Window] = []
    for x0 in (case.x0_23,) if x0_23_values is None else tuple(float(x) for x in x0_23_values):
        c = case if x0 == case.x0_23 else perturbed_case(case, {"x0_23_um": x0})
        p12, p23 = build_pairs(c, m)
        v0 = st * p12.stokes_velocity
        for p in np.asarray(p_gt_values, dtype=float):
            res = series(p12, p23, m, v0, p_gt=float(p), masses=c.particle_masses)
            hit = res.outcome == code
            edges = np.flatnonzero(np.diff(np.concatenate([[0], hit.astype(np.int8), [0]])))
            for a, b in zip(edges[::2], edges[1::2]):
                out.append(
                    Window(
                        case.name,
                        outcome,
                        float(p),
                        x0,
                        float(st[a]),
                        float(st[b - 1]),
                        int(b - a),
                        float(np.nanmax(res.e_w12[a:b])),
                        float(np.nanmax(res.e_w23[a:b])),
                        int(np.sum(res.capped[a:b])),
                    )
                )
    return out


def windows_from_changes(first: str, changes, st_min: float, st_max: float) -> list[tuple[str, float, float]]:
    """The outcome windows of a traced sequence along St: (outcome, St from, St to), in order.

    ``first`` is the outcome at ``st_min``; ``changes`` the (St of the change, outcome after)
    pairs in increasing St (e.g. :func:`cradle.analysis.transitions.trace_outcomes`'s
    transitions). The first window starts at ``st_min``, the last ends at ``st_max``.
    """
    out: list[tuple[str, float, float]] = []
    lo, name = float(st_min), str(first)
    for st, after in changes:
        out.append((name, lo, float(st)))
        lo, name = float(st), str(after)
    out.append((name, lo, float(st_max)))
    return out

"""What sets the order St_c,2-3 < St_c,1-2 of the three-body EHD model: a numerical experiment
that isolates ball 2 feeling both films at once, with no physics beyond the package's models.

Three readings of one Table 2 case under model ehd-pv, each traced along St with
:func:`cradle.analysis.transitions.trace_outcomes` (``alpha_sweep_n_grid`` log points over
``st_range``, every change bisected to ``rtol``), at alpha = 0 (the isoviscous three-body EHD
model) and at the oil's nominal alpha:

* ``simultaneous_bridge``: the model as it stands (both films at once on ball 2; the 2-3 film's
  liquid from the bridge, eq 8). Not recomputed here: the alpha sweep and the nominal trace hold it.
* ``simultaneous``: both films at once, the 2-3 film without the bridge liquid (its layer is
  x_0,2-3 and the balls start at its edge, as the two-body film does).
* ``sequential``: the same two films, one pair collision at a time (the series model of
  :func:`cradle.solvers.series.series`, each collision a two-body ehd-pv collision): ball 2
  feels the 1-2 film during the 1-2 collision and the 2-3 film during the 2-3 collision, never both.

``simultaneous`` against ``sequential`` differs only in ball 2 feeling both films at once (the
same films, the same viscosity law, the same grid), so a change of the order between them is set
by that coupling; the order holding in both says it is not. The bridge's share is
``simultaneous_bridge`` against ``simultaneous``.
"""

from __future__ import annotations

import time

import numpy as np

from cradle.analysis.transitions import sequence_over, trace_outcomes
from cradle.physics.models import build_pairs, get_model
from cradle.physics.parameters import OUTCOME_NAMES, ThreeBodyCase
from cradle.solvers.base import STATUS_NAMES
from cradle.solvers.ehd.piezoviscous import PiezoviscousSettings, three_body_evaluator
from cradle.solvers.series import series

#: the readings this module computes (``simultaneous_bridge`` comes from the alpha sweep)
READINGS = ("simultaneous", "sequential")
GPA = 1e9


def sequential_evaluator(case: ThreeBodyCase, options: PiezoviscousSettings, flagged: list, timing: list):
    """St (of the 1-2 pair) -> outcome codes of the series model on a three-body case, each pair
    collision a two-body ehd-pv collision (the 2-3 film without the bridge liquid: the two-body
    film starts at its layer edge). Lanes whose status is not ok or that hit the collision cap
    are appended to ``flagged`` as (St, why); ``timing`` gets each lane's CPU seconds."""
    model = get_model("ehd-pv")
    p12, p23 = build_pairs(case, model, x_f23=case.x0_23)
    K = p12.stokes_velocity

    def evaluate(st):
        st = np.atleast_1d(np.asarray(st, dtype=float))
        t = time.process_time()
        r = series(p12, p23, model, st * K, solver="ehd-pv", options=options, masses=case.particle_masses)
        timing.extend([(time.process_time() - t) / st.size] * st.size)
        for s, status, capped in zip(st, r.solver_status, r.capped):
            if status != 0 or capped:
                flagged.append((float(s), STATUS_NAMES[int(status)] + (", capped" if capped else "")))
        return r.outcome

    return evaluate


def _trace(evaluate, cfg, st_lo: float, st_hi: float) -> dict:
    tr = trace_outcomes(evaluate, tuple(cfg.st_range), cfg.alpha_sweep_n_grid, cfg.rtol)
    return {
        "full": list(tr["sequence"]),
        "in_range": list(sequence_over(tr["first"], [(t.stokes, t.after) for t in tr["transitions"]], st_lo, st_hi)),
        "st_c12": float(tr["st_c12"]),
        "st_c23": float(tr["st_c23"]),
        "transitions": [(t.stokes, OUTCOME_NAMES[t.after]) for t in tr["transitions"]],
    }


def order_study(case: ThreeBodyCase, cfg, st_lo: float, st_hi: float) -> dict:
    """The ``simultaneous`` and ``sequential`` readings of one case at alpha = 0 and at the oil's
    nominal alpha (plain data): per alpha (key: alpha in 1/GPa as text) and reading, the full and
    in-range sequence, St_c,1-2, St_c,2-3, the flagged lanes and the cost."""
    t0 = time.process_time()
    alphas = [0.0, float(case.oil.pressure_viscosity)]
    out: dict = {"case": case.name, "law": cfg.law, "alpha_per_GPa": [float(f"{a * GPA:.12g}") for a in alphas]}
    points = []
    n = 0
    for alpha in alphas:
        opts = PiezoviscousSettings(law=cfg.law, alpha_per_Pa=alpha)
        for reading in READINGS:
            flagged: list = []
            timing: list = []
            if reading == "simultaneous":
                ev = three_body_evaluator(case, x_f23=case.x0_23, options=opts, flagged=flagged, timing=timing)
            else:
                ev = sequential_evaluator(case, opts, flagged, timing)
            point = _trace(ev, cfg, st_lo, st_hi)
            point.update(
                reading=reading,
                alpha_per_GPa=float(f"{alpha * GPA:.12g}"),
                flagged=len(flagged),
                flagged_lanes=[list(f[:2]) for f in flagged],
                n_collisions=len(timing),
                cpu_s=float(sum(timing)),
            )
            n += len(timing)
            points.append(point)
    out.update(points=points, n_collisions=n, cpu_s=time.process_time() - t0)
    return out


__all__ = ["READINGS", "order_study", "sequential_evaluator"]

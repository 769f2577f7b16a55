"""The closed form against the integrators a user would pick instead, at equal accuracy.

Each batch integrator (the project's compiled DOPRI5, numbalsoda's compiled LSODA, SUNDIALS CVODE
BDF and Adams) is run on the two-body problems of the work-precision study over a sweep of rtol,
loosest first; the first rtol at which its worst e_w error against the closed form is at most
the target, with no failed or misclassified run and the same rebound criterion, is timed (one
thread, a batch of identical lanes per problem; mean over the problems of the time per
collision).
"""

from __future__ import annotations

import numpy as np

from cradle.analysis.timing import best_of
from cradle.solvers.compiled.threads import threads
from cradle.solvers.ode.solver import PEER_ODE_METHODS, compiled_integrator, peer_installed

#: rtols tried, loosest first (atol = 1e-6 rtol, as the ode solver's default).
RTOLS = (1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 3e-9, 1e-9, 3e-10, 1e-10, 1e-11)
V_THRESHOLD, T_MAX = 1e-9, 1e6


def at_target(method: str, problems, refs, lanes: int, repeats: int, target: float, out):
    """(rtol, mean s per collision, worst e_w error) of ``method`` at the loosest rtol that meets
    ``target``, or None (not installed, or no rtol met it); a ``#`` line per rtol tried."""
    if method in PEER_ODE_METHODS and not peer_installed(method):
        out(f"# {method}: not installed (pip install 'cradle[peers]')")
        return None
    collisions = compiled_integrator(method)
    with threads(1):
        for rtol in RTOLS:
            worst, failed = 0.0, 0
            for (pair, crit, st), ref in zip(problems, refs):
                v = np.array([st * pair.stokes_velocity])
                o = collisions(pair, crit, v, rtol, 1e-6 * rtol, V_THRESHOLD, T_MAX)
                e_w = 0.0 if o["agglomerated"][0] else o["separating_speed"][0] / v[0]
                worst = max(worst, abs(e_w - ref.e_w[0]))
                failed += int(
                    o["status"][0] != 0
                    or o["agglomerated"][0] != ref.agglomerated[0]
                    or o["criterion"][0] != ref.criterion[0]
                )
            out(f"# {method} rtol {rtol:g}: worst e_w error {worst:.2g}, {failed} failed of {len(problems)}")
            if worst <= target and not failed:
                break
        else:
            return None
        times = []
        for pair, crit, st in problems:
            v = np.full(lanes, st * pair.stokes_velocity)
            _, t, _ = best_of(
                lambda p=pair, c=crit, v=v: collisions(p, c, v, rtol, 1e-6 * rtol, V_THRESHOLD, T_MAX),
                repeats,
            )
            times.append(t / lanes)
    t_mean = float(np.mean(times))
    out(f"# {method} at rtol {rtol:g}: {t_mean * 1e6:.4g} us per collision (worst e_w error {worst:.2g})")
    return rtol, t_mean, worst

"""The inverse question for the pressure-viscosity coefficient: which alpha, if any, gives the
experiments' outcome sequence inside the experimental St range?

alpha is not measured for these oils (oils.yaml status ``unverified``), so instead of trusting a
value the study sweeps it: per Table 2 case, model ehd-pv three-body with Barus at every
``alpha_sweep_per_GPa`` value (0 is the isoviscous three-body EHD model) and Roelands at the oil's
nominal alpha, each traced along St with :func:`cradle.analysis.transitions.trace_outcomes` on
``alpha_sweep_n_grid`` log points over ``st_range`` (every change bisected to ``rtol``). Per
point: the in-range and full sequence, St_c,1-2, St_c,2-3 and the flagged lanes. "No alpha
does" is an answer.
"""

from __future__ import annotations

import math
import time
from itertools import pairwise

from cradle.analysis.transitions import sequence_over, trace_outcomes
from cradle.physics.models import build_two_body_pair, get_model
from cradle.physics.parameters import OUTCOME_NAMES, ThreeBodyCase
from cradle.physics.piezoviscosity import ViscosityLaw
from cradle.solvers.ehd.collision import EHDSettings, ehd_collision
from cradle.solvers.ehd.piezoviscous import PiezoviscousSettings, ehd_pv_collision, three_body_evaluator

GPA = 1e9


def _point(case: ThreeBodyCase, law: str, alpha_per_Pa: float, cfg, st_lo: float, st_hi: float) -> dict:
    flagged: list = []
    timing: list = []
    ev = three_body_evaluator(
        case, options=PiezoviscousSettings(law=law, alpha_per_Pa=alpha_per_Pa), flagged=flagged, timing=timing
    )
    tr = trace_outcomes(ev, tuple(cfg.st_range), cfg.alpha_sweep_n_grid, cfg.rtol)
    return {
        "law": law,
        "alpha_per_GPa": float(f"{alpha_per_Pa * GPA:.12g}"),
        "first": OUTCOME_NAMES[int(tr["first"])],
        "full": list(tr["sequence"]),
        "in_range": list(sequence_over(tr["first"], [(t.stokes, t.after) for t in tr["transitions"]], st_lo, st_hi)),
        "st_c12": float(tr["st_c12"]),
        "st_c23": float(tr["st_c23"]),
        "transitions": [(t.stokes, OUTCOME_NAMES[t.after]) for t in tr["transitions"]],
        "flagged": len(flagged),
        "n_collisions": len(timing),
        "cpu_s": float(sum(timing)),
        "n_grid": int(cfg.alpha_sweep_n_grid),
        "reused_from": None,
    }


def _reusable(traced: dict | None, law: str, alpha_per_GPa: float, n_grid: int) -> dict | None:
    """A trace already run at ``law`` and ``alpha_per_GPa`` on a grid at least as fine (None: none)."""
    for p in (traced or {}).values():
        if p["law"] == law and math.isclose(p["alpha_per_GPa"], alpha_per_GPa, rel_tol=1e-12) and p["n_grid"] >= n_grid:
            return p
    return None


def _reused(done: dict, name: str) -> dict:
    keys = ("law", "alpha_per_GPa", "first", "st_c12", "st_c23", "flagged", "n_grid")
    return {
        **{k: done[k] for k in keys},
        "full": list(done["full"]),
        "in_range": list(done["in_range"]),
        "transitions": [list(t) for t in done["transitions"]],
        "n_collisions": 0,
        "cpu_s": 0.0,
        "reused_from": name,
    }


def alpha_sweep(case: ThreeBodyCase, cfg, st_lo: float, st_hi: float, traced: dict | None = None) -> dict:
    """The alpha sweep of one case (plain data): ``barus`` (one point per swept alpha, ascending),
    ``roelands`` (at the oil's nominal alpha; None when not configured), ``experimental`` and
    ``matching_alpha_per_GPa`` (the Barus alphas whose in-range sequence equals the observed one;
    empty: no swept alpha does).

    ``traced``: traces the caller already ran (name -> a point as this module returns it, with
    ``n_grid``), e.g. the alpha band's; a swept point at the same law and alpha whose trace ran on
    a grid at least as fine is taken from it (``reused_from`` names it, its cost is not counted
    again) instead of being run twice."""
    t0 = time.process_time()
    barus = []
    for a in sorted(cfg.alpha_sweep_per_GPa):
        done = _reusable(traced, "barus", float(f"{a:.12g}"), int(cfg.alpha_sweep_n_grid))
        if done is None:
            barus.append(_point(case, "barus", a / GPA, cfg, st_lo, st_hi))
        else:
            name = next(k for k, v in traced.items() if v is done)
            barus.append(_reused(done, name))
    roelands = None
    if cfg.alpha_sweep_roelands:
        nominal = float(case.oil.pressure_viscosity)
        done = _reusable(traced, "roelands", float(f"{nominal * GPA:.12g}"), int(cfg.alpha_sweep_n_grid))
        roelands = (
            _point(case, "roelands", nominal, cfg, st_lo, st_hi)
            if done is None
            else _reused(done, next(k for k, v in traced.items() if v is done))
        )
    exp = list(case.experimental_outcomes)
    return {
        "case": case.name,
        "experimental": exp,
        "barus": barus,
        "roelands": roelands,
        "matching_alpha_per_GPa": [p["alpha_per_GPa"] for p in barus if p["in_range"] == exp],
        "roelands_matches": bool(roelands is not None and roelands["in_range"] == exp),
        "cpu_s": time.process_time() - t0,
    }


def sweep_answer(sweeps: list[dict]) -> str:
    """One sentence: whether any swept alpha gives the observed in-range sequence, per case."""
    if not sweeps:
        return "The alpha sweep was not run."
    hits = [s for s in sweeps if s["matching_alpha_per_GPa"]]
    alphas = sorted({p["alpha_per_GPa"] for s in sweeps for p in s["barus"]})
    span = f"{alphas[0]:g}-{alphas[-1]:g} /GPa ({len(alphas)} values, Barus)" if alphas else "no alpha"
    if not hits:
        return f"No swept alpha ({span}) gives the experiments' in-range sequence in any of the {len(sweeps)} cases."
    common = (
        set.intersection(*(set(s["matching_alpha_per_GPa"]) for s in sweeps)) if len(hits) == len(sweeps) else set()
    )
    per = "; ".join(
        f"{s['case']}: alpha = {', '.join(f'{a:g}' for a in s['matching_alpha_per_GPa'])} /GPa" for s in hits
    )
    return (
        f"Over {span}, the experiments' in-range sequence is reached in {len(hits)} of {len(sweeps)} cases "
        f"({per}); "
        + (
            f"one alpha serves every case: {', '.join(f'{a:g}' for a in sorted(common))} /GPa."
            if common
            else "no single swept alpha serves every case."
        )
    )


def is_monotone(values: list[float]) -> str:
    """'rising', 'falling' or 'not monotone' (finite values only; 'undecided' with fewer than 2)."""
    v = [x for x in values if math.isfinite(x)]
    if len(v) < 2:
        return "undecided"
    if all(b >= a for a, b in pairwise(v)):
        return "rising"
    if all(b <= a for a, b in pairwise(v)):
        return "falling"
    return "not monotone"


def film_history(case, law: str, alpha_per_Pa: float, st: float, n_radial: int = 48) -> dict:
    """The film history of one two-body collision at St ``st`` under ehd-pv (``law``, alpha) and
    under kd2006 (the same film, isoviscous): time (x0/v0), central and minimum film thickness
    (x0), frozen-film radius (sqrt(a x0)), speed (v0) and the energy bound V^2 + stored elastic
    energy (v0^2), each as lists; plus e_w and status of both runs."""
    pair = build_two_body_pair(case, get_model("ehd-pv"))
    v0 = st * pair.stokes_velocity
    args = (v0, pair.reduced_mass, pair.reduced_radius, pair.viscosity, pair.theta, pair.film.x0)
    s = EHDSettings(n_radial=n_radial, keep_history=True)
    out = {"case": case.name, "stokes": float(st), "alpha_per_Pa": float(alpha_per_Pa), "law": law}
    for name, r in (
        ("ehd-pv", ehd_pv_collision(*args, ViscosityLaw(law, alpha_per_Pa), settings=s)),
        ("kd2006", ehd_collision(*args, settings=s)),
    ):
        h = r.history or {}
        out[name] = {
            "e_w": float(r.e_w),
            "status": r.status,
            **{
                k: [float(x) for x in h.get(k, [])]
                for k in ("T", "V", "h_axis", "h_min", "frozen_radius", "energy_bound")
            },
        }
    return out


__all__ = ["alpha_sweep", "film_history", "is_monotone", "sweep_answer"]

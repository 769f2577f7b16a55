"""Write the stored closed-form results that tests/solvers/test_closed_form_regression.py compares
every later closed-form kernel with (outcomes identical, e_w within 1e-12 relative):

    python tools/make_closed_form_reference.py   # writes tests/solvers/data/closed_form_reference.npz

Run it only to record a deliberate change of the closed form's results (and say why in the
changelog): the file is the memory of what the kernel gave before it was made faster.

The lanes: every three-body case of the library under every model the closed form solves, at
three fixed p_gt (and, under the paper's model, one p_gt per lane); both pairs alone (two-body) and the series (three-body,
also with continuous gaps); St on a geometric grid over 1e-2..1e4, plus lanes a relative 1e-6
either side of each change of outcome along that grid (located by bisection, so the critical St
of each pair and the series' transitions are covered), where an outcome depends on digits that a
slipped root or a reordered sum would move.
"""

from __future__ import annotations

from functools import partial
from pathlib import Path

import numpy as np

import cradle
from cradle.physics.models import MODELS, build_pairs, criteria_for

OUT = Path(__file__).resolve().parents[1] / "tests" / "solvers" / "data" / "closed_form_reference.npz"
ST_GRID = np.geomspace(1e-2, 1e4, 40)
P_GT_FIXED = (1.2e8, 5.5e8, 2e9)
NEAR = 1e-6  # relative distance of the lanes either side of a transition
PAIR_FIELDS = ("e_w", "agglomerated", "criterion", "immediate", "phase", "status", "rebound_gap", "final_gap")
SERIES_FIELDS = (
    "outcome",
    "e_w12",
    "e_w23",
    "n_collisions",
    "capped",
    "shortcut",
    "first_criterion_12",
    "first_criterion_23",
    "solver_status",
    "n_rebounds_12",
    "n_rebounds_23",
)


def _transitions(code, st_lo, st_hi, fn, steps=45):
    """St of each change of ``fn``'s code between grid neighbours, by bisection in log St."""
    out = []
    for lo, hi, a in zip(st_lo, st_hi, code[:-1]):
        for _ in range(steps):
            mid = np.sqrt(lo * hi)
            if fn(np.array([mid]))[0] == a:
                lo = mid
            else:
                hi = mid
        out.append(np.sqrt(lo * hi))
    return np.array(out)


def lanes(code_of):
    """The grid plus the lanes either side of each transition of ``code_of`` along it."""
    code = code_of(ST_GRID)
    jump = np.flatnonzero(code[1:] != code[:-1])
    st_t = _transitions(code[jump], ST_GRID[jump], ST_GRID[jump + 1], code_of) if jump.size else np.empty(0)
    return np.sort(np.concatenate([ST_GRID, st_t * (1 - NEAR), st_t * (1 + NEAR)]))


def _pair_phase(pair, criteria, st):
    return cradle.solve_pair(pair, criteria, st * pair.stokes_velocity, final_gap=False).phase


def _series_outcome(p12, p23, model, p_gt, masses, continuous_gaps, st):
    v = st * p12.stokes_velocity
    return cradle.series(p12, p23, model, v, p_gt=p_gt, masses=masses, continuous_gaps=continuous_gaps).outcome


def p_gt_lanes(n, seed):
    return np.exp(np.random.default_rng(seed).uniform(np.log(1.2e8), np.log(2e9), n))


def main() -> int:
    lib = cradle.load_library()
    cases = [n for n, c in lib.cases.items() if c.kind == "three_body"]
    models = [n for n, m in MODELS.items() if m.solver == "closed_form"]
    store: dict[str, np.ndarray] = {}
    for ci, cname in enumerate(cases):
        case = lib.case(cname)
        for mi, mname in enumerate(models):
            model = MODELS[mname]
            p12, p23 = build_pairs(case, model)
            # one p_gt per lane under the paper's model only (the file stays small)
            for gi, p_gt in enumerate((*P_GT_FIXED, None) if mname == "current" else P_GT_FIXED):
                tag = f"{cname}/{mname}/{gi}"
                for k, pair in enumerate((p12, p23)):
                    K = pair.stokes_velocity
                    crit0 = criteria_for(pair, model, P_GT_FIXED[1] if p_gt is None else p_gt)
                    st = lanes(partial(_pair_phase, pair, crit0))
                    pg = p_gt_lanes(st.size, 100 * ci + 10 * mi + k) if p_gt is None else p_gt
                    res = cradle.solve_pair(pair, criteria_for(pair, model, pg), st * K)
                    store[f"pair/{tag}/{k}/st"] = st
                    store[f"pair/{tag}/{k}/p_gt"] = np.atleast_1d(pg)
                    for f in PAIR_FIELDS:
                        store[f"pair/{tag}/{k}/{f}"] = np.asarray(getattr(res, f))
                for cg in (False, True):
                    K = p12.stokes_velocity
                    pg0 = P_GT_FIXED[1] if p_gt is None else p_gt

                    st = lanes(partial(_series_outcome, p12, p23, model, pg0, case.particle_masses, cg))
                    pg = p_gt_lanes(st.size, 1000 + 100 * ci + 10 * mi + cg) if p_gt is None else p_gt
                    res = cradle.series(
                        p12, p23, model, st * K, p_gt=pg, masses=case.particle_masses, continuous_gaps=cg
                    )
                    key = f"series/{tag}/{int(cg)}"
                    store[f"{key}/st"] = st
                    store[f"{key}/p_gt"] = np.atleast_1d(pg)
                    for f in SERIES_FIELDS:
                        store[f"{key}/{f}"] = np.asarray(getattr(res, f))
    # one array per field over all lane sets (a file of thousands of small arrays is mostly headers);
    # set i holds lanes offsets[i]:offsets[i + 1] and is named by tags[i]
    packed: dict[str, np.ndarray] = {}
    for kind in ("pair", "series"):
        tags = sorted({k.rsplit("/", 1)[0] for k in store if k.startswith(kind + "/")})
        sizes = [store[f"{t}/st"].size for t in tags]
        packed[f"{kind}_tags"] = np.array([t.split("/", 1)[1] for t in tags])
        packed[f"{kind}_offsets"] = np.concatenate([[0], np.cumsum(sizes)])
        packed[f"{kind}_p_gt_per_lane"] = np.array([store[f"{t}/p_gt"].size > 1 for t in tags])
        for f in ("st", "p_gt", *(PAIR_FIELDS if kind == "pair" else SERIES_FIELDS)):
            packed[f"{kind}_{f}"] = np.concatenate(
                [np.broadcast_to(store[f"{t}/{f}"], store[f"{t}/st"].shape) for t in tags]
            )
    OUT.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(OUT, **packed)
    n_pair, n_series = packed["pair_offsets"][-1], packed["series_offsets"][-1]
    print(f"wrote {OUT}: {n_pair} two-body lanes, {n_series} three-body lanes, {OUT.stat().st_size} bytes")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""The lockstep two-body batch (cradle/solvers/closed_form/lockstep.py) against the one-lane
collision it interleaves (kernel.collide), lane by lane, bit for bit: the same arithmetic in the
same order, only several lanes at a time. The lanes: the stored regression lanes (every case,
every closed-form model, transitions bracketed), in batches whose length is not a multiple of
the block, so partial blocks and lanes of different paths sharing a block are exercised."""

import math
from pathlib import Path

import numpy as np
import pytest

import cradle
from cradle.physics.models import MODELS, build_pairs, criteria_for
from cradle.solvers.closed_form import kernel, lockstep
from cradle.solvers.closed_form.lockstep import closed_form_arrays

DATA = np.load(Path(__file__).with_name("data") / "closed_form_reference.npz")
LIB = cradle.load_library()


def _one_lane(P, v0, p_gt, final_gap):
    sh, agg, ureb, code, imm, fg, ph, cv, it, wt = kernel.collide(P, v0, kernel.log_threshold(P, p_gt), final_gap)
    st = v0 / P[kernel.P_K]
    return dict(
        separating_speed=sh * P[kernel.P_K],
        e_w=0.0 if agg else sh / st,
        agglomerated=agg,
        rebound_gap=(P[kernel.P_X0] if imm else math.exp(ureb)) if ureb > -math.inf else math.nan,
        criterion=code,
        immediate=imm and ureb > -math.inf,
        final_gap=fg,
        phase=ph,
        status=0 if cv else 1,
        nfev=it,
        newton_max_iterations=wt,
    )


@pytest.mark.parametrize("final_gap", [True, False])
def test_lockstep_batch_equals_one_lane_collisions_bitwise(final_gap):
    tags, off = DATA["pair_tags"], DATA["pair_offsets"]
    lanes_checked, paths = 0, set()
    for i, tag in enumerate(tags):
        case, mname, _, k = str(tag).split("/")
        model = MODELS[mname]
        pair = build_pairs(LIB.case(case), model)[int(k)]
        lanes = slice(int(off[i]), int(off[i + 1]))
        st, p_gt = DATA["pair_st"][lanes], DATA["pair_p_gt"][lanes]
        crit = criteria_for(pair, model, p_gt)
        v0 = st * pair.stokes_velocity
        got = closed_form_arrays(pair, crit, v0, final_gap=final_gap)
        P = kernel.pair_parameters(pair, crit)
        for j in range(v0.size):
            want = _one_lane(P, v0[j], p_gt[j], final_gap)
            for f, w in want.items():
                g = got[f][j]
                assert g == w or (isinstance(w, float) and math.isnan(w) and math.isnan(g)), (tag, j, f, g, w)
            paths.add((want["phase"], want["criterion"], want["immediate"]))
        lanes_checked += v0.size
    assert lanes_checked > 5000 and lockstep.LANES > 1
    assert len(paths) >= 5  # separated, rebounded, agglomerated; several criteria; immediate or not


def test_block_has_lanes_in_every_state():
    """A block whose lanes take different paths: one agglomerates with no root finder after
    the approach, one rebounds at once, one separates; each equals its one-lane collision."""
    m = MODELS["current"]
    pair = build_pairs(LIB.case("lmu_cs_tn"), m)[0]
    crit = criteria_for(pair, m)
    v0 = np.array([1e-3, 0.5, 3.0, 30.0, 1e3, 2.0, 7.0]) * pair.stokes_velocity  # 7 < LANES: a partial block
    got = closed_form_arrays(pair, crit, v0)
    P = kernel.pair_parameters(pair, crit)
    for j in range(v0.size):
        want = _one_lane(P, v0[j], crit.p_gt, True)
        assert got["e_w"][j] == want["e_w"] and got["nfev"][j] == want["nfev"]
    assert got["agglomerated"].any() and not got["agglomerated"].all()

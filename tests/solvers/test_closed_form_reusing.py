"""The closed form's grid lanes reuse what the lane before in their row found that does not depend
on the glass-transition threshold (cradle.solvers.closed_form.reusing): the results must be those
of lanes computed alone, bit for bit, with fewer iterations counted, and the same for every task
count."""

import numpy as np
import pytest

import cradle
from cradle.physics.models import MODELS, build_pairs, criteria_for
from cradle.solvers.closed_form import kernel, reusing, series_kernel
from cradle.solvers.series import series

LIB = cradle.load_library()
MASSES = {name: LIB.case(name).particle_masses for name in ("lmu_cs_tn", "hmu_cs_tk")}
# St rows over every outcome (FA to FS), p_gt columns across the glass transition's range:
# 23 x 19 points, so rows start inside blocks of 256 lanes and blocks start inside rows
ST = np.geomspace(0.2, 150.0, 23)
P_GT = np.geomspace(1.05e8, 3e9, 19)
FIELDS = tuple(name for name in series_kernel.SERIES_FIELDS if name != "nfev")


def _grid(case, model, out=None):
    p12, p23 = build_pairs(LIB.case(case), MODELS[model])
    crit = (criteria_for(p12, MODELS[model], P_GT), criteria_for(p23, MODELS[model], P_GT))
    v_rows = ST * p12.stokes_velocity
    n = ST.size * P_GT.size
    return series_kernel.series_grid(p12, p23, *crit, v_rows, P_GT.size, 0, n, MASSES[case], 500, out)


def _lanes(case, model):
    """The same points as a batch of lanes of their own (nothing reused)."""
    p12, p23 = build_pairs(LIB.case(case), MODELS[model])
    r = series(
        p12,
        p23,
        MODELS[model],
        np.repeat(ST * p12.stokes_velocity, P_GT.size),
        p_gt=np.tile(P_GT, ST.size),
        masses=MASSES[case],
    )
    return {name: np.asarray(getattr(r, name)) for name in series_kernel.SERIES_FIELDS}


@pytest.mark.parametrize("model", ["current", "drg2002", "no-bridge", "ennis1991"])
@pytest.mark.parametrize("case", ["lmu_cs_tn", "hmu_cs_tk"])
def test_grid_lanes_equal_lanes_computed_alone_with_fewer_iterations(case, model):
    grid, alone = _grid(case, model), _lanes(case, model)
    assert np.unique(alone["outcome"]).size > 1  # the grid crosses outcomes
    for name in FIELDS:
        np.testing.assert_array_equal(grid[name], alone[name], err_msg=name)
    # the iterations counted are those performed: never more than alone, the same for the first
    # lane of a block (nothing before it to take from), and fewer in all where there is a root to share
    assert np.all(grid["nfev"] <= alone["nfev"])
    starts = np.arange(0, grid["nfev"].size, kernel.BLOCK)
    np.testing.assert_array_equal(grid["nfev"][starts], alone["nfev"][starts])
    if model != "ennis1991":  # (ennis1991: x_b alone, no root a row could share)
        assert grid["nfev"].sum() < alone["nfev"].sum()


@pytest.mark.parametrize("tasks", [2, 3, 7])
def test_grid_lanes_are_the_same_for_every_task_count(tasks, monkeypatch):
    """Blocks start afresh, so the iterations counted too do not depend on which thread ran a block."""
    one = _grid("hmu_cs_tk", "current")
    monkeypatch.setattr(series_kernel, "batch_tasks", lambda n: tasks)
    many = _grid("hmu_cs_tk", "current")
    for name in series_kernel.SERIES_FIELDS:
        np.testing.assert_array_equal(many[name], one[name], err_msg=name)


def _collide(pair, p_gt, v0, known=reusing.NO_ROOTS):
    P = kernel.pair_parameters(pair, criteria_for(pair, MODELS["current"], p_gt))
    log_thr, thr = kernel.thresholds(P, p_gt)
    r = reusing.collide_reusing(P, v0, log_thr, thr, np.bool_(False), known)
    cold = kernel.collide_lane(P, v0, log_thr, thr, np.bool_(False))
    return r, cold


def _same(a, b):
    """Equal value by value (NaN equal to NaN)."""
    return len(a) == len(b) and all(x == y or (x != x and y != y) for x, y in zip(a, b))


@pytest.mark.parametrize("pair_index", [0, 1])
def test_a_collision_takes_only_what_its_own_speed_found(pair_index):
    """What a collision passes on serves the next one at the same speed and any threshold (the
    results of collide_lane, fewer or as many iterations), and is ignored at another speed."""
    pair = build_pairs(LIB.case("lmu_cs_tn"), MODELS["current"])[pair_index]
    shared = 0
    for st in np.geomspace(0.3, 80.0, 15):
        v0 = float(st * pair.stokes_velocity)
        first, cold_first = _collide(pair, 2e9, v0)
        assert _same(first[:11], cold_first)
        known = first[11]
        assert known[0] == v0
        for p_gt in (1.1e8, 3e8, 5.5e8, 9e8):
            r, cold = _collide(pair, p_gt, v0, known)
            # everything but the iterations (8: this call's, 9: its largest root's) as collide_lane
            assert _same(r[:8] + r[10:11], cold[:8] + cold[10:11])
            assert r[8] <= cold[8] and r[9] <= cold[9]
            shared += cold[8] - r[8]
            # at another speed nothing is taken: every root is performed again
            other, cold_other = _collide(pair, p_gt, v0 * (1.0 + 1e-9), known)
            assert _same(other[:11], cold_other)
    assert shared > 0

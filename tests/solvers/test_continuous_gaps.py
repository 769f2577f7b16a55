"""The series model with the simultaneous model's gap bookkeeping (``continuous_gaps``).

Each repeat of a pair starts where its last collision left it. Checked against the
independent implementation of tests/independent_model.py (brentq roots, no cascade
shortcut), in the limit where the bookkeeping cannot act (no pair collides twice: the same
computation as the series model, bit for bit), and for the exact end of its agglomeration
cascade.
"""

import independent_model as im
import numpy as np
import pytest

import cradle
from cradle.analysis.simultaneous import continuous_gaps_effect
from cradle.analysis.transitions import series_evaluator
from cradle.errors import CradleInputError
from cradle.physics.models import MODELS, build_pairs
from cradle.solvers.series import series, three_body, velocity_for_stokes

LIB = cradle.load_library()
RAW = im.load()
CURRENT = MODELS["current"]
ST = np.geomspace(0.5, 30.0, 240)


@pytest.mark.parametrize("name", ["lmu_cs_tn", "hmu_cs_tk"])
def test_without_a_repeated_collision_it_is_the_series_model(name):
    """Where no pair collides twice the bookkeeping cannot act: every number is the series model's."""
    case = LIB.case(name)
    v = velocity_for_stokes(case, ST)
    a = three_body(case, CURRENT, v)
    b = three_body(case, CURRENT, v, continuous_gaps=True)
    once = (a.n_collisions <= 2) & (b.n_collisions <= 2)
    assert 50 < once.sum() < once.size  # both kinds of lane are in the sample
    for field in ("e_w12", "e_w23", "outcome", "final_velocities", "n_rebounds_12", "n_rebounds_23"):
        assert np.array_equal(getattr(a, field)[once], getattr(b, field)[once]), field


@pytest.mark.parametrize("name", ["lmu_cs_tn", "hmu_cs_tk"])
def test_matches_the_independent_model(name):
    """Outcome, e_w and the rebounds of each pair agree with tests/independent_model.py, lane by
    lane, in lanes where the bookkeeping changes the series model's rebound counts too."""
    case = LIB.case(name)
    v = velocity_for_stokes(case, ST[::4])
    got = three_body(case, CURRENT, v, continuous_gaps=True)
    plain = three_body(case, CURRENT, v)
    changed = (plain.n_rebounds_12 != got.n_rebounds_12) | (plain.n_rebounds_23 != got.n_rebounds_23)
    assert changed.any()  # the sample holds lanes where the two bookkeepings differ
    for i, vi in enumerate(v):
        ref = im.series(RAW, name, float(vi), continuous_gaps=True)
        assert got.outcome_names[i] == ref.outcome, vi
        assert (got.n_rebounds_12[i], got.n_rebounds_23[i]) == ref.n_rebounds, vi
        assert got.e_w12[i] == pytest.approx(ref.e_w12, abs=1e-9)
        assert got.e_w23[i] == pytest.approx(ref.e_w23, abs=1e-9)
    # and the oracle itself tells the two bookkeepings apart where the package does
    i = int(np.flatnonzero(changed)[0])
    assert im.series(RAW, name, float(v[i])).n_rebounds == (plain.n_rebounds_12[i], plain.n_rebounds_23[i])


def test_cascade_end_is_exact():
    """Ending an agglomeration cascade by the deepest-gap bound changes nothing that running it
    collision by collision gives: outcome, e_w, the rebounds of each pair."""
    case = LIB.case("lmu_cs_tn")
    p12, p23 = build_pairs(case, CURRENT)
    v = velocity_for_stokes(case, ST)
    cut = series(p12, p23, CURRENT, v, masses=case.particle_masses, continuous_gaps=True)
    full = series(
        p12,
        p23,
        CURRENT,
        v,
        masses=case.particle_masses,
        continuous_gaps=True,
        cascade_shortcut=False,
        max_collisions=5000,
    )
    assert cut.shortcut.any() and not cut.capped.any() and not full.capped.any()
    # without the bound a cascade runs until round-off stops the relative speeds
    assert (full.n_collisions[cut.shortcut] > cut.n_collisions[cut.shortcut] + 20).all()
    for field in ("outcome", "n_rebounds_12", "n_rebounds_23"):
        assert np.array_equal(getattr(cut, field), getattr(full, field)), field
    assert np.allclose(cut.e_w12, full.e_w12, atol=1e-12) and np.allclose(cut.e_w23, full.e_w23, atol=1e-12)


def test_effect_summary_counts_lanes():
    case = LIB.case("lmu_cs_tn")
    e = continuous_gaps_effect(case, st_range=(0.5, 30.0), n_grid=240)
    v = velocity_for_stokes(case, ST)
    a, b = three_body(case, CURRENT, v), three_body(case, CURRENT, v, continuous_gaps=True)
    assert e["lanes"] == 240 and e["repeat_lanes"] == int(np.sum((a.n_collisions > 2) | (b.n_collisions > 2)))
    assert (
        e["rebound_count_changes"]
        == int(np.sum((a.n_rebounds_12 != b.n_rebounds_12) | (a.n_rebounds_23 != b.n_rebounds_23)))
        > 0
    )


def test_only_the_closed_form_runs_it():
    case = LIB.case("lmu_cs_tn")
    with pytest.raises(CradleInputError, match="continuous_gaps"):
        three_body(case, CURRENT, [0.5], solver="ode", continuous_gaps=True)
    with pytest.raises(CradleInputError, match="continuous_gaps"):
        series_evaluator(case, "simultaneous", continuous_gaps=True)

"""Every closed-form kernel against the results the kernel gave before it was made faster
(tests/solvers/data/closed_form_reference.npz, written by tools/make_closed_form_reference.py):
every three-body case of the library under every closed-form model, two-body and three-body,
St over 1e-2..1e4 with lanes a relative 1e-6 either side of each transition. Outcomes, criteria
and counts identical; a pair's e_w within 1e-12 relative, the gaps within 1e-11, a three-body e_w
within 1e-12 of the striker speed."""

from pathlib import Path

import numpy as np
import pytest

import cradle
from cradle.physics.models import MODELS, build_pairs, criteria_for

DATA = np.load(Path(__file__).with_name("data") / "closed_form_reference.npz")
LIB = cradle.load_library()
REL = 1e-12
#: the gaps as the comparison with the numpy oracle has them (test_closed_form_kernel.py): a final gap
#: near x_max is ill-conditioned (dI/dx -> 0 there), so a last-digit change of the rebound speed moves it more
GAP_REL = 1e-11
PAIR_EXACT = ("agglomerated", "criterion", "immediate", "phase", "status")
PAIR_CLOSE = {"e_w": REL, "rebound_gap": GAP_REL, "final_gap": GAP_REL}
SERIES_EXACT = (
    "outcome",
    "n_collisions",
    "capped",
    "shortcut",
    "first_criterion_12",
    "first_criterion_23",
    "solver_status",
    "n_rebounds_12",
    "n_rebounds_23",
)
SERIES_CLOSE = ("e_w12", "e_w23")
#: a three-body e_w is a difference of two final velocities over the striker speed: within 1e-12 of
#: that speed (its relative error is unbounded where the two velocities nearly agree)


def _sets(kind):
    tags, off = DATA[f"{kind}_tags"], DATA[f"{kind}_offsets"]
    return [(str(t), slice(int(off[i]), int(off[i + 1]))) for i, t in enumerate(tags)]


def _p_gt(kind, lanes, per_lane):
    p = DATA[f"{kind}_p_gt"][lanes]
    return p if per_lane else float(p[0])


def _assert_close(name, got, want, rel=REL):
    got, want = np.asarray(got, float), np.asarray(want, float)
    np.testing.assert_array_equal(np.isnan(got), np.isnan(want), err_msg=name)
    ok = ~np.isnan(want)
    np.testing.assert_allclose(got[ok], want[ok], rtol=rel, atol=0, err_msg=name)


def _by_case(kind):
    out: dict[str, list] = {}
    for i, (tag, lanes) in enumerate(_sets(kind)):
        out.setdefault(tag.split("/")[0], []).append((i, tag, lanes))
    return out


def test_the_stored_lanes_cover_what_they_claim():
    """All eight Table 2 cases, every closed-form model, St from 1e-2 to 1e4, every outcome of
    the series and both outcomes of a pair, and lanes either side of transitions."""
    cases = {t.split("/")[0] for t in DATA["series_tags"]}
    assert cases == {n for n, c in LIB.cases.items() if c.kind == "three_body"} and len(cases) == 8
    assert {t.split("/")[1] for t in DATA["pair_tags"]} == {n for n, m in MODELS.items() if m.solver == "closed_form"}
    st = DATA["series_st"]
    assert st.min() == pytest.approx(1e-2) and st.max() == pytest.approx(1e4)
    assert set(np.unique(DATA["series_outcome"]).tolist()) == {0, 1, 2, 3}
    assert DATA["pair_agglomerated"].any() and not DATA["pair_agglomerated"].all()
    near = np.abs(DATA["pair_st"][1:] / DATA["pair_st"][:-1] - (1 + 1e-6) / (1 - 1e-6)) < 1e-9
    assert near.sum() >= 100  # lanes bracketing a transition at 1e-6


@pytest.mark.parametrize("case", sorted(_by_case("pair")))
def test_two_body_closed_form_equals_stored_results(case):
    for i, tag, lanes in _by_case("pair")[case]:
        _, mname, _, k = tag.split("/")
        model = MODELS[mname]
        pair = build_pairs(LIB.case(case), model)[int(k)]
        per_lane = bool(DATA["pair_p_gt_per_lane"][i])
        st = DATA["pair_st"][lanes]
        got = cradle.solve_pair(
            pair, criteria_for(pair, model, _p_gt("pair", lanes, per_lane)), st * pair.stokes_velocity
        )
        for f in PAIR_EXACT:
            np.testing.assert_array_equal(getattr(got, f), DATA[f"pair_{f}"][lanes], err_msg=f"{tag} {f}")
        for f, rel in PAIR_CLOSE.items():
            _assert_close(f"{tag} {f}", getattr(got, f), DATA[f"pair_{f}"][lanes], rel)


@pytest.mark.parametrize("case", sorted(_by_case("series")))
def test_three_body_closed_form_equals_stored_results(case):
    c = LIB.case(case)
    for i, tag, lanes in _by_case("series")[case]:
        _, mname, _, cg = tag.split("/")
        model = MODELS[mname]
        p12, p23 = build_pairs(c, model)
        per_lane = bool(DATA["series_p_gt_per_lane"][i])
        got = cradle.series(
            p12,
            p23,
            model,
            DATA["series_st"][lanes] * p12.stokes_velocity,
            p_gt=_p_gt("series", lanes, per_lane),
            masses=c.particle_masses,
            continuous_gaps=bool(int(cg)),
        )
        for f in SERIES_EXACT:
            np.testing.assert_array_equal(getattr(got, f), DATA[f"series_{f}"][lanes], err_msg=f"{tag} {f}")
        for f in SERIES_CLOSE:
            np.testing.assert_allclose(
                getattr(got, f), DATA[f"series_{f}"][lanes], rtol=0, atol=REL, err_msg=f"{tag} {f}"
            )

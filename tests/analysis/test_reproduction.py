"""Reproduction report: verdicts are computed from the results and flip when a claim is made false."""

import math

import pytest

import cradle
import cradle.report.claims as R

LIB = cradle.load_library()


def _row(case, full, paper):
    return {
        "case": case,
        "predicted_full": full,
        "paper_predicted": paper,
        "experimental": "FA,RNC,FS",
        "st_c12": "5.0",
        "st_c23": "5.2",
    }


def test_claim1_verdict_follows_the_sequences():
    good = [_row("a", "FA,RNC,FS", "FA,RNC,FS"), _row("b", "FA,NC,RNC,FS", "FA,NC,RNC,FS")]
    assert R.claim_1(good).verdict == R.HOLDS
    half = [good[0], _row("b", "FA,NC,FS", "FA,NC,RNC,FS")]
    c = R.claim_1(half)
    assert c.verdict == R.PARTLY and "NC instead of RNC" in c.explanation
    assert R.claim_1([_row("a", "FA,NC", "FA,RNC,FS")]).verdict == R.NOT


def test_claim2_and_3_flip():
    assert R.claim_2(("FA", "NC"), ("FA", "RNC", "FS")).verdict == R.HOLDS
    assert R.claim_2(("FA", "NC", "FS"), ("FA", "RNC", "FS")).verdict == R.PARTLY
    assert R.claim_2(("FA", "RNC"), ("FA", "NC")).verdict == R.NOT
    assert R.claim_3(("FA", "NC"), ("FA", "RNC", "NC"), ("a", "b")).verdict == R.HOLDS
    assert R.claim_3(("FA", "NC", "FS"), ("FA", "NC"), ("a", "b")).verdict == R.NOT


def test_claim4_both_parts():
    p = [2e8, 3e8, 4e8, 5.5e8, 7e8, 9e8]
    rnc, nc = ("FA", "RNC", "FS"), ("FA", "NC", "FS")
    assert R.claim_4(p, [rnc, rnc, nc, nc, nc, nc]).verdict == R.HOLDS  # change at ~3.5e8: near the range
    assert R.claim_4(p, [rnc, nc, nc, nc, nc, nc]).verdict == R.PARTLY  # 3e8 wrong, change still near
    far = [1e7, 3e8, 4e8, 7e8, 2e9, 5e9]
    assert R.claim_4(far, [nc] * 5 + [rnc]).verdict == R.NOT  # 3e8 wrong, only change at ~3e9


def _pair(first, separated):
    names = ("none", "gt", "r", "b")
    return {"first": {n: first.get(n, 0) for n in names}, "separated": {n: separated.get(n, 0) for n in names}}


def test_claim5_read_literally_with_the_deciding_rebounds_beside_it():
    # x_gt first in every lane of both pairs (lanes without a rebound meet no criterion at all)
    ok = {"a": {"12": _pair({"none": 3, "gt": 5}, {"gt": 2}), "23": _pair({"gt": 8}, {"gt": 8})}}
    assert R.claim_5(ok).verdict == R.HOLDS
    # x_r comes first in one lane that then agglomerates: read literally the claim fails there,
    # the secondary (deciding rebounds) count still has x_gt deciding every separation
    quiet = {"a": {"12": _pair({"none": 3, "gt": 5, "r": 1}, {"gt": 2}), "23": _pair({"gt": 8}, {"gt": 8})}}
    assert R.claim_5(quiet).verdict == R.NOT
    text = R.claim_5(quiet).explanation
    assert (
        "x_gt comes first in every lane in 0 of 1" in text and "x_gt decides every such rebound in 1 of the 1" in text
    )
    assert R.claim_5({**ok, "b": quiet["a"]}).verdict == R.PARTLY
    # no pair separates: no deciding rebound, but the literal reading still decides
    none = {"a": {"12": _pair({"none": 3, "gt": 2}, {}), "23": _pair({"gt": 8}, {})}}
    assert R.claim_5(none).verdict == R.HOLDS and "1 cases have none" in R.claim_5(none).explanation
    assert R.claim_5({}).verdict == R.UNDECIDED


def test_claim5_verdict_pinned_to_independently_counted_first_criteria():
    """lmu_ss_tk under the series model at p_gt = 5.5e8 Pa: pair 1-2's first collision (the
    striker at v0 against ball 2 at rest) is counted here directly with the two-body solver at
    speeds across the experimental range: it reaches x_r first, never x_gt. The claim read
    literally therefore fails in that case, whatever pair 2-3 does."""
    import numpy as np

    from cradle.physics.models import build_pairs, criteria_for, get_model
    from cradle.solvers.base import CRITERION_NAMES
    from cradle.solvers.registry import solve_pair

    case = LIB.case("lmu_ss_tk")
    model = get_model("current")
    p12 = build_pairs(case, model)[0]
    v = np.linspace(*case.velocity_range, 12)
    res = solve_pair(p12, criteria_for(p12, model, 5.5e8), v, final_gap=True)
    codes = np.asarray(res.criterion)
    first = {name: int(np.sum(codes == k)) for k, name in enumerate(CRITERION_NAMES)}
    assert first["r"] > 0 and first["gt"] == 0
    separated = {name: 0 for name in CRITERION_NAMES}
    counts = {
        "lmu_ss_tk": {
            "12": {"first": first, "separated": separated},
            "23": {"first": {**separated, "gt": 12}, "separated": separated},
        },
        "other": {
            "12": {"first": {**separated, "gt": 12}, "separated": {**separated, "gt": 3}},
            "23": {"first": {**separated, "gt": 12}, "separated": {**separated, "gt": 3}},
        },
    }
    c = R.claim_5(counts)
    assert c.verdict == R.PARTLY
    assert c.numbers[0].startswith(f"lmu_ss_tk: x_r or x_b first in {first['r'] + first['b']} lanes")
    assert c.numbers[1].startswith("other: x_gt first in every lane")


def test_claim10_premise_absent_and_tested_elsewhere():
    from cradle.analysis.windows import Window

    assert R.claim_10({"l": []}).verdict == R.PREMISE_ABSENT
    small = Window("l", "RNC", 2e8, 10e-6, 4.2, 4.4, 12, 0.033, 0.5, 0)
    large = Window("l", "RNC", 2e8, 1e-6, 4.0, 4.3, 9, 0.16, 0.5, 0)
    v = R.claim_10({"l": []}, elsewhere=[small]).verdict
    assert v.startswith(R.PREMISE_ABSENT) and v.endswith(R.HOLDS)
    assert R.claim_10({"l": []}, elsewhere=[small, large]).verdict.endswith(R.PARTLY)


def test_claim6_and_8():
    good = [("visc", "h", "l", 4.0, 8.0, 5.0, 6.0)]
    assert R.claim_6(good).verdict == R.HOLDS
    assert R.claim_6([("visc", "h", "l", 9.0, 8.0, 5.0, 6.0)]).verdict == R.PARTLY
    assert R.claim_6([("visc", "h", "l", 9.0, 8.0, 7.0, 6.0)]).verdict == R.NOT
    assert R.claim_8({"a": 153.4, "b": 89.0}).verdict == R.HOLDS
    assert R.claim_8({"a": 153.4, "b": 2.0}).verdict == R.PARTLY  # 2x is not an order of magnitude


def test_claim7_undecidable_without_kd_and_flips_with_it():
    cur, drg = {"a": 3.4}, {"a": 4.7}
    c = R.claim_7(cur, drg, None)
    assert c.verdict == R.UNDECIDED and "kd2006" in c.explanation
    assert R.claim_7(cur, drg, {"a": (30.0, 0.87, 0.83)}).verdict == R.HOLDS
    assert R.claim_7(cur, drg, {"a": (30.0, 0.80, 0.83)}).verdict == R.PARTLY
    assert R.claim_7({"a": 5.0}, drg, {"a": (30.0, 0.80, 0.83)}).verdict == R.NOT


def test_claim9_10_11():
    g = {
        "paper": {"re_max": 0.0605, "ca_min": 3383.0, "re_case": "a", "ca_case": "b"},
        "x_0": {"re_max": 0.07, "ca_min": 100.0, "re_case": "a", "ca_case": "a"},
    }
    # 0.06 and 3400 are quoted to their digits: 0.0605 and 3383 are those numbers
    assert R.claim_9(g).verdict == R.HOLDS
    assert R.claim_9(g, primary="x_0").verdict == R.NOT
    g["paper"]["ca_min"] = 3300.0  # below what "3400" stands for
    assert R.claim_9(g).verdict == R.PARTLY
    g["paper"]["re_max"] = 0.066
    assert R.claim_9(g).verdict == R.NOT
    assert R._quoted_interval(0.06) == pytest.approx((0.055, 0.065))
    assert R._quoted_interval(3400.0) == pytest.approx((3350.0, 3450.0))
    assert R.claim_10({"l": [0.01, 0.03]}).verdict == R.HOLDS
    assert R.claim_10({"l": [0.01, 0.3]}).verdict == R.NOT
    same = {"a": {"nominal": ("FA", "RNC", "FS"), "x_b": ("FA", "RNC", "FS"), "+10um": ("FA", "RNC", "FS")}}
    assert R.claim_11(same).verdict == R.HOLDS
    diff = {"b": {"nominal": ("FA", "RNC", "FS"), "x_b": ("FA", "NC", "FS"), "+10um": ("FA", "RNC", "FS")}}
    assert R.claim_11({**same, **diff}).verdict == R.PARTLY


def test_sequence_over():
    from cradle.analysis.transitions import sequence_over

    tr = [(5.0, 2), (5.2, 3), (700.0, 1)]
    assert sequence_over(0, tr, 0.1, 20) == ("FA", "RNC", "FS")
    assert sequence_over(0, tr, 5.1, 1000) == ("RNC", "FS", "NC")


def test_x0_23_bounds_change_the_model_case():
    """The bound variants really run the model on a modified x_0,2-3 (not the nominal case)."""
    case = LIB.case("hmu_cs_tk")
    seqs = R.x0_23_bound_sequences([case], {case.name: (0.1, 30.0)})[case.name]
    from dataclasses import replace

    from cradle.analysis.boundaries import case_sequence

    assert seqs["nominal"] == case_sequence(case, st_range=(0.1, 30.0))[0]
    assert seqs["+10um"] == case_sequence(replace(case, x0_23=20e-6), st_range=(0.1, 30.0))[0]


def test_claim9_reproduces_the_papers_numbers_with_its_definitions():
    """Section 3.1 with x = x_0,1-2, the particle radius and the striker's initial speed, computed
    here by hand from the library's data over the eight cases' experimental speed ranges: the
    largest Re is at the top speed of the case with the largest x_0,1-2 v_max, the smallest Ca at
    the lowest speed of the case with the smallest v_min / x_0,1-2; they reproduce the paper's 0.06
    and 3400 to 1 %, and claim 9 holds on them."""
    names = ("hmu_ss_tk", "hmu_cs_tk", "hmu_ss_tn", "hmu_cs_tn", "lmu_ss_tk", "lmu_cs_tk", "lmu_ss_tn", "lmu_cs_tn")
    cases = [LIB.case(n) for n in names]
    re_hand = max(c.oil.density * c.velocity_range[1] * c.x0_12 / c.oil.viscosity for c in cases)
    ca_hand = min(
        3 * c.oil.viscosity * c.material.radius * c.velocity_range[0] / (c.oil.surface_tension * c.x0_12) for c in cases
    )
    assert re_hand == pytest.approx(0.06, rel=0.01) and ca_hand == pytest.approx(3400.0, rel=0.01)
    g = R.dimensionless_groups(cases, n_speeds=3)
    assert g["paper"]["re_max"] == pytest.approx(re_hand, rel=1e-12)
    assert g["paper"]["ca_min"] == pytest.approx(ca_hand, rel=1e-12)
    c = R.claim_9(g)
    assert c.verdict == R.HOLDS and c.numbers[0].startswith("the paper's definitions (x = x_0,1-2")
    assert any(n.startswith("variant: x = x_min, the reduced radius") for n in c.numbers)


def test_dimensionless_groups_against_hand_numbers():
    """x = x_0 reading: Re = rho v x0 / mu is largest at the top speed with the thickest 1-2 film."""
    case = LIB.case("hmu_ss_tk")
    g = R.dimensionless_groups([case], n_speeds=5)
    v = case.velocity_range[1]
    expected = case.oil.density * v * case.x0_12 / case.oil.viscosity
    assert g["x_0"]["re_max"] == pytest.approx(expected, rel=1e-12)
    lo = case.velocity_range[0]
    # smallest Ca with x = x0: the lowest speed over the thickest film that sees it (pair 1-2 at v0)
    a = case.material.radius / 2
    ca_12 = 3 * case.oil.viscosity * a * lo / (case.oil.surface_tension * case.x0_12)
    assert g["x_0"]["ca_min"] <= ca_12 * (1 + 1e-12)
    assert g["x_min"]["re_max"] < g["x_0"]["re_max"] and math.isfinite(g["x_min"]["ca_min"])


def test_render_contains_every_verdict():
    claims = [R.claim_8({"a": 150.0}), R.claim_7({"a": 1.0}, {"a": 2.0}, None)]
    text = R.render(claims)
    assert "**holds**" in text and "**not yet decidable**" in text and "## Claim 8" in text


def test_outcome_windows_find_rnc_that_the_nominal_inputs_lack():
    """lmu_cs_tn: no RNC window at p_gt = 5.5e8 Pa (St_c,2-3 < St_c,1-2), but one at 2e8 Pa;
    every window's lanes really have that outcome when evaluated directly."""
    import numpy as np

    import cradle
    from cradle.analysis.windows import outcome_windows

    case = cradle.load_library().case("lmu_cs_tn")
    assert outcome_windows(case, "RNC", [5.5e8]) == []
    (w,) = outcome_windows(case, "RNC", [2e8])
    assert 4.0 < w.st_lower < w.st_upper < 4.6 and w.n_points >= 2
    K = cradle.build_pairs(case, cradle.get_model("current"))[0].stokes_velocity
    st = np.geomspace(w.st_lower, w.st_upper, 5)
    res = cradle.collide(case, "current", st * K, p_gt=2e8)
    assert set(res.outcome_names) == {"RNC"}
    assert np.nanmax(res.e_w12) <= w.e_w12_max * (1 + 1e-9)

"""What sets St_c,2-3 < St_c,1-2 (the order study of model ehd-pv), the alpha sweep's reuse of the
band's traces, claim 13 decided from a synthetic model whose sequences are counted by hand, and a
film that would be solid at entry reported as such."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_piezoviscous import _row

import cradle
import cradle.analysis.piezoviscous as PV
import cradle.analysis.piezoviscous_alpha as A
from cradle.config.piezoviscous import check_config
from cradle.physics.parameters import OUTCOME_NAMES
from cradle.report.piezoviscous import claim_13
from cradle.report.piezoviscous_order import (
    FIRST_12,
    FIRST_23,
    NO_ORDER,
    order_finding,
    order_of,
    order_table_markdown,
    st_c_text,
)

LIB = cradle.load_library()


def test_order_of_two_critical_stokes_numbers():
    assert order_of(2.0, 1.5) == FIRST_23 and order_of(1.0, 2.0) == FIRST_12
    assert order_of(math.nan, 1.0) == FIRST_23  # 1-2 never separates in the traced range
    assert order_of(1.0, math.nan) == FIRST_12
    assert order_of(math.nan, math.nan) == NO_ORDER and order_of(2.0, 2.0) == NO_ORDER
    assert order_of(2.0, 1.5, flagged=1) == NO_ORDER
    assert st_c_text(math.nan, (0.1, 100)) == "> 100" and st_c_text(0.1, (0.1, 100)) == "≤ 0.1"
    assert st_c_text(1.2345, (0.1, 100)) == "1.234"


def _point(reading, alpha, c12, c23, flagged=0):
    return {
        "reading": reading,
        "alpha_per_GPa": alpha,
        "full": ["FA", "NC"],
        "in_range": ["FA", "NC"],
        "st_c12": c12,
        "st_c23": c23,
        "flagged": flagged,
        "transitions": [],
    }


def _order_row(case, sequential0=(math.nan, 1.0), flagged_seq0=0, iso23=0.11):
    """A row with the alpha sweep's alpha = 0 point (bridge reading), the nominal trace, and the
    order study: simultaneous (2.0 / 1.7 at alpha 0) and sequential readings; the films alone."""
    row = _row(case, 12000, ["FA", "RNC", "FS"], ["FA", "NC", "FS"], 2.9, 1.88)
    row["alpha_sweep"] = {
        "case": case,
        "barus": [
            {**_point("bridge", 0.0, 2.0, 1.9), "law": "barus"},
            {**_point("bridge", 15.0, 2.9, 1.88), "law": "barus"},
        ],
        "roelands": None,
        "matching_alpha_per_GPa": [],
        "experimental": ["FA", "RNC", "FS"],
    }
    row["order_study"] = {
        "alpha_per_GPa": [0.0, 15.0],
        "points": [
            _point("simultaneous", 0.0, 2.0, 1.7),
            _point("sequential", 0.0, *sequential0, flagged=flagged_seq0),
            _point("simultaneous", 15.0, 3.7, 1.7),
            _point("sequential", 15.0, 7.5, 0.4, flagged=5),
        ],
        "isolated_films": {
            "st_c": {"kd2006_12": 2.6, "kd2006_23": iso23, "ehd-pv_12": 2.7, "ehd-pv_23": 0.12},
            "failed": {"kd2006_12": 0, "kd2006_23": 0, "ehd-pv_12": 0, "ehd-pv_23": 8},
            "st_range": [0.001, 100.0],
        },
    }
    return row


def test_order_finding_is_decided_from_the_readings():
    """Counted by hand from the rows: at alpha = 0 the order holds in the bridge (2.0 / 1.9),
    simultaneous (2.0 / 1.7) and sequential (never / 1.0) readings of both cases, so the coupling
    does not set it; the sequential reading at the nominal alpha is flagged (undecided)."""
    rows = [_order_row("hmu_cs_tk"), _order_row("lmu_cs_tk")]
    text = order_finding(rows)
    assert text.startswith("**What sets St_c,2-3 < St_c,1-2.** Ball 2 feeling both films at once does not set")
    assert "St_c,2-3 < St_c,1-2 in 2 of 2 decided cases with the bridge liquid" in text
    assert "in 2 of 2 decided without it, and in 2 of 2 decided with the films one at a time" in text
    assert "0 of 0 decided (2 undecided: flagged lanes)" in text  # sequential, nominal alpha
    assert "lower St than the 1-2 film in 2 of 2 cases, so the order is already in the films" in text
    # simultaneous 2.0 < never and 1.7 > 1.0: drawn together; St_c,1-2 raised 2.0 -> 2.9 in both
    assert "in 2 of 2 cases. The pressure-dependent viscosity raises St_c,1-2" in text
    assert "in 2 of 2 cases, which widens the NC window" in text
    # the films one at a time in the opposite order in both cases: the coupling sets it
    flipped = [_order_row(c, sequential0=(1.0, 2.0), iso23=5.0) for c in ("hmu_cs_tk", "lmu_cs_tk")]
    text = order_finding(flipped)
    assert "Ball 2 feeling both films at once sets the order" in text and "already in the films" not in text
    mixed = [_order_row("hmu_cs_tk"), _order_row("lmu_cs_tk", sequential0=(1.0, 2.0))]
    assert "not set by one ingredient alike in every case" in order_finding(mixed)
    md = [
        [c.strip() for c in line.strip().strip("|").split("|")]
        for line in order_table_markdown(rows).splitlines()
        if line.startswith("| hmu_cs_tk")
    ]
    assert ["hmu_cs_tk", "0", "sequential", "FA, NC", "> 100", "1", "St_c,2-3 < St_c,1-2", "0"] in md
    assert ["hmu_cs_tk", "15", "sequential", "FA, NC", "7.5", "0.4", "undecided", "5"] in md
    assert ["hmu_cs_tk", "2.6", "0.11", "2.7", "0.12 (8 failed)"] in md
    assert order_finding([_row("hmu_cs_tk", 12000, ["FA"], ["FA"], 2.0, 1.0)]) == ""


def _fake_evaluator(case, options=None, flagged=None, timing=None, x_f23=None, calls=None):
    """Synthetic three-body model: 2-3 separates above St 1.5, 1-2 above 2 + alpha/(5 /GPa)."""
    a = options.alpha_per_Pa * 1e9

    def ev(st):
        st = np.atleast_1d(np.asarray(st, dtype=float))
        if calls is not None:
            calls.append(a)
        if timing is not None:
            timing.extend([0.0] * st.size)
        s12, s23 = st >= 2.0 + a / 5.0, st >= 1.5
        return np.where(s12 & s23, 3, np.where(s23, 1, np.where(s12, 2, 0))).astype(np.int8)

    return ev


def test_sweep_takes_a_point_from_an_equal_trace_instead_of_running_it(monkeypatch):
    calls: list = []
    monkeypatch.setattr(A, "three_body_evaluator", lambda case, **kw: _fake_evaluator(case, calls=calls, **kw))
    case = LIB.case("hmu_cs_tk")
    cfg = check_config({"alpha_sweep_per_GPa": [0, 10, 20], "alpha_sweep_n_grid": 6, "rtol": 1e-4})
    done = {
        "first": "FA",
        "full": ("FA", "NC", "FS"),
        "in_range": ("FA", "NC"),
        "st_c12": 4.0,
        "st_c23": 1.5,
        "transitions": [(1.5, "NC"), (4.0, "FS")],
        "flagged": 0,
    }
    traced = {
        "low": {**done, "law": "barus", "alpha_per_GPa": 10.0, "n_grid": 16},
        "high": {**done, "law": "barus", "alpha_per_GPa": 20.0, "n_grid": 4},  # coarser: run again
    }
    sw = A.alpha_sweep(case, cfg, 1.0, 5.0, traced=traced)
    assert sorted({round(a, 9) for a in calls}) == [0.0, 15.0, 20.0]  # 15: Roelands at the nominal alpha
    by = {p["alpha_per_GPa"]: p for p in sw["barus"]}
    assert by[10.0]["reused_from"] == "low" and by[10.0]["st_c12"] == 4.0 and by[10.0]["n_collisions"] == 0
    assert by[10.0]["in_range"] == ["FA", "NC"]  # a list, as the computed points (compared with the experiment)
    assert by[20.0]["reused_from"] is None and by[20.0]["st_c12"] == pytest.approx(6.0, rel=2e-4)
    assert by[0.0]["reused_from"] is None and sw["roelands"]["reused_from"] is None


def _sequence_by_hand(lo, hi, alpha_per_GPa):
    """The synthetic model's outcomes over [lo, hi] on a dense grid, runs collapsed (not traced)."""
    st = np.geomspace(lo, hi, 20001)
    s12, s23 = st >= 2.0 + alpha_per_GPa / 5.0, st >= 1.5
    codes = np.where(s12 & s23, 3, np.where(s23, 1, np.where(s12, 2, 0)))
    out = [OUTCOME_NAMES[int(codes[0])]]
    for c in codes[1:]:
        if OUTCOME_NAMES[int(c)] != out[-1]:
            out.append(OUTCOME_NAMES[int(c)])
    return out


def test_claim_13_is_decided_from_case_rows_of_a_model_counted_by_hand(monkeypatch):
    """case_row on a synthetic model (no viscosity dependence): the in-range sequences counted
    independently on a dense grid, and the trend (St_c lower at the higher viscosity) absent, give
    the verdict: 'does not hold' where no sequence matches, 'partly' where some do."""
    monkeypatch.setattr(PV, "three_body_evaluator", _fake_evaluator)
    cfg = check_config({"alpha_band": False, "alpha_sweep": False, "grid_error": False, "rtol": 1e-4, "n_grid": 8})
    rows = [PV.case_row(LIB.case(name), cfg) for name in ("hmu_cs_tk", "lmu_cs_tk")]
    matches = 0
    for r in rows:
        assert r["ehd_pv"]["nominal"]["st_c12"] == pytest.approx(5.0, rel=2e-4)
        want = _sequence_by_hand(r["st_exp_min"], r["st_exp_max"], 15.0)
        assert list(r["ehd_pv"]["nominal"]["in_range"]) == want
        matches += want == list(r["experimental"])
    claim = claim_13(rows)
    assert f"equal to the experiment's in {matches} of 2 cases" in claim.explanation
    assert "lower at the higher viscosity in 0 of 2 comparisons" in claim.explanation
    assert claim.verdict == ("does not hold" if matches == 0 else "partly")


def test_a_film_solid_at_entry_is_a_flagged_status_not_an_exception():
    """Barus bounds the reduced pressure by 1/alpha: a thin film struck fast needs more at the
    rigid entry than any pressure gives, so the collision ends 'film_solidified', agglomerated,
    and the common interface reports it as a failed lane (never a valid one)."""
    from cradle.physics.models import build_pairs, get_model
    from cradle.physics.piezoviscosity import ViscosityLaw
    from cradle.solvers.ehd.piezoviscous import PiezoviscousSettings, ehd_pv_collision
    from cradle.solvers.registry import solve_pair

    case = LIB.case("hmu_cs_tk")
    _, p23 = build_pairs(case, get_model("ehd-pv"), x_f23=case.x0_23)
    v = 100.0 * p23.stokes_velocity
    law = ViscosityLaw("barus", 15e-9)
    r = ehd_pv_collision(v, p23.reduced_mass, p23.reduced_radius, p23.viscosity, p23.theta, p23.film.x0, law)
    assert r.status == "film_solidified" and r.agglomerated and r.e_w == 0.0 and "rigid entry" in r.message
    res = solve_pair(p23, None, [v], solver="ehd-pv", options=PiezoviscousSettings(alpha_per_Pa=15e-9))
    assert res.status[0] != 0 and "film_solidified" in res.messages[0]

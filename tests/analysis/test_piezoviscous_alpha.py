"""The inverse question for alpha (the alpha sweep of model ehd-pv), its table, figure and the
claim-13 paragraph on the St_c shift; the film history behind the shift."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_piezoviscous import _row, _two_body_row

import cradle
import cradle.analysis.piezoviscous_alpha as A
from cradle.config.piezoviscous import check_config
from cradle.errors import CradleInputError
from cradle.report.piezoviscous import to_dataset
from cradle.report.piezoviscous_alpha import alpha_table_markdown, claim13_details, shift_paragraph

LIB = cradle.load_library()


def _fake_evaluator(case, options=None, flagged=None, timing=None):
    """Outcomes of a synthetic model: pair 2-3 separates above St 1.5, pair 1-2 above 2 + alpha/(5 /GPa),
    so the sequence along St is FA, NC, FS for alpha < 2.5 /GPa ... and FA, NC, FS shifted above."""
    a = options.alpha_per_Pa * 1e9

    def ev(st):
        st = np.atleast_1d(np.asarray(st, dtype=float))
        if timing is not None:
            timing.extend([0.0] * st.size)
        s12, s23 = st >= 2.0 + a / 5.0, st >= 1.5
        return np.where(s12 & s23, 3, np.where(s23, 1, np.where(s12, 2, 0))).astype(np.int8)

    return ev


def test_sweep_traces_every_alpha_and_answers_which_matches(monkeypatch):
    monkeypatch.setattr(A, "three_body_evaluator", _fake_evaluator)
    case = LIB.case("hmu_cs_tk")  # experiment: FA, RNC, FS
    cfg = check_config(
        {"alpha_sweep_per_GPa": [10, 0, 5], "alpha_sweep_n_grid": 6, "rtol": 1e-4, "st_range": [0.5, 10.0]}
    )
    sw = A.alpha_sweep(case, cfg, 1.0, 5.0)
    assert [p["alpha_per_GPa"] for p in sw["barus"]] == [0.0, 5.0, 10.0]  # ascending
    for p, a in zip(sw["barus"], (0.0, 5.0, 10.0)):
        assert p["st_c12"] == pytest.approx(2.0 + a / 5.0, rel=2e-4) and p["st_c23"] == pytest.approx(1.5, rel=2e-4)
        assert p["in_range"] == ["FA", "NC", "FS"]
    assert sw["matching_alpha_per_GPa"] == [] and sw["roelands"] is not None
    assert A.sweep_answer([sw]).startswith("No swept alpha (0-10 /GPa (3 values, Barus))")
    assert A.is_monotone([p["st_c12"] for p in sw["barus"]]) == "rising"
    assert A.is_monotone([1.0, 3.0, 2.0]) == "not monotone" and A.is_monotone([math.nan]) == "undecided"
    hit = {**sw, "matching_alpha_per_GPa": [5.0]}
    assert "in 1 of 2 cases (hmu_cs_tk: alpha = 5 /GPa)" in A.sweep_answer([hit, sw])


def test_sweep_keys_are_validated():
    for section, key in (
        ({"alpha_sweep_per_GPa": []}, "alpha_sweep_per_GPa"),
        ({"alpha_sweep_per_GPa": [0, -1]}, "alpha_sweep_per_GPa[1]"),
        ({"alpha_sweep_per_GPa": [5, 5]}, "alpha_sweep_per_GPa"),
        ({"alpha_sweep_roelands": 1}, "alpha_sweep_roelands"),
        ({"alpha_sweep_n_grid": 2}, "alpha_sweep_n_grid"),
    ):
        with pytest.raises(CradleInputError) as exc:
            check_config(section)
        assert str(exc.value).startswith(f"piezoviscous.{key}:")
    assert len(check_config({}).alpha_sweep_per_GPa) >= 6 and check_config({}).alpha_sweep_per_GPa[-1] >= 40


def _sweep_row(case, st_c12_by_alpha, exp=("FA", "RNC", "FS")):
    row = _row(case, 12000, list(exp), ["FA", "NC", "FS"], st_c12_by_alpha[15.0], 1.9)
    pts = [
        {
            "law": "barus",
            "alpha_per_GPa": a,
            "first": "FA",
            "full": ["FA", "NC", "FS"],
            "in_range": ["FA", "RNC", "FS"] if a == 30.0 else ["FA", "NC", "FS"],
            "st_c12": s,
            "st_c23": 1.9,
            "transitions": [(1.9, "NC"), (s, "FS")],
            "flagged": 0,
            "n_collisions": 9,
            "cpu_s": 1.0,
        }
        for a, s in sorted(st_c12_by_alpha.items())
    ]
    row["alpha_sweep"] = {
        "case": case,
        "experimental": list(exp),
        "barus": pts,
        "roelands": {**pts[-1], "law": "roelands"},
        "matching_alpha_per_GPa": [30.0] if 30.0 in st_c12_by_alpha else [],
        "roelands_matches": False,
    }
    return row


def test_table_paragraph_and_dataset_say_what_the_sweep_found():
    rows = [_sweep_row("hmu_cs_tk", {0.0: 2.0, 15.0: 2.94, 30.0: 3.2})]
    md = alpha_table_markdown(rows)
    line = next(x for x in md.splitlines() if x.startswith("| hmu_cs_tk"))
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells == [
        "hmu_cs_tk",
        "FA, RNC, FS",
        "FA, NC, FS; 2 / 1.9",
        "FA, NC, FS; 2.94 / 1.9",
        "**FA, RNC, FS**; 3.2 / 1.9",
        "**FA, RNC, FS**; 3.2 / 1.9",
    ]
    two = _two_body_row("tb_hmu_ss")
    two["st_c"] = {"ehd-pv": 2.39, "kd2006": 2.261, "current": 3.0}
    text = shift_paragraph(rows, [two])
    assert "St_c rises with the pressure-dependent viscosity" in text
    assert "2.261 (kd2006) -> 2.39" in text and "+5.7 %" in text and "+47.0 %" in text
    assert "Barnocky & Davis (1989)" in text and "rising" in text
    two["st_c"]["ehd-pv"] = 2.0
    assert "differs between cases (1 rise, 1 fall)" in shift_paragraph(rows, [two])
    assert "inverse question for alpha" in claim13_details(rows, [two])
    ds = to_dataset(rows, [two], [], check_config({}))
    assert ds["sweep_st_c12"].sel(case="hmu_cs_tk").values.tolist() == [2.0, 2.94, 3.2]
    assert ds["alpha_sweep"].attrs["units"] == "Pa-1" and ds["alpha_sweep"].values[-1] == pytest.approx(3e-8)
    assert ds["sweep_sequence_in_range"].sel(case="hmu_cs_tk").values[-1] == "FA, RNC, FS"


def test_alpha_sweep_figure_has_a_panel_per_case():
    import matplotlib.pyplot as plt

    from cradle.plot.piezoviscous_alpha import fig_alpha_sweep

    rows = [_sweep_row(c, {0.0: 2.0, 15.0: 2.94, 30.0: 3.2}) for c in ("hmu_cs_tk", "lmu_cs_tk")]
    fig = fig_alpha_sweep(rows)
    visible = [a for a in fig.axes if a.get_visible()]
    assert len(visible) == 2 and all("alpha" in a.get_xlabel() for a in visible)
    assert "match: 30" in visible[0].get_title()
    plt.close(fig)


def test_film_history_shows_the_frozen_centre():
    """tb_hmu_ss just above its ehd-pv St_c: under ehd-pv the film centre freezes (a positive frozen
    radius): from the onset to the largest frozen radius the central thickness stays within 2 %
    while the thinnest point falls by more than 10 % (a dimple), and before the film thaws the
    centre has drained by more than 30 %; kd2006 never freezes; the energy bound never rises."""
    case = LIB.case("tb_hmu_ss")
    h = A.film_history(case, "barus", case.oil.pressure_viscosity, 2.5, n_radial=24)
    pv, kd = h["ehd-pv"], h["kd2006"]
    assert pv["status"] == kd["status"] == "ok"
    assert max(pv["frozen_radius"]) > 0 and max(kd["frozen_radius"]) == 0
    fr, ha, hm = (np.asarray(pv[k]) for k in ("frozen_radius", "h_axis", "h_min"))
    on = np.nonzero(fr > 0)[0]
    k = int(np.argmax(fr))
    assert abs(ha[k] / ha[on[0]] - 1) < 0.02 and hm[k] < 0.9 * hm[on[0]]
    assert ha[on[-1]] < 0.7 * ha[on[0]]
    for d in (pv, kd):
        e = np.asarray(d["energy_bound"])
        assert np.all(np.diff(e) <= 1e-6 * e[0])

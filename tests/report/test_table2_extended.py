"""The extended Table 2: CSV round trip and the robustness / simultaneous columns and the match columns."""

import math

from markdown_support import markdown_tables

from cradle.report.table2 import (
    COLUMNS,
    EXTENDED_COLUMNS,
    UNDECIDED,
    extend_rows,
    rows_from_csv,
    to_csv,
    to_markdown,
)


def _row(case, st_c12=4.99470706123, flagged=0):
    r = {c: "" for c in COLUMNS}
    r.update(
        case=case,
        viscosity_cP=12000.0,
        material="chrome_steel_52100",
        x0_12_um=412.0,
        x0_23_um=10.0,
        x_excess_23_um=1534.0,
        v_min=0.22,
        v_max=0.65,
        experimental="FA,RNC,FS",
        paper_predicted="FA,RNC,FS",
        predicted_in_range="FA",
        predicted_full="FA,RNC,FS",
        st_c12=st_c12,
        st_c23=5.2150598561,
        v_c12=1.35615,
        v_c23=1.41598,
        matches_paper=True,
        matches_experiment_in_range=False,
        matches_experiment_order=True,
        model="current",
        p_gt=5.5e8,
        x_f23_um=math.nan,
        solver="closed_form",
        flagged=flagged,
        notes="",
    )
    return r


def test_csv_round_trip_is_exact():
    rows = [_row("a"), _row("b", st_c12=math.nan, flagged=3)]
    back = rows_from_csv(to_csv(rows))
    for r, b in zip(rows, back):
        for c in COLUMNS:
            if isinstance(r[c], float) and math.isnan(r[c]):
                assert math.isnan(b[c])
            else:
                assert b[c] == r[c], c


def test_extend_fills_known_cases_and_leaves_others_empty():
    rows = [_row("a"), _row("b")]
    sim = [
        {
            "case": "a",
            "simultaneous_full": "FA,RNC,FS",
            "simultaneous_st_c12": "3.711769476",
            "simultaneous_st_c23": "4.47938928",
        }
    ]
    ext = extend_rows(rows, {"a": "robust: FA 0.2-4.53"}, sim)
    assert ext[0]["robustness"] == "robust: FA 0.2-4.53" and ext[0]["simultaneous_st_c12"] == 3.711769476
    assert ext[1]["robustness"] == "" and ext[1]["simultaneous_full"] == ""
    assert math.isnan(ext[1]["simultaneous_st_c23"])
    md = to_markdown(ext, "t", EXTENDED_COLUMNS)
    assert "simultaneous_st_c12" in md and "3.71177" in md
    assert rows[0].get("robustness") is None  # the input rows are not modified


def test_match_columns_compare_in_range_and_order_separately():
    """In-range and order matches are separate columns; an undecided one survives CSV and Markdown."""
    rows = [
        dict(_row(c), matches_experiment_in_range=m, matches_experiment_order=o)
        for c, m, o in (("a", True, True), ("b", False, True), ("c", None, False))
    ]
    back = rows_from_csv(to_csv(rows))
    assert [r["matches_experiment_in_range"] for r in back] == [True, False, None]
    assert [r["matches_experiment_order"] for r in back] == [True, True, False]
    (table,) = markdown_tables(to_markdown(rows))
    assert [r["matches_experiment_in_range"] for r in table] == ["yes", "no", UNDECIDED]
    assert [r["matches_experiment_order"] for r in table] == ["yes", "yes", "no"]

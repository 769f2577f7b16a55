"""results/table2.md is the paper's Table 2: its columns in its order, the model, p_gt and x_f23
only where rows differ, a flags column; every other column stays in the CSV."""

import math

from markdown_support import markdown_tables

from cradle.report.table2 import COLUMNS, MARKDOWN_COLUMNS, rows_from_csv, to_csv, to_markdown

PAPER = [
    "case",
    "viscosity_cP",
    "material",
    "x0_12_um",
    "x0_23_um",
    "experimental",
    "paper_predicted",
    "predicted_in_range",
    "predicted_full",
    "st_c12",
    "st_c23",
    "matches_paper",
    "matches_experiment_in_range",
    "matches_experiment_order",
    "flags",
]


def _row(case, **kw):
    row = {c: "" for c in COLUMNS}
    row.update(
        case=case,
        viscosity_cP=12000.0,
        material="chrome steel",
        x0_12_um=412.0,
        x0_23_um=10.0,
        x_excess_23_um=600.0,
        v_min=0.2,
        v_max=1.0,
        experimental="FA,RNC",
        paper_predicted="FA,RNC",
        predicted_in_range="FA,RNC",
        predicted_full="FA,RNC,FS",
        st_c12=3.25,
        st_c23=7.5,
        v_c12=0.3,
        v_c23=0.7,
        matches_paper=False,
        matches_experiment_in_range=True,
        matches_experiment_order=None,
        model="current",
        p_gt=5.5e8,
        x_f23_um=math.nan,
        solver="closed_form",
        flagged=0,
        notes="",
    )
    row.update(kw)
    return row


def test_the_markdown_holds_the_papers_columns_only():
    rows = [_row("hmu_cs_tk"), _row("lmu_cs_tn", flagged=2, notes="2 flagged lanes; St_c,1-2 below the grid")]
    (table,) = markdown_tables(to_markdown(rows, "Table 2"))
    assert list(table[0]) == PAPER
    assert [r["flags"] for r in table] == ["none", "⚠ 2 flagged lanes; St_c,1-2 below the grid"]
    assert [r["matches_experiment_order"] for r in table] == ["undecided", "undecided"]
    assert table[0]["st_c12"] == "3.25" and table[0]["predicted_full"] == "FA,RNC,FS"
    # the CSV keeps every column
    back = rows_from_csv(to_csv(rows))
    assert list(back[0]) == list(COLUMNS) and back[1]["flagged"] == 2 and back[0]["v_c23"] == 0.7
    assert set(COLUMNS) - set(MARKDOWN_COLUMNS) >= {"x_excess_23_um", "v_min", "v_c12", "solver", "notes"}


def test_model_and_p_gt_appear_only_where_rows_differ():
    rows = [_row("a", model="current"), _row("a", model="drg2002"), _row("b", model="current")]
    (table,) = markdown_tables(to_markdown(rows))
    assert list(table[0])[:3] == ["case", "model", "viscosity_cP"]
    assert [r["model"] for r in table] == ["current", "drg2002", "current"]
    rows = [_row("a", p_gt=4e8), _row("a", p_gt=7e8)]
    (table,) = markdown_tables(to_markdown(rows))
    assert list(table[0])[:3] == ["case", "p_gt", "viscosity_cP"] and "model" not in table[0]

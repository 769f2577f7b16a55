"""The chain report shows the models' validity flags of the `chains:` datasets: the tables mark
exactly the flagged St_c, the figures draw exactly those open, and the paragraph's statements follow
the flags. Small synthetic datasets (no solver runs)."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from cradle.analysis.chains import outside_stokes
from cradle.physics.validity import VALIDITY_BIT, ValidityThresholds
from cradle.plot.chains import fig_chain_outcomes, fig_chain_st_c, fig_models_st_c, fig_striker_st_c, fig_wall_vs_sphere
from cradle.report.chains import (
    beyond_the_paper,
    cradle_table_markdown,
    striker_table_markdown,
    validity_clause,
    wall_table_markdown,
)

RE, CA = VALIDITY_BIT["reynolds"], VALIDITY_BIT["capillary"]
ST = np.geomspace(0.1, 1000.0, 41)
LEAVE_AT = 10.0  # lanes above this St of contact 1-2 are flagged (reynolds)


def cradle_ds(st_c_bits=None) -> xr.Dataset:
    """Chains of N = 2 … 5: striker St_c 4 + N, last contact 5 + N, interior 1e5; the last ball leaves
    exactly above its St_c; contact 1-2 of every lane flagged above ``LEAVE_AT``."""
    ns = np.array([2, 3, 4, 5])
    nc = 4
    st_c = np.full((4, nc), np.nan)
    for i, n in enumerate(ns):
        st_c[i, : n - 1] = 1e5
        st_c[i, 0] = 4.0 + n
        st_c[i, n - 2] = 5.0 + n if n > 2 else 4.0 + n
    bits = np.zeros((4, nc), np.int8) if st_c_bits is None else np.asarray(st_c_bits, np.int8)
    last = np.array([(ST >= st_c[i, n - 2]).astype(np.int8) for i, n in enumerate(ns)])
    outside = np.zeros((4, ST.size, nc), np.int8)
    outside[:, ST > LEAVE_AT, 0] = RE
    agg = np.zeros((4, ST.size, nc), np.int8)
    return xr.Dataset(
        {
            "st_c": (("n_bodies", "contact"), st_c),
            "st_c_chain": (("n_bodies", "contact"), st_c.copy()),
            "st_c_searched": (("n_bodies", "contact"), np.zeros((4, nc), np.int8)),
            "st_c_outside_validity": (("n_bodies", "contact"), bits),
            "last_ball_leaves": (("n_bodies", "stokes"), last),
            "outside_validity": (("n_bodies", "stokes", "contact"), outside),
            "agglomerated": (("n_bodies", "stokes", "contact"), agg),
            "sequence": ("n_bodies", np.array(["12", "123", "1234", "12345"], dtype=object)),
        },
        coords={"n_bodies": ns, "stokes": ST, "contact": np.arange(1, nc + 1), "material": ((), "steel")},
        attrs={"model": "current", "solver": "closed_form", "p_gt_Pa": 1e9},
    )


def flagged_default():
    """Interior contacts (reynolds) and N = 5's last contact (reynolds + capillary) flagged."""
    bits = np.zeros((4, 4), np.int8)
    bits[2, 1] = RE  # N = 4, contact 2-3 (interior)
    bits[3, 1:3] = RE  # N = 5, interior
    bits[3, 3] = RE | CA  # N = 5, last contact
    return bits


def table_cells(md: str) -> list[list[str]]:
    return [[c.strip() for c in ln.strip("|").split("|")] for ln in md.splitlines()[2:] if ln.startswith("|")]


def test_outside_stokes_gives_the_runs_of_flagged_grid_points():
    st = np.arange(1.0, 9.0)
    bits = np.array([0, RE, RE, 0, 0, CA, RE, RE])
    assert outside_stokes(st, bits) == [(2.0, 3.0, RE), (6.0, 8.0, RE | CA)]
    assert outside_stokes(st, np.zeros(8)) == []
    # per contact: any contact's bit flags the lane; padding (-1) is not a bit
    two = np.stack([np.where(st > 6, RE, 0), np.where(st < 2, CA, -1)], axis=-1)
    assert outside_stokes(st, two) == [(1.0, 1.0, CA), (7.0, 8.0, RE)]


def test_cradle_table_marks_exactly_the_flagged_st_c():
    md = cradle_table_markdown(cradle_ds(flagged_default()))
    rows = table_cells(md)
    assert [r[0] for r in rows] == ["2", "3", "4", "5"]
    # striker never flagged; last contact only at N = 5, with its own mark (two checks)
    assert not any("†" in r[1] or "‡" in r[1] for r in rows)
    assert [("‡" in r[3]) for r in rows] == [False, False, False, True]
    assert [("†" in r[3]) for r in rows] == [False, False, False, False]
    assert [("†" in r[2]) for r in rows] == [False, False, True, True]
    assert "† Outside the models' validity" in md and "fails the reynolds check " in md
    assert "‡ Outside" in md and "reynolds, capillary checks" in md
    # the lanes' St outside validity: the first grid point above LEAVE_AT, to the top
    first = ST[ST > LEAVE_AT][0]
    assert all(r[-1] == f"St >= {first:.4g} (reynolds)" for r in rows)


def test_cradle_table_has_no_marks_when_nothing_is_flagged():
    md = cradle_table_markdown(cradle_ds())
    assert "†" not in md and "Outside the models' validity" not in md


def test_partial_interior_flags_say_how_many():
    bits = np.zeros((4, 4), np.int8)
    bits[3, 1] = RE  # N = 5: one of two interior contacts
    rows = table_cells(cradle_table_markdown(cradle_ds(bits)))
    assert rows[3][2].endswith("† (1 of 2)") and "†" not in rows[2][2]


def wall_ds(bits) -> xr.Dataset:
    outside = np.zeros((2, ST.size), np.int8)
    outside[0, ST > 8.0] = RE
    outside[1, ST > 16.0] = RE
    return xr.Dataset(
        {
            "st_c": ("case", np.array([2.5, 3.4])),
            "st_c_searched": ("case", np.zeros(2, np.int8)),
            "st_c_outside_validity": ("case", np.asarray(bits, np.int8)),
            "velocity_c": ("case", np.array([0.7, 1.0])),
            "e_w": (("case", "stokes"), np.tile(np.clip(1 - 3 / ST, 0, None), (2, 1))),
            "outside_validity": (("case", "stokes"), outside),
            "wall": ("case", np.array([1, 0], np.int8)),
            "reduced_mass": ("case", np.array([0.01, 0.005])),
            "reduced_radius": ("case", np.array([6e-3, 3e-3])),
        },
        coords={"case": ["on_wall", "on_sphere"], "stokes": ST},
        attrs={"model": "current", "solver": "closed_form", "p_gt_Pa": 1e9},
    )


def test_wall_table_and_paragraph_follow_the_flags():
    rows = table_cells(wall_table_markdown(wall_ds([0, RE])))
    assert "†" not in rows[0][4] and rows[1][4].endswith("†")
    assert rows[0][-1].startswith(f"St >= {ST[ST > 8.0][0]:.4g}")
    inside = beyond_the_paper(None, wall_ds([0, 0]), None)
    assert "the two St_c lie inside the models' validity at every target." in inside
    outside = beyond_the_paper(None, wall_ds([0, RE]), None)
    assert "outside for target = sphere (reynolds)" in outside
    assert "rests on values outside the models' assumptions" in outside


def striker_ds(bits) -> xr.Dataset:
    r = np.array([0.5, 1.0, 2.0])
    st_c = np.array([[3.0, 18.0], [5.0, 6.0], [70.0, 4.0]])
    return xr.Dataset(
        {
            "st_c": (("radius_ratio", "contact"), st_c),
            "st_c_chain": (("radius_ratio", "contact"), st_c * 1.5),
            "st_c_searched": (("radius_ratio", "contact"), np.zeros((3, 2), np.int8)),
            "st_c_outside_validity": (("radius_ratio", "contact"), np.asarray(bits, np.int8)),
            "sequence": ("radius_ratio", np.array(["1|2|3", "12|3", "1|23"], dtype=object)),
        },
        coords={"radius_ratio": r, "contact": [1, 2], "contact_label": ("contact", ["1-2", "2-3"])},
        attrs={"model": "current", "solver": "closed_form", "p_gt_Pa": 1e9},
    )


def test_striker_table_and_paragraph_follow_the_flags():
    bits = [[0, RE], [0, 0], [RE, 0]]
    rows = table_cells(striker_table_markdown(striker_ds(bits)))
    assert [("†" in r[1]) for r in rows] == [False, False, True]
    assert [("†" in r[2]) for r in rows] == [True, False, False]
    assert [("†" in r[3]) for r in rows] == [True, False, False]
    text = beyond_the_paper(None, None, striker_ds(bits))
    assert "St_c,1-2 lie inside the models' validity for radius ratio = 0.5, 1 and outside for radius ratio = 2" in text
    assert "St_c,2-3 lie inside the models' validity for radius ratio = 1, 2 and outside for radius ratio = 0.5" in text
    assert "the NC window closes at a St_c,1-2 outside validity for radius ratios 2" not in text  # 2: no NC
    bits_nc = [[0, 0], [RE, 0], [0, 0]]  # ratio 1 has the NC window (12|3)
    assert "NC window closes at a St_c,1-2 outside validity for radius ratios 1." in beyond_the_paper(
        None, None, striker_ds(bits_nc)
    )
    clean = beyond_the_paper(None, None, striker_ds(np.zeros((3, 2))))
    assert "every NC window closes at a St_c,1-2 inside validity" in clean
    assert "St_c,1-2 lie inside the models' validity at every radius ratio" in clean


def test_paragraph_changes_with_the_flags():
    clean = beyond_the_paper(cradle_ds(), None, None)
    assert "All of these conclusions rest on St_c inside validity." in clean
    assert "the last contact's St_c lie inside the models' validity at every N" in clean
    flagged = beyond_the_paper(cradle_ds(flagged_default()), None, None)
    assert "All of these conclusions" not in flagged
    assert "the striker's St_c lie inside the models' validity at every N" in flagged
    assert "the last contact's St_c lie inside the models' validity for N = 2, 3, 4 and outside for N = 5" in flagged
    assert "the last ball's leaving rests on St_c outside validity for N = 5" in flagged
    assert "the interior contacts' St_c lie outside the models' validity at every N (reynolds)" in flagged
    assert f"decided only below St {ST[ST > LEAVE_AT][0]:.4g}" in flagged
    # a dataset without flags says so rather than claiming validity
    bare = cradle_ds().drop_vars(["st_c_outside_validity"])
    assert "Not decided: the dataset carries no validity flags" in beyond_the_paper(bare, None, None)


def test_second_model_order_rests_on_flagged_striker():
    sim = cradle_ds()
    sim.attrs["model"] = "simultaneous"
    sim["st_c_chain"].values[2:, 0] = 100.0  # N = 4, 5: the striker leaves after the last ball
    sim["st_c"].values[2:, 0] = 100.0
    text = beyond_the_paper(None, None, None, sim)
    assert "lower striker speed than the striker for N = 4, 5" in text and "rests on the striker's" not in text
    sim["st_c_outside_validity"].values[2:, 0] = RE
    text = beyond_the_paper(None, None, None, sim)
    assert "the last ball leaving before the striker rests on the striker's St_c outside validity for N = 4, 5" in text


def test_validity_clause_leaves_undecided_st_c_out():
    assert validity_clause("x", "N", [2, 3], [math.nan, math.nan], [0, 0]) == "x: undecided"
    assert validity_clause("x", "N", [2, 3], [1.0, math.nan], [0, RE]) == (
        "x lie inside the models' validity at every N"
    )


def open_and_filled(ax, marker):
    """(x, y) of the open and of the filled markers drawn with ``marker``."""
    opened, filled = [], []
    for ln in ax.get_lines():
        if ln.get_marker() != marker:
            continue
        pts = [(float(a), float(b)) for a, b in zip(ln.get_xdata(), ln.get_ydata())]
        (opened if ln.get_markerfacecolor() == "white" else filled).extend(pts)
    return opened, filled


def test_st_c_figure_opens_exactly_the_flagged_points():
    ds = cradle_ds(flagged_default())
    fig = fig_chain_st_c(ds)
    ax = fig.axes[0]
    opened, filled = open_and_filled(ax, "s")  # the last contact: every point drawn, N = 5 open
    assert opened == [(5, 10.0)] and sorted(filled) == [(2, 6.0), (3, 8.0), (4, 9.0), (5, 10.0)]
    opened, filled = open_and_filled(ax, "o")  # the striker
    assert opened == [] and len(filled) == 4
    opened, filled = open_and_filled(ax, "^")  # interior: N = 4 one, N = 5 two
    assert sorted(opened) == [(4, 1e5), (5, 1e5), (5, 1e5)] and len(filled) == 3
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "St_c outside the models' validity (fails reynolds, capillary)" in labels
    assert "lanes outside the models' validity (St of contact 1-2)" in labels
    # one hatched bar per chain, from the first flagged grid point up
    bars = [p for p in ax.patches if p.get_hatch() == "///"]
    assert len(bars) == 4 and all(math.isclose(b.get_y(), ST[ST > LEAVE_AT][0]) for b in bars)
    plt.close(fig)
    clean = fig_chain_st_c(cradle_ds())
    assert open_and_filled(clean.axes[0], "s")[0] == []
    assert not any("outside" in t.get_text() for t in clean.axes[0].get_legend().get_texts()[:-1])
    plt.close(clean)


def test_outcomes_figure_hatches_exactly_the_flagged_contacts():
    ds = cradle_ds()
    fig = fig_chain_outcomes(ds)
    hatched = [p for p in fig.axes[0].patches if p.get_hatch() == "xxx"]
    assert len(hatched) == 4  # contact 1-2 of each chain
    assert all(math.isclose(p.get_x(), ST[ST > LEAVE_AT][0]) for p in hatched)
    plt.close(fig)
    ds["outside_validity"].values[:] = 0
    fig = fig_chain_outcomes(ds)
    assert not [p for p in fig.axes[0].patches if p.get_hatch() == "xxx"] and fig.axes[0].get_legend() is None
    plt.close(fig)


def test_wall_striker_and_models_figures_mark_the_flags():
    fig = fig_wall_vs_sphere(wall_ds([0, RE]))
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "St_c = 3.4, outside the models' validity (fails reynolds)" in labels and "St_c = 2.5" in labels
    assert sum(lab.startswith("outside the models' validity from St") for lab in labels) == 2
    plt.close(fig)
    fig = fig_striker_st_c(striker_ds([[0, RE], [0, 0], [RE, 0]]))
    opened, _ = open_and_filled(fig.axes[0], "o")
    assert sorted(opened) == [(0.5, 18.0), (2.0, 70.0)]
    opened, _ = open_and_filled(fig.axes[0], "D")
    assert opened == [(0.5, 27.0)]
    plt.close(fig)
    other = cradle_ds()
    other.attrs["model"] = "simultaneous"
    other["st_c_outside_validity"].values[3, 0] = RE
    fig = fig_models_st_c(cradle_ds(), other)
    opened, _ = open_and_filled(fig.axes[0], "s")
    assert opened == [(5, 9.0)]
    assert open_and_filled(fig.axes[0], "o")[0] == []
    plt.close(fig)


def test_footnotes_name_the_thresholds_the_dataset_was_judged_against():
    ds = cradle_ds(flagged_default())
    ds.attrs.update(ValidityThresholds(re_max=0.05, ca_min=25.0).attrs())
    md = cradle_table_markdown(ds)
    assert "fails the reynolds (Re > 0.05) check " in md
    assert "reynolds (Re > 0.05), capillary (Ca < 25) checks" in md
    # without stored thresholds the footnote names the checks only (no value is guessed)
    plain = cradle_table_markdown(cradle_ds(flagged_default()))
    assert "Re >" not in plain and "fails the reynolds check " in plain


def test_thresholds_round_trip_through_dataset_attributes():
    t = ValidityThresholds(re_max=0.02, ca_min=3.0, gap_ratio_max=0.05, stokes_resolution=100.0)
    assert ValidityThresholds.from_attrs(t.attrs()) == t
    partial = t.attrs()
    del partial["validity_ca_min"]
    assert ValidityThresholds.from_attrs(partial) is None

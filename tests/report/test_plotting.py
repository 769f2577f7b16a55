"""Figures: each plotting function on small synthetic datasets; the regime tracer against closed forms."""

import math

import matplotlib
import numpy as np
import pytest
import xarray as xr

matplotlib.use("Agg")

import cradle  # noqa: E402
import cradle.plot.figures as plotting  # noqa: E402
from cradle.analysis.boundaries import (  # noqa: E402
    case_sequence,
    critical_table,
    regime_boundaries,
    two_body_critical_stokes,
)
from cradle.analysis.transitions import critical_stokes, first_separation, trace_rows  # noqa: E402
from cradle.io.analysis_datasets import dataset_from_parts  # noqa: E402
from cradle.physics.models import build_two_body_pair, get_model  # noqa: E402
from cradle.physics.parameters import OUTCOME_NAMES, TwoBodyCase  # noqa: E402

LIB = cradle.load_library()
CASES3 = ["hmu_cs_tk", "lmu_cs_tk", "hmu_ss_tn", "lmu_ss_tn", "hmu_ss_tk", "lmu_cs_tn", "hmu_cs_tn", "lmu_ss_tk"]


def _three_body_ds(cases=CASES3, models=("current", "no-bridge", "drg2002")):
    """A synthetic study dataset of the workflow's layout (dims case, model, p_gt, velocity)."""
    v = np.linspace(0.1, 3.0, 30)
    nc, nm = len(cases), len(models)
    st = np.outer(4.0 + np.arange(nc), v)  # St up to 12 or more: every St_c of _critical() is in range
    ramp = np.clip((st - 5.0) / 10.0, 0, 1)
    e12 = np.broadcast_to(0.1 * ramp[:, None, None, :], (nc, nm, 1, v.size))
    e23 = np.broadcast_to(0.5 * ramp[:, None, None, :], (nc, nm, 1, v.size))
    outcome = np.where(e12 > 0, 3, 0).astype(np.int8)
    return xr.Dataset(
        {
            "stokes": (("case", "velocity"), st),
            "e_w12": (("case", "model", "p_gt", "velocity"), e12),
            "e_w23": (("case", "model", "p_gt", "velocity"), e23),
            "outcome": (("case", "model", "p_gt", "velocity"), outcome),
        },
        coords={
            "case": list(cases),
            "model": list(models),
            "p_gt": [5.5e8],
            "velocity": v,
            "solver": ("model", ["closed_form"] * nm),
            "viscosity": ("case", [12.0 if c.startswith("h") else 5.12 for c in cases]),
            "experimental_v_min": ("case", [0.2] * nc),
            "experimental_v_max": ("case", [0.6] * nc),
            "experimental_outcomes": ("case", ["FA,RNC,FS"] * nc),
        },
    )


def _critical(cases=CASES3, models=("current", "no-bridge", "drg2002")):
    nc, nm = len(cases), len(models)
    return xr.Dataset(
        {
            "st_c12": (("case", "model"), np.full((nc, nm), 5.0)),
            "st_c23": (("case", "model"), np.full((nc, nm), 6.0)),
            "outcome_first": (("case", "model"), np.zeros((nc, nm), np.int8)),
            "n_transitions": (("case", "model"), np.full((nc, nm), 2)),
            "transition_stokes": (("case", "model", "transition"), np.tile([5.0, 6.0], (nc, nm, 1))),
            "transition_after": (("case", "model", "transition"), np.tile(np.array([2, 3], np.int8), (nc, nm, 1))),
        },
        coords={"case": list(cases), "model": list(models)},
    )


def _texts(fig):
    out = []
    for ax in fig.axes:
        out += [t.get_text() for t in ax.texts]
    return out + [t.get_text() for t in fig.texts]


def _check_axes(fig, n_panels):
    axes = [a for a in fig.axes if a.get_xlabel()]
    assert len(axes) == n_panels
    for ax in axes:
        assert "St" in ax.get_xlabel() and "dimensionless" in ax.get_xlabel()
        assert "(" in ax.get_ylabel() and ")" in ax.get_ylabel()  # unit or "(dimensionless)"
        assert ax.get_legend() is not None
    return axes


def _legend_labels(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def test_fig05_panels_legend_and_marks():
    ds, crit = _three_body_ds(), _critical()
    fig = plotting.fig05(ds, crit, experiments=plotting.experiments_from_dataset(ds))
    (ax,) = _check_axes(fig, 1)
    labels = _legend_labels(ax)
    assert any("current model" in s for s in labels) and any("without bridge" in s for s in labels)
    assert any(s.startswith("experimental St range") and "FA \u2192 RNC \u2192 FS" in s for s in labels)
    assert {"FA", "RNC", "FS"} <= set(labels)
    texts = _texts(fig)
    assert any("St_c,1-2 = 5" in t for t in texts) and any("p_gt = 5.5" in t for t in texts)
    assert any("closed_form" in t for t in texts)
    plotting.plt.close(fig)


@pytest.mark.parametrize("name", ["fig10", "fig11", "fig12"])
def test_effect_figures_two_panels_with_st_c_lines(name):
    ds, crit = _three_body_ds(), _critical()
    fig = getattr(plotting, name)(ds, crit, experiments=plotting.experiments_from_dataset(ds))
    axes = _check_axes(fig, 2)
    for ax in axes:
        labels = _legend_labels(ax)
        assert sum(s.startswith("St_c,1-2") for s in labels) == 2
        assert sum(s.startswith("experimental St range") for s in labels) == 2
    plotting.plt.close(fig)


def test_fig08_two_panels_both_models():
    ds, crit = _three_body_ds(), _critical()
    fig = plotting.fig08(ds, crit, cases=("hmu_cs_tk", "lmu_cs_tn"))
    for ax in _check_axes(fig, 2):
        labels = _legend_labels(ax)
        assert any("modified DRG" in s for s in labels) and any("current model" in s for s in labels)
    plotting.plt.close(fig)


def test_fig07_names_missing_model():
    v = np.linspace(0.1, 3, 20)
    ds = xr.Dataset(
        {
            "stokes": (("case", "velocity"), np.vstack([v / 0.26, v / 0.12])),
            "e_w": (("case", "model", "p_gt", "velocity"), np.random.default_rng(0).uniform(0, 1, (2, 2, 1, 20))),
        },
        coords={
            "case": ["tb_hmu_ss", "tb_lmu_cs"],
            "model": ["drg2002", "current"],
            "p_gt": [5.5e8],
            "velocity": v,
            "solver": ("model", ["closed_form", "closed_form"]),
        },
    )
    crit = xr.Dataset(
        {"st_c": (("case", "model"), [[4.0, 3.0], [4.5, 3.5]])},
        coords={"case": ["tb_hmu_ss", "tb_lmu_cs"], "model": ["drg2002", "current"]},
    )
    fig = plotting.fig07([ds], crit)
    for ax in _check_axes(fig, 2):
        labels = _legend_labels(ax)
        assert any("KD (2006): not drawn" in s for s in labels)
        assert any("modified DRG" in s for s in labels) and any("current" in s for s in labels)
    plotting.plt.close(fig)


def _synthetic_boundaries(sweep, values, st_c):
    n = len(values)
    return xr.Dataset(
        {
            "stokes_lower": ((sweep, "transition"), np.array(st_c)[:, None] * (1 - 1e-9)),
            "stokes_upper": ((sweep, "transition"), np.array(st_c)[:, None]),
            "outcome_before": ((sweep, "transition"), np.zeros((n, 1), np.int8)),
            "outcome_after": ((sweep, "transition"), np.full((n, 1), 2, np.int8)),
            "outcome_first": ((sweep,), np.zeros(n, np.int8)),
            "n_transitions": ((sweep,), np.ones(n, np.int32)),
        },
        coords={sweep: values},
        attrs={
            "sweep": sweep,
            "st_min": 0.1,
            "st_max": 100.0,
            "case": "hmu_cs_tk",
            "model": "current",
            "solver": "closed_form",
            "p_gt_Pa": 5.5e8,
            "x_f23_m": 1e-3,
            "x0_23_m": 1e-5,
            "x_excess_23_m": 1.5e-3,
            "rtol": 1e-9,
            "experimental_stokes_min": 0.8,
            "experimental_stokes_max": 2.4,
            "experimental_outcomes": "FA,RNC,FS",
        },
    )


@pytest.mark.parametrize(
    "name,sweep,values", [("fig06", "x_f23", [1e-5, 1e-4, 1e-3]), ("fig09", "p_gt", [2e8, 5e8, 9e8])]
)
def test_regime_maps(name, sweep, values):
    fig = getattr(plotting, name)(_synthetic_boundaries(sweep, values, [3.0, 4.0, 5.0]))
    (ax,) = fig.axes
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    assert "St" in ax.get_xlabel() and ("(m)" in ax.get_ylabel() or "(Pa)" in ax.get_ylabel())
    labels = _legend_labels(ax)
    assert "FA" in labels and "RNC" in labels and any("traced boundary" in s for s in labels)
    assert any("experimental St range" in s for s in labels)
    # the boundary line passes through the traced points
    lines = [ln for ln in ax.lines if ln.get_marker() == "."]
    assert lines and np.allclose(sorted(lines[0].get_xdata()), [3.0, 4.0, 5.0], rtol=1e-6)
    assert len([ln for ln in ax.lines if ln.get_linestyle() == "--"]) == 2
    plotting.plt.close(fig)


def test_outcome_colours_defined_once_for_every_outcome():
    assert set(plotting.OUTCOME_COLORS) == set(OUTCOME_NAMES)
    assert len(set(plotting.OUTCOME_COLORS.values())) == len(OUTCOME_NAMES)


# ------------------------------------------------------------------ the tracer against closed forms


def test_tracer_finds_ennis_critical_stokes_to_1e8():
    """Ennis et al.: rigid spheres, x_b criterion, outbound resistance: St_c = (1 + 1/e_d) ln(x0/x_b)."""
    model = get_model("ennis1991")
    x0s = np.array([50e-6, 180e-6, 294e-6, 1e-3])
    mat = LIB.materials["stainless_steel_316"]
    pairs = [build_two_body_pair(TwoBodyCase("t", mat, LIB.oils["silicone_12000cP"], x0), model) for x0 in x0s]
    crits = [cradle.criteria_for(p, model) for p in pairs]

    def evaluate(st, rows):
        out = np.empty(st.size, np.int8)
        for r in np.unique(rows):
            sel = rows == r
            p = pairs[int(r)]
            out[sel] = cradle.solve_pair(p, crits[int(r)], st[sel] * p.stokes_velocity, final_gap=False).agglomerated
        return out

    first, found = trace_rows(evaluate, len(x0s), 0.1, 100.0, n_grid=60, rtol=1e-12)
    e_d = mat.dry_restitution
    for r, x0 in enumerate(x0s):
        assert first[r] == 1 and len(found[r]) == 1
        lo, hi, c0, c1 = found[r][0]
        expected = (1 + 1 / e_d) * math.log(x0 / mat.roughness)
        assert (c0, c1) == (1, 0)
        assert abs(hi / expected - 1) < 1e-8 and abs(lo / expected - 1) < 1e-8


def test_two_body_critical_stokes_matches_closed_form():
    case = TwoBodyCase("t", LIB.materials["chrome_steel_52100"], LIB.oils["silicone_5120cP"], 180e-6)
    st = two_body_critical_stokes(case, "ennis1991")
    e_d = case.material.dry_restitution
    assert st == pytest.approx((1 + 1 / e_d) * math.log(case.x0 / case.material.roughness), rel=1e-8)


def test_tracer_finds_every_change_of_a_step_function():
    """Two changes inside one grid cell (a -> b -> c) are both found, in order."""
    edges = np.array([2.0, 2.001, 7.0])

    def evaluate(st, rows):
        return np.searchsorted(edges, st).astype(np.int8)

    first, found = trace_rows(evaluate, 1, 0.5, 50.0, n_grid=10, rtol=1e-12)
    assert first[0] == 0
    assert [(c0, c1) for _, _, c0, c1 in found[0]] == [(0, 1), (1, 2), (2, 3)]
    for (lo, hi, _, _), e in zip(found[0], edges):
        assert lo < e <= hi * (1 + 1e-15) and hi / lo - 1 < 1e-12


def test_critical_table_agrees_with_cradle_critical():
    case = LIB.case("hmu_cs_tk")
    ds = dataset_from_parts(critical_table([case], ["current", "no-bridge"], st_range=(0.05, 200), n_grid=200))
    for m in ("current", "no-bridge"):
        ref = critical_stokes(case, m, st_range=(0.05, 200), n_grid=200, st_limits=(0.05, 200))
        for pair in ("12", "23"):
            a, b = float(ds[f"st_c{pair}"].sel(case=case.name, model=m)), ref[f"st_c{pair}"]
            assert (math.isnan(a) and math.isnan(b)) or a == pytest.approx(b, rel=1e-9)
    tr = [(4.9, 5.0, 0, 2), (5.9, 6.0, 2, 3)]
    assert (first_separation(0, tr, "12", 0.1), first_separation(0, tr, "23", 0.1)) == (5.0, 6.0)
    assert first_separation(2, tr, "12", 0.1) == 0.1 and math.isnan(first_separation(0, tr[:1], "23", 0.1))


def test_regime_rows_agree_with_single_case_trace():
    case = LIB.case("hmu_cs_tk")
    ds = dataset_from_parts(
        regime_boundaries(case, "current", "x_f23", [case.x0_23, case.x_excess_23], st_range=(0.1, 100), n_grid=80)
    )
    nb, _ = case_sequence(case, "no-bridge", st_range=(0.1, 100), n_grid=80)
    cur, tr = case_sequence(case, "current", st_range=(0.1, 100), n_grid=80)
    from cradle.analysis.boundaries import sequences_from_boundaries

    assert sequences_from_boundaries(ds) == [nb, cur]
    assert float(ds.stokes_upper.values[1, 0]) == pytest.approx(tr[0][1], rel=1e-8)


@pytest.mark.parametrize("name", ["fig05", "fig10"])
def test_flagged_lanes_are_marked_in_the_legend(name):
    """A flagged lane (collision cap, solver status) shows on the figure, never silently."""
    ds, crit = _three_body_ds(), _critical()
    flagged = np.zeros(ds["e_w12"].shape, np.int8)
    flagged[0, 0, 0, 5] = 1  # one flagged lane of hmu_cs_tk, current model
    ds["flagged"] = (("case", "model", "p_gt", "velocity"), flagged)
    fig = getattr(plotting, name)(ds, crit)
    labels = [t for ax in fig.axes if ax.get_legend() for t in _legend_labels(ax)]
    assert plotting.FLAGGED_LABEL in labels
    plotting.plt.close(fig)
    ds["flagged"] = ds["flagged"] * 0
    fig = getattr(plotting, name)(ds, crit)
    labels = [t for ax in fig.axes if ax.get_legend() for t in _legend_labels(ax)]
    assert plotting.FLAGGED_LABEL not in labels
    plotting.plt.close(fig)

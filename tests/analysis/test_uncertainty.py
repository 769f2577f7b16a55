"""Tests of cradle.analysis.uncertainty: input boxes, exact partitions, robust bands, outputs, claim 11."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import xarray as xr

import cradle
import cradle.analysis.uncertainty as U
import cradle.config.uncertainty as config_uncertainty
import cradle.io.uncertainty as io_uncertainty
import cradle.plot.uncertainty as plot_uncertainty
import cradle.report.uncertainty as report_uncertainty
from cradle.analysis.transitions import series_evaluator, transitions
from cradle.errors import CradleInputError
from cradle.io.datasets import write_dataset
from cradle.physics.constants import ROUGHNESS_APPROACH
from cradle.physics.lubrication import excess_thickness
from cradle.physics.parameters import OUTCOME_NAMES

FA, NC, RNC, FS = range(4)


@pytest.fixture(scope="module")
def library():
    return cradle.load_library()


def _unit_ranges(d, samples=9):
    """Synthetic inputs u_i in [0, 1] (nominal 0.5)."""
    return [
        U.InputRange(key=k, lower=0.0, upper=1.0, nominal=0.5, samples=samples)
        for k in ("dry_restitution", "viscosity_cP", "x0_12_um")[:d]
    ]


# --------------------------------------------------------------------------- synthetic evaluators


def test_interior_window_found_that_no_corner_shows():
    """RNC exists only in a disc inside the box (no corner, no edge has it)."""
    centre = np.array([0.5, 0.43])

    def ev(st, th):
        inside = np.sum((th - centre) ** 2, axis=1) < 0.15**2
        out = np.where(st < 2.5, FA, FS)
        return np.where(inside & (st > 2.0) & (st < 3.0), RNC, out).astype(np.int8)

    corners = np.array([[0, 0], [0, 1], [1, 0], [1, 1]], float)
    st = np.geomspace(0.2, 100, 400)
    corner_codes = ev(np.tile(st, 4), np.repeat(corners, st.size, axis=0))
    assert RNC not in corner_codes  # the corners alone would miss it
    res = U.robust_band(ev, _unit_ranges(2), st_range=(0.2, 100), n_stokes=120, refine_levels=2, n_check=8)
    b = res.band
    assert b.mask_at([2.2])[0] == (1 << FA) | (1 << RNC)
    assert b.mask_at([2.7])[0] == (1 << FS) | (1 << RNC)
    assert b.mask_at([1.0])[0] == 1 << FA and b.mask_at([10.0])[0] == 1 << FS
    # exact edges of the ambiguous range (transitions located to rtol)
    edges = b.edges[1:-1]
    np.testing.assert_allclose(edges, [2.0, 2.5, 3.0], rtol=1e-5)
    # every outcome in the band has a witness point that really gives it
    for seg, mk in enumerate(b.masks):
        mid = math.sqrt(b.edges[seg] * b.edges[seg + 1])
        for c in range(4):
            if mk & (1 << c):
                w = b.witness[seg, c]
                assert ev(np.array([mid]), res.parts.theta[[w]])[0] == c


def test_edge_refinement_reaches_an_interior_extremum():
    """St_c(u) = 2 + 0.5 exp(-((u - 0.43)/0.1)^2): its maximum 2.5 lies between grid points."""

    def st_c(u):
        return 2.0 + 0.5 * np.exp(-(((u - 0.43) / 0.1) ** 2))

    def ev(st, th):
        return np.where(st < st_c(th[:, 0]), FA, FS).astype(np.int8)

    r = _unit_ranges(1, samples=9)
    coarse = U.robust_band(ev, r, st_range=(0.5, 10), n_stokes=80, refine_levels=0, n_check=0)
    fine = U.robust_band(ev, r, st_range=(0.5, 10), n_stokes=80, refine_levels=5, n_check=0)
    grid_best = float(np.max(st_c(np.linspace(0, 1, 9))))
    assert coarse.band.edges[-2] == pytest.approx(grid_best, rel=1e-5)
    assert coarse.band.edges[-2] < 2.4
    # compass search with spacing / 32 around the best grid point: within 0.5 (h/0.1)^2 of the peak
    assert fine.band.edges[-2] == pytest.approx(2.5, abs=2e-3)
    assert fine.band.edges[-2] <= 2.5 + 1e-6  # never beyond what some point really gives
    assert fine.band.edges[1] == pytest.approx(float(st_c(0.0)), rel=1e-5)  # lower edge at a corner


def test_partition_resolves_a_window_hidden_in_a_changing_grid_cell():
    """FA -> FS inside one grid cell, with a narrow NC window and FA again before it: the grid sees
    only FA, FS; k-section resolves all three changes (windows in cells whose ends agree are the
    documented blind spot of the St grid)."""
    grid = np.geomspace(0.2, 100, 160)
    j = np.searchsorted(grid, 5.0)
    a, b = grid[j - 1], grid[j]
    w0, w1, t = a + 0.2 * (b - a), a + 0.3 * (b - a), a + 0.6 * (b - a)

    def ev(st, th):
        return np.where((st > w0) & (st < w1), NC, np.where(st < t, FA, FS)).astype(np.int8)

    p = U.outcome_partitions(ev, np.zeros((1, 0)), grid, rtol=1e-7, k=32)
    assert p.sequence(0) == ("FA", "NC", "FA", "FS")
    np.testing.assert_allclose(p.st, [w0, w1, t], rtol=1e-6)


def test_halton_points_are_in_the_unit_box_and_distinct():
    h = U.halton(64, 3)
    assert h.shape == (64, 3) and np.all((h > 0) & (h < 1))
    assert len({tuple(r) for r in h}) == 64
    assert h[0, 0] == 0.5 and h[0, 1] == pytest.approx(1 / 3)  # radical inverse of 1


# --------------------------------------------------------------------------- the real model


@pytest.fixture(scope="module")
def lmu_study(library):
    entry = {
        "cases": ["lmu_cs_tn"],
        "n_stokes": 100,
        "refine_levels": 1,
        "n_check": 4,
        "st_range": [1, 50],
        "inputs": {
            "x0_23_um": {"lower": "roughness", "plus": 10, "samples": 5},
            "p_gt_Pa": {"lower": 4e8, "upper": 7e8, "samples": 3},
        },
    }
    study = config_uncertainty.study_from_config("t", entry, library)
    return study, io_uncertainty.uncertainty_dataset(study)


def test_real_case_interior_point_differs_from_every_corner(library, lmu_study):
    """lµ_cs_tn: at the nominal x_0,2-3 = 10 um the model gives NC at St 6.5; no corner of the box does."""
    study, ds = lmu_study
    case = library.case("lmu_cs_tn")
    r = study.ranges["lmu_cs_tn"]
    ev = U.ModelEvaluator(case, study.model, r, study.p_gt_nominal)
    corners = np.array(
        [[r[0].lower, r[1].lower], [r[0].lower, r[1].upper], [r[0].upper, r[1].lower], [r[0].upper, r[1].upper]]
    )
    st = np.full(4, 6.5)
    assert NC not in ev(st, corners)
    assert ev(np.array([6.5]), np.array([[r[0].nominal, r[1].nominal]]))[0] == NC
    mask = int(ds.sel(case="lmu_cs_tn").outcome_set.sel(stokes=6.5, method="nearest"))
    assert mask & (1 << NC)


def test_real_case_band_contains_the_outcome_of_random_box_points(library, lmu_study):
    study, ds = lmu_study
    case = library.case("lmu_cs_tn")
    r = study.ranges["lmu_cs_tn"]
    rng = np.random.default_rng(7)
    n = 400
    theta = np.stack([rng.uniform(r[0].lower, r[0].upper, n), rng.uniform(r[1].lower, r[1].upper, n)], axis=1)
    st = np.exp(rng.uniform(np.log(1.0), np.log(50.0), n))
    codes = U.ModelEvaluator(case, study.model, r, study.p_gt_nominal)(st, theta)
    bands = U.case_bands(ds, "lmu_cs_tn")
    edges = np.array([b[0] for b in bands] + [bands[-1][1]])
    masks = np.array([b[2] for b in bands])
    m = masks[np.clip(np.searchsorted(edges, st, side="right") - 1, 0, masks.size - 1)]
    inside = (m >> codes.astype(int)) & 1
    # a miss is allowed only within 3 % of a band edge (sampling density of this small test box)
    near_edge = np.min(np.abs(np.log(st[:, None] / edges[None, 1:-1])), axis=1) < 0.03
    assert np.all(inside | near_edge)
    assert inside.mean() > 0.97


def test_bound_sequences_match_an_independent_trace(library, lmu_study):
    """The x_0,2-3 bound sequences in the dataset equal cradle.analysis.transitions.transitions on the perturbed case."""
    _, ds = lmu_study
    case = library.case("lmu_cs_tn")
    d = ds.sel(case="lmu_cs_tn")
    for b, x0 in enumerate([case.material.roughness * (1 + ROUGHNESS_APPROACH), case.x0_23 + 10e-6]):
        pc = dataclasses.replace(case, x0_23=x0)
        ev = series_evaluator(pc, "current", 5.5e8)
        tr = transitions(ev, 1.0, 50.0, n_grid=2000)
        seq = " ".join([OUTCOME_NAMES[int(ev(np.array([1.0]))[0])]] + [OUTCOME_NAMES[t.after] for t in tr])
        assert str(d.x0_23_bound_sequence.values[b]) == seq
    claim = report_uncertainty.claim_11_summary(ds)
    assert report_uncertainty.claim_11_from_uncertainty(ds).verdict == claim["verdict"]  # one decision
    c = claim["cases"]["lmu_cs_tn"]
    assert c["unchanged"] == (c["sequence"]["lower"] == c["sequence"]["nominal"] == c["sequence"]["upper"])
    assert claim["verdict"] in ("holds", "partly", "does not hold")
    assert claim["numbers"]["cases"] == 1


def test_dataset_cf_flags_and_round_trip(tmp_path, lmu_study):
    _, ds = lmu_study
    assert list(ds.outcome_set.attrs["flag_masks"]) == [1, 2, 4, 8]
    assert ds.outcome_set.attrs["flag_meanings"] == "FA NC RNC FS"
    assert ds.attrs["Conventions"].startswith("CF")
    for v in ds.variables:
        if ds[v].dtype.kind == "f":
            assert "units" in ds[v].attrs, v
    # outcome_set on the St grid agrees with the exact segments; robust = one bit set
    d = ds.sel(case="lmu_cs_tn")
    st = d.stokes.values
    for lo, hi, mk in U.case_bands(ds, "lmu_cs_tn"):
        inside = (st > lo * (1 + 1e-9)) & (st < hi * (1 - 1e-9))
        assert np.all(d.outcome_set.values[inside] == mk)
    bits = np.array([bin(int(v)).count("1") for v in d.outcome_set.values])
    assert np.array_equal(d.robust.values == 1, bits == 1)
    # the nominal outcome is always in the set
    assert np.all((d.outcome_set.values.astype(int) >> d.nominal_outcome.values.astype(int)) & 1)
    path = tmp_path / "u.nc"
    write_dataset(ds, path)
    back = xr.open_dataset(path)
    assert np.array_equal(back.outcome_set.values, ds.outcome_set.values)
    assert report_uncertainty.table2_robustness(back) == report_uncertainty.table2_robustness(ds)
    assert "robust: FA" in report_uncertainty.table2_robustness(back)["lmu_cs_tn"]
    back.close()


def test_figure_has_one_bar_per_case(lmu_study):
    _, ds = lmu_study
    fig = plot_uncertainty.plot_robust_bands(ds)
    ax = fig.axes[0]
    assert ax.get_xscale() == "log"
    assert "St" in ax.get_xlabel()
    assert len(ax.get_yticklabels()) == ds.sizes["case"]
    assert "model current" in ax.get_title()


# --------------------------------------------------------------------------- config and perturbation


def test_paper_defaults(library):
    study = config_uncertainty.study_from_config("d", {}, library)
    assert len(study.cases) == 8
    r = {x.key: x for x in study.ranges["hmu_cs_tk"]}
    assert r["x0_23_um"].lower == pytest.approx(1e-6 * (1 + ROUGHNESS_APPROACH))
    assert r["x0_23_um"].upper == pytest.approx(20e-6)
    assert (r["p_gt_Pa"].lower, r["p_gt_Pa"].upper) == (4e8, 7e8)


def test_relative_and_offset_ranges(library):
    case = library.case("hmu_cs_tk")
    r = config_uncertainty.parse_input_range(case, "viscosity_cP", {"relative": 0.05}, 5.5e8, "k")
    assert (r.lower, r.upper) == pytest.approx((12.0 * 0.95, 12.0 * 1.05))
    r = config_uncertainty.parse_input_range(case, "x0_12_um", {"minus": 12, "upper": 450}, 5.5e8, "k")
    assert (r.lower, r.upper) == pytest.approx((400e-6, 450e-6))


@pytest.mark.parametrize(
    "spec, key, fragment",
    [
        ({"inputs": {"x0_23_um": {"lower": 1.0, "plus": 10}}}, "inputs.x0_23_um.lower", "roughness"),
        ({"inputs": {"x0_23_um": {"lower": 5, "upper": 8}}}, "inputs.x0_23_um", "nominal"),
        ({"inputs": {"dry_restitution": {"lower": 0.8, "upper": 1.2}}}, "inputs", "dry_restitution"),
        ({"inputs": {"p_gt_Pa": {"lower": 4e8}}}, "inputs.p_gt_Pa", "upper bound"),
        ({"inputs": {"p_gt_Pa": {"lower": 4e8, "upper": 7e8, "samples": 1}}}, "inputs.p_gt_Pa.samples", ">= 2"),
        ({"inputs": {"viscosity_cP": {"lower": "roughness", "upper": 2}}}, "inputs.viscosity_cP.lower", "roughness"),
        ({"inputs": {"zeta": {"relative": 0.1}}}, "inputs.zeta", "allowed"),
        ({"cases": ["tb_hmu_ss"]}, "cases", "two-body"),
        ({"typo": 1}, "typo", "unknown key"),
        ({"st_range": [10, 1]}, "st_range", "upper must exceed lower"),
    ],
)
def test_bad_config_names_the_key(library, spec, key, fragment):
    with pytest.raises(CradleInputError) as exc:
        config_uncertainty.study_from_config("s", spec, library)
    assert key in exc.value.key
    assert fragment in str(exc.value)


def test_perturbed_case_keeps_table2_excess_and_recomputes_from_bridge_height(library):
    case = library.case("hmu_cs_tk")
    p = U.perturbed_case(case, {"x0_23_um": 15e-6, "dry_restitution": 0.9, "viscosity_cP": 10.0})
    assert (p.x0_23, p.x_excess_23, p.material.dry_restitution, p.oil.viscosity) == (15e-6, case.x_excess_23, 0.9, 10.0)
    hcase = dataclasses.replace(
        case, bridge_height=8e-3, x_excess_23=float(excess_thickness(8e-3, case.material.radius, case.x0_23))
    )
    q = U.perturbed_case(hcase, {"x0_23_um": 15e-6, "bridge_height_um": 9e-3})
    assert q.x_excess_23 == pytest.approx(float(excess_thickness(9e-3, case.material.radius, 15e-6)))
    with pytest.raises(CradleInputError, match="dry_restitution"):
        U.perturbed_case(case, {"dry_restitution": 1.1})

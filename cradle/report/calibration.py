"""The calibration study's Markdown summary: per case the p_gt interval, one p_gt for all cases?, and
what the study shows and what it does not."""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

from cradle.analysis.calibration import format_pressure
from cradle.report.tables import markdown_table


def _num(x: float) -> str:
    return "—" if not np.isfinite(x) else f"{x:.3g}"


def _case_row(d: xr.Dataset) -> list[str]:
    return [
        str(d.case_label.values),
        f"{float(d.viscosity) * 1e3:.0f}",
        f"{float(d.velocity_min):.3g}-{float(d.velocity_max):.3g}; {float(d.stokes_min):.3g}-{float(d.stokes_max):.3g}",
        str(d.experimental_sequence.values),
        f"{int(d.matched_points)} of {int(d.box_points)}",
        str(d.p_gt_match_intervals.values),
        str(d.p_gt_match_intervals_nominal_x0_23.values),
        "yes" if int(d.matches_in_reported_range) else "no",
        f"{_num(float(d.st_c12_at_p_gt_lower))} / {_num(float(d.st_c23_at_p_gt_lower))}",
        str(d.sequences_seen.values),
    ]


def _no_match_text(d: xr.Dataset) -> str:
    return (
        f"{d.case.values} (in-range sequences {d.sequences_seen.values}; at the lowest p_gt, "
        f"St_c,1-2 = {_num(float(d.st_c12_at_p_gt_lower))} and St_c,2-3 = "
        f"{_num(float(d.st_c23_at_p_gt_lower))} against experimental St up to {float(d.stokes_max):.3g})"
    )


def calibration_markdown(ds: xr.Dataset) -> str:
    """A Markdown summary of :func:`cradle.io.calibration.calibration_dataset`."""
    lo_rep, hi_rep = ds.attrs["reported_p_gt_lower_Pa"], ds.attrs["reported_p_gt_upper_Pa"]
    plus_um = json.loads(ds.attrs["calibration_settings"])["x0_23_um"]["plus"]
    p = ds["p_gt"].values
    x = ds["x0_23"].values
    intro = (
        f"Model `{ds.attrs['model']}` (closed-form series). For each case, the plane p_gt = "
        f"{format_pressure(p[0])}-{format_pressure(p[-1])} Pa ({p.size} rows, neighbouring rows differ by at most "
        f"a factor {ds.attrs['p_gt_row_ratio']:.4g}) by x_0,2-3 from the roughness x_b to the measured value + "
        f"{plus_um:g} um ({x.size} values on one axis, {x[0] * 1e6:.4g}-{x[-1] * 1e6:.4g} um). A point *matches* "
        "when the model's outcome sequence over the experimental striker speeds of Table 2 equals the observed "
        f"one. Sequences come from an exact partition along St (k-section to rtol {ds.attrs['rtol']:g} on a log "
        f"grid of {ds.attrs['n_stokes']} speeds per case, cell ratio <= {ds.attrs['stokes_grid_ratio']:.3g}). "
        "A p_gt interval is given by grid rows: its true edge lies between the row given and the next one; "
        "<= and >= mark an end at the plane's edge. The reported p_gt range is "
        f"{format_pressure(lo_rep)}-{format_pressure(hi_rep)} Pa (section 3.4)."
    )
    header = (
        "case",
        "µ (cP)",
        "experimental (v m/s; St)",
        "observed",
        "matching points",
        "p_gt interval, some x_0,2-3 (Pa)",
        "p_gt interval, measured x_0,2-3 (Pa)",
        f"match in {format_pressure(lo_rep)}-{format_pressure(hi_rep)} Pa",
        f"St_c,1-2 / St_c,2-3 at p_gt = {format_pressure(p[0])} Pa",
        "in-range sequences over the box (points)",
    )
    lines = [
        "# Calibration: where the model's sequence matches the experiments on the (p_gt, x_0,2-3) plane",
        "",
        intro,
        "",
        markdown_table([_case_row(ds.sel(case=c)) for c in ds.case.values], header),
    ]
    n = ds.case.size
    matching = ds.attrs["cases_with_a_match"].split()
    answer = (
        f"**{ds.attrs['one_p_gt_for_all_cases'].capitalize()}.** p_gt rows at which every one of the {n} cases "
        f"has a matching x_0,2-3 in its range: {ds.attrs['p_gt_for_all_cases']}; with every case at its measured "
        f"x_0,2-3: {ds.attrs['p_gt_for_all_cases_nominal_x0_23']}."
    )
    which = f"Cases with a matching point anywhere on the plane: {len(matching)} of {n}"
    which += (
        f" ({', '.join(matching)}); p_gt rows common to them: {ds.attrs['p_gt_common_to_matching_cases']}."
        if matching
        else "."
    )
    lines += ["", "## One p_gt for all cases?", "", answer, "", which]
    none = [c for c in ds.case.values if int(ds.sel(case=c).matched_points) == 0]
    if none:
        lines += [
            "",
            "Cases with no match anywhere on the plane: "
            + ", ".join(_no_match_text(ds.sel(case=c)) for c in none)
            + ".",
        ]
    lines += ["", "## What the study shows, and what it does not", "", scope_text(ds)]
    lines += [
        "",
        (
            f"Lanes at the collision cap: {int(ds.capped_lanes.sum())}. Largest St bracket left: "
            f"{float(ds.max_bracket_width.max()):.2g} (rtol {ds.attrs['rtol']:g}). Compute time "
            f"{ds.attrs['total_compute_time_s']:.1f} s."
        ),
    ]
    return "\n".join(lines) + "\n"


def common_rows_at_edge(ds: xr.Dataset) -> tuple[list[float], str]:
    """The p_gt rows at which every case with a match has one (some x_0,2-3), and where they lie
    on the plane: ``"lower edge"`` / ``"upper edge"`` when they include the first / last row
    (the matching region may go on beyond the plane), ``"inside"``, or ``"none"``."""
    any_x = ds["matches"].values.astype(bool).any(axis=1)  # case, p_gt
    has = any_x.any(axis=1)
    if not has.any():
        return [], "none"
    rows = any_x[has].all(axis=0)
    p = ds["p_gt"].values
    if not rows.any():
        return [], "none"
    where = "lower edge" if rows[0] else ("upper edge" if rows[-1] else "inside")
    return [float(x) for x in p[rows]], where


def scope_text(ds: xr.Dataset) -> str:
    """What the calibration shows (where a match exists, where the common p_gt lies) and what it
    does not (a measured p_gt), computed from the Dataset."""
    n = ds.case.size
    matching = ds.attrs["cases_with_a_match"].split()
    rows, where = common_rows_at_edge(ds)
    p = ds["p_gt"].values
    text = (
        f"It shows where on the plane the series model's in-range sequence equals the observed one: in "
        f"{len(matching)} of {n} cases a match exists somewhere"
    )
    if not matching:
        return text + "; in none, so the experiments single out no p_gt for this model."
    text += f" ({', '.join(matching)})"
    if not rows:
        text += ", but no p_gt row is common to them."
    else:
        text += (
            f"; the p_gt rows common to them ({ds.attrs['p_gt_common_to_matching_cases']} Pa) lie "
            + {
                "lower edge": f"at the plane's lower edge ({format_pressure(p[0])} Pa): the matching region may "
                "continue below the smallest p_gt examined, so the data give no lower bound",
                "upper edge": f"at the plane's upper edge ({format_pressure(p[-1])} Pa): the matching region may "
                "continue above the largest p_gt examined, so the data give no upper bound",
                "inside": "inside the plane",
            }[where]
            + "."
        )
    text += (
        " It does not show which p_gt the experiments imply: a match is a sequence agreement over the "
        "experimental St ranges, reached mainly by moving the model's St_c towards those ranges (the series "
        "model over-predicts the observed St_c, as the paper states), so where the common rows sit at the "
        "plane's edge the result restates that over-prediction rather than measuring p_gt; and cases "
        "without a match are not reconciled by any p_gt on the plane."
    )
    return text


__all__ = ["calibration_markdown", "common_rows_at_edge", "scope_text"]

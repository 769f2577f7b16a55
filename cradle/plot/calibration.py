"""Figure of the calibration study: per case, where on the (p_gt, x_0,2-3) plane the model matches.

One panel per case: the points whose in-range outcome sequence equals the observed one are
shaded, the others are left light grey with the most frequent in-range sequences named; the
reported p_gt range (section 3.4) is a hatched band, the measured x_0,2-3 a dotted line and the
paper's p_gt = 5.5e8 Pa a thin vertical line.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

MATCH_COLOR = "#009E73"
NO_MATCH_COLOR = "#e6e6e6"
OUTSIDE_COLOR = "white"
REPORTED_COLOR = "#CC79A7"


def _edges(values: np.ndarray, log: bool) -> np.ndarray:
    """Cell edges around grid values (midpoints; geometric for a log axis)."""
    v = np.log(values) if log else np.asarray(values, dtype=float)
    mid = 0.5 * (v[1:] + v[:-1])
    e = np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])
    return np.exp(e) if log else e


def _sequence_labels(ds: xr.Dataset) -> dict[int, str]:
    var = ds["sequence_in_range"]
    return {int(v): m.replace("-", ", ") for v, m in zip(var.attrs["flag_values"], var.attrs["flag_meanings"].split())}


def plot_calibration(ds: xr.Dataset, ncols: int = 4):
    """The calibration figure from :func:`cradle.io.calibration.calibration_dataset`."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    cases = [str(c) for c in ds.case.values]
    nrows = math.ceil(len(cases) / ncols)
    fig, axes = plt.subplots(
        nrows, ncols, figsize=(4.2 * ncols, 3.9 * nrows + 1.2), squeeze=False, sharex=True, sharey=True
    )
    p = ds["p_gt"].values
    x_um = ds["x0_23"].values * 1e6
    pe, xe = _edges(p, log=True), _edges(x_um, log=False)
    lo_rep, hi_rep = ds.attrs["reported_p_gt_lower_Pa"], ds.attrs["reported_p_gt_upper_Pa"]
    labels = _sequence_labels(ds)
    cmap = ListedColormap([OUTSIDE_COLOR, NO_MATCH_COLOR, MATCH_COLOR])
    for k, case in enumerate(cases):
        ax = axes[k // ncols][k % ncols]
        d = ds.sel(case=case)
        state = np.where(d["in_box"].values[:, None] == 1, 1 + d["matches"].values, 0)
        ax.pcolormesh(pe, xe, state, cmap=cmap, vmin=-0.5, vmax=2.5, shading="flat", rasterized=True)
        ax.axvspan(lo_rep, hi_rep, facecolor="none", edgecolor=REPORTED_COLOR, hatch="///", linewidth=0.0, zorder=3)
        ax.axvline(lo_rep, color=REPORTED_COLOR, lw=1.2, zorder=3)
        ax.axvline(hi_rep, color=REPORTED_COLOR, lw=1.2, zorder=3)
        ax.axvline(5.5e8, color="black", lw=0.7, ls="-", zorder=3)
        ax.axhline(float(d.x0_23_nominal) * 1e6, color="black", lw=1.0, ls=":", zorder=3)
        ax.axhline(float(d.x0_23_upper) * 1e6, color="0.4", lw=0.6, ls="--", zorder=3)
        ax.set_xscale("log")
        ticks = [t for t in (1e8, 2e8, 4e8, 7e8, 1e9) if pe[0] <= t <= pe[-1]]
        ax.set_xticks(ticks, [f"{t:.0e}".replace("e+0", "e") for t in ticks])
        ax.set_xticks([], minor=True)
        ax.set_xlim(pe[0], pe[-1])
        ax.set_ylim(xe[0], xe[-1])
        n_match, n_box = int(d.matched_points), int(d.box_points)
        iv = str(d.p_gt_match_intervals.values)
        head = (
            f"{d.case_label.values}: {float(d.viscosity) * 1e3:.0f} cP, {str(d.material.values).split('_')[0]} "
            f"steel; exp. St {float(d.stokes_min):.2g}-{float(d.stokes_max):.2g}"
        )
        body = f"match at {n_match}/{n_box} points, p_gt {iv} Pa" if n_match else "no match on the plane"
        # the most frequent in-range sequences where the model does not match
        seq = d["sequence_in_range"].values
        codes, counts = np.unique(seq[(d["matches"].values == 0) & (seq >= 0)], return_counts=True)
        top = [labels[int(c)] for c in codes[np.argsort(-counts)][:3]]
        other = ("elsewhere: " + " | ".join(top)) if top else "matches everywhere in its range"
        ax.set_title(f"{head}\n{body}\n{other}", fontsize=8)
        if k % ncols == 0:
            ax.set_ylabel("x$_{0,2-3}$ [µm]")
        if k // ncols == nrows - 1:
            ax.set_xlabel("glass-transition pressure p$_{gt}$ [Pa]")
    for k in range(len(cases), nrows * ncols):
        axes[k // ncols][k % ncols].set_visible(False)
    handles = [
        Patch(
            facecolor=MATCH_COLOR,
            label="in-range sequence = observed (" + str(ds.experimental_sequence.values[0]) + ")"
            if len(set(map(str, ds.experimental_sequence.values))) == 1
            else "in-range sequence = observed",
        ),
        Patch(facecolor=NO_MATCH_COLOR, label="other in-range sequence"),
        Patch(
            facecolor="none",
            edgecolor=REPORTED_COLOR,
            hatch="///",
            label=f"reported p$_{{gt}}$ {lo_rep:.0e}-{hi_rep:.0e} Pa".replace("e+0", "e"),
        ),
        plt.Line2D([], [], color="black", lw=0.7, label="p$_{gt}$ = 5.5e8 Pa (paper)"),
        plt.Line2D([], [], color="black", lw=1.0, ls=":", label="measured x$_{0,2-3}$ (Table 2)"),
        plt.Line2D([], [], color="0.4", lw=0.6, ls="--", label="measured + 10 µm (top of the case's range)"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8, frameon=False)
    answer = ds.attrs["one_p_gt_for_all_cases"]
    fig.suptitle(
        f"Calibration ({ds.attrs['model']} model, closed-form series): where the outcome sequence over the "
        f"experimental speeds matches the observed one. One p_gt for all cases: {answer}"
        + (
            f" ({ds.attrs['p_gt_for_all_cases']} Pa)"
            if answer == "yes"
            else f"; common to the {len(ds.attrs['cases_with_a_match'].split())} matching cases: "
            f"{ds.attrs['p_gt_common_to_matching_cases']} Pa"
        ),
        fontsize=10,
    )
    fig.tight_layout(rect=(0, 0.07, 1, 0.96))
    return fig


__all__ = ["plot_calibration"]

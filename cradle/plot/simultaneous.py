"""Figures of the simultaneous three-body model: pure functions, data in, Figure out.

* :func:`fig_simultaneous_ew`: e_w,1-2 and e_w,2-3 against St, series (current model, closed
  form) against simultaneous, with traced outcome strips, St_c marks and the experimental
  St range and outcome sequence of Table 2 as an annotation;
* :func:`fig_work_precision`: the simultaneous integrator's error in e_w against CPU time and
  against right-hand-side evaluations, per method, over a tolerance sweep, measured against a
  tight-tolerance reference (:func:`cradle.analysis.simultaneous.work_precision`).

Colours, bands and strips are those of :mod:`cradle.plot.figures`, so these figures read like the
paper's.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from cradle.physics.parameters import OUTCOME_NAMES  # noqa: E402
from cradle.plot.figures import (  # noqa: E402
    EW_LABEL,
    OUTCOME_COLORS,
    PAIR_LABELS,
    PAIR_STYLES,
    ST_LABEL,
    Experiment,
    curve,
    experiment_band,
    figure_footer,
    outcome_strip,
    p_gt_text,
    pick_p_gt,
    solver_of,
    table2_label,
)

MODEL_LOOK = {
    "current": {"color": "black", "linewidth": 1.2, "label": "series (current model)"},
    "simultaneous": {"color": "#D55E00", "linewidth": 2.2, "label": "simultaneous"},
}
_CODE = {n: i for i, n in enumerate(OUTCOME_NAMES)}


def _strip_data(row: Mapping, which: str):
    first = _CODE[tuple(row[f"{which}_full"])[0]]
    return [(float(st), _CODE[name]) for st, name in row[f"{which}_transitions"]], first


def fig_simultaneous_ew(
    ds: xr.Dataset,
    rows: Sequence[Mapping],
    cases: Sequence[str] = ("hmu_cs_tk", "lmu_cs_tn"),
    experiments: Mapping[str, Experiment] | None = None,
    st_max: float = 20.0,
    p_gt: float | None = None,
    models: Sequence[str] = ("current", "simultaneous"),
):
    """e_w of both pairs against St, series against simultaneous (one panel per case).

    ``ds``: a three-body study dataset holding both models; ``rows``:
    :func:`cradle.analysis.simultaneous.compare_with_series` rows (traced transitions and St_c).
    """
    p_gt = pick_p_gt(ds, p_gt)
    by_case = {r["case"]: r for r in rows}
    fig, axes = plt.subplots(1, len(cases), figsize=(6.4 * len(cases), 5.2), squeeze=False)
    for k, (ax, case) in enumerate(zip(axes[0], cases)):
        for m in models:
            look = MODEL_LOOK.get(m, {"color": "tab:gray", "linewidth": 1.0, "label": m})
            for var in ("e_w12", "e_w23"):
                st, y = curve(ds, case, m, var, p_gt)
                keep = st <= st_max
                ax.plot(
                    st[keep],
                    y[keep],
                    color=look["color"],
                    linewidth=look["linewidth"],
                    linestyle=PAIR_STYLES[var],
                    label=f"{PAIR_LABELS[var]}, {look['label']}",
                    zorder=4,
                )
        row = by_case.get(case)
        if row is not None:
            for level, (m, which) in enumerate((("current", "series"), ("simultaneous", "simultaneous"))):
                color = MODEL_LOOK[m]["color"]
                for pair, dy in (("12", 0.0), ("23", 0.06)):
                    st_c = row[f"{which}_st_c{pair}"]
                    if np.isfinite(st_c) and st_c <= st_max:
                        ax.axvline(st_c, color=color, linestyle=":", linewidth=1.0, zorder=3)
                        ax.text(
                            st_c,
                            0.84 - dy - 0.13 * level,
                            f" St_c,{pair[0]}-{pair[1]} = {st_c:.3g}",
                            transform=ax.get_xaxis_transform(),
                            fontsize=7,
                            color=color,
                            va="top",
                        )
                tr, first = _strip_data(row, which)
                outcome_strip(ax, tr, first, 0.0, st_max, level, "series" if which == "series" else "simult.")
        ax.set_xlabel(ST_LABEL)
        ax.set_ylabel(EW_LABEL)
        ax.set_xlim(0, st_max)
        ax.set_ylim(-0.02, 1.0)
        ax.grid(alpha=0.25)
        handles, _ = ax.get_legend_handles_labels()
        band = experiment_band(ax, (experiments or {}).get(case))
        handles += ([band] if band else []) + [Patch(facecolor=OUTCOME_COLORS[n], label=n) for n in OUTCOME_NAMES]
        ax.legend(handles=handles, fontsize=7, loc="center right", framealpha=0.9)
        visc = float(ds["viscosity"].sel(case=case)) * 1e3 if "viscosity" in ds.coords else None  # Pa s -> cP
        ax.set_title(f"({chr(97 + k)}) {f'{visc:g} cP, ' if visc else ''}case {table2_label(case)}", fontsize=10)
    fig.suptitle(
        "Series (thin black) against simultaneous (thick orange) three-body model: e_w against St", fontsize=10
    )
    figure_footer(
        fig,
        list(models),
        [solver_of(ds, m) for m in models],
        p_gt_text(p_gt),
        "dotted: traced St_c; strips: traced outcomes (top: series, below: simultaneous)",
    )
    fig.tight_layout(rect=(0, 0.03, 0.93, 0.97))
    return fig


def fig_work_precision(rows: Sequence[Mapping], case: str = "", reference: str = ""):
    """Error in e_w against CPU time per collision and against RHS evaluations, per method."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    methods = list(dict.fromkeys(r["method"] for r in rows))
    markers = dict(zip(methods, "osD^v<>"))
    for m in methods:
        rr = sorted((r for r in rows if r["method"] == m), key=lambda r: r["rtol"])
        err = np.maximum([r["error"] for r in rr], 1e-16)
        for ax, x in zip(axes, ("cpu_per_collision", "nfev_per_collision")):
            xs = [r[x] * (1e3 if x == "cpu_per_collision" else 1) for r in rr]
            ax.loglog(xs, err, marker=markers[m], label=m)
            for xv, ev, r in zip(xs, err, rr):
                if r["outcome_mismatches"] or r["flagged"]:
                    ax.plot(xv, ev, "x", color="red", markersize=9)
    axes[0].set_xlabel("CPU time per collision (ms)")
    axes[1].set_xlabel("right-hand-side evaluations per collision")
    for ax in axes:
        ax.set_ylabel("max |e_w - e_w,ref| over both pairs (dimensionless)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8, title="integrator", title_fontsize=8)
    tols = sorted({r["rtol"] for r in rows})
    fig.suptitle(
        f"Simultaneous model: work-precision, {table2_label(case) if case else ''} (rtol {tols[0]:g}-{tols[-1]:g};"
        " red x: outcome differs from the reference or lane flagged)",
        fontsize=10,
    )
    fig.text(
        0.5,
        0.005,
        f"model: simultaneous  |  reference: {reference}",
        ha="center",
        va="bottom",
        fontsize=7.5,
        color="0.25",
    )
    fig.tight_layout(rect=(0, 0.03, 1, 0.95))
    return fig

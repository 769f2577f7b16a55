"""Figure of the alpha sweep (model ehd-pv): per Table 2 case, the outcome along St against
alpha, the experimental St range marked, St_c,1-2 and St_c,2-3 as lines. Data in, Figure out."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from itertools import pairwise

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt
from matplotlib.patches import Patch

OUTCOME_COLORS = {"FA": "#bdbdbd", "NC": "#4393c3", "RNC": "#d6604d", "FS": "#1a9850"}


def _segments(point: Mapping, st_range) -> list[tuple[float, float, str]]:
    """(St from, St to, outcome) along the traced St range of one sweep point."""
    edges = [float(st_range[0])] + [float(s) for s, _ in point["transitions"]] + [float(st_range[1])]
    names = [point["first"]] + [n for _, n in point["transitions"]]
    return [(a, b, n) for a, b, n in zip(edges, edges[1:], names)]


def fig_alpha_sweep(rows: Sequence[Mapping]):
    """One panel per case with an alpha sweep: at each swept alpha (Barus; Roelands at the
    nominal alpha to the right) a bar along St coloured by the outcome, the experimental St range
    as dashed lines, St_c,1-2 and St_c,2-3 against alpha."""
    rows = [r for r in rows if r.get("alpha_sweep")]
    n = max(len(rows), 1)
    cols = min(4, n)
    nrows = math.ceil(n / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(3.6 * cols, 3.4 * nrows), squeeze=False)
    for ax in axes.ravel()[len(rows) :]:
        ax.set_visible(False)
    for ax, r in zip(axes.ravel(), rows):
        sw = r["alpha_sweep"]
        alphas = [p["alpha_per_GPa"] for p in sw["barus"]]
        step = min((b - a for a, b in pairwise(alphas)), default=5.0)
        points = [(p["alpha_per_GPa"], p) for p in sw["barus"]]
        if sw.get("roelands"):
            points.append((alphas[-1] + 1.5 * step, sw["roelands"]))
        for x, p in points:
            for a, b, name in _segments(p, r["st_range"]):
                ax.fill_between([x - 0.35 * step, x + 0.35 * step], a, b, color=OUTCOME_COLORS[name], lw=0)
        ax.plot(alphas, [p["st_c12"] for p in sw["barus"]], "k-", marker=".", lw=1, label="St_c,1-2")
        ax.plot(alphas, [p["st_c23"] for p in sw["barus"]], "k--", marker=".", lw=1, label="St_c,2-3")
        for st in (r["st_exp_min"], r["st_exp_max"]):
            ax.axhline(st, color="k", lw=0.8, ls=":")
        ax.set_yscale("log")
        ax.set_ylim(*r["st_range"])
        ticks = alphas + ([alphas[-1] + 1.5 * step] if sw.get("roelands") else [])
        ax.set_xticks(ticks)
        ax.set_xticklabels([f"{a:g}" for a in alphas] + (["R"] if sw.get("roelands") else []), fontsize=7)
        ax.set_xlabel("alpha (1/GPa; R: Roelands, nominal)")
        ax.set_ylabel("St (pair 1-2)")
        match = sw["matching_alpha_per_GPa"]
        ax.set_title(
            f"{r['case']} (exp. {', '.join(sw['experimental'])}); match: "
            + (", ".join(f"{a:g}" for a in match) if match else "none"),
            fontsize=8,
        )
    handles = [Patch(color=c, label=k) for k, c in OUTCOME_COLORS.items()]
    handles += [
        plt.Line2D([], [], color="k", label="St_c,1-2"),
        plt.Line2D([], [], color="k", ls="--", label="St_c,2-3"),
        plt.Line2D([], [], color="k", ls=":", label="experimental St range"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8)
    fig.suptitle("ehd-pv outcome along St against the pressure-viscosity coefficient (alpha unverified)", fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 1, 0.96))
    return fig


__all__ = ["fig_alpha_sweep"]

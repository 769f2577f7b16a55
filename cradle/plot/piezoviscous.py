"""Figures of model ehd-pv on the Table 2 cases: pure functions, data (the rows of
:mod:`cradle.analysis.piezoviscous`) in, Figure out.

* :func:`fig_two_body_ew`: Figure 7 analogue, two-body e_w against St, ehd-pv beside kd2006 and
  the current model, St_c marked (ehd-pv's alpha band as a shaded span);
* :func:`fig_three_body_ew`: Figure 8 analogue, e_w,1-2 and e_w,2-3 against St, ehd-pv beside the
  series model, with the experimental St range;
* :func:`fig_st_c_viscosity`: St_c,1-2, St_c,2-3 (three-body) and the two-body St_c against the
  oil's viscosity for every model, with the experimental St ranges.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt
import numpy as np

MODEL_STYLE = {
    "ehd-pv": {"color": "#1b7837", "marker": "o", "ls": "-"},
    "kd2006": {"color": "#762a83", "marker": "s", "ls": "--"},
    "current": {"color": "#2166ac", "marker": "^", "ls": ":"},
    "drg2002": {"color": "#b2182b", "marker": "v", "ls": "-."},
    "simultaneous": {"color": "#e08214", "marker": "D", "ls": "-."},
}


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


def fig_two_body_ew(curves: Sequence[Mapping]):
    """Two-body e_w against St per model, one panel per case."""
    fig, axes = plt.subplots(1, len(curves), figsize=(5.2 * len(curves), 4.0), squeeze=False)
    for ax, c in zip(axes[0], curves):
        st = np.asarray(c["stokes"])
        for m in c["models"]:
            sty = MODEL_STYLE.get(m, {})
            ax.plot(
                st,
                c["e_w"][m],
                color=sty.get("color"),
                ls=sty.get("ls", "-"),
                marker=sty.get("marker"),
                ms=3.5,
                label=f"{m} (St_c {c['st_c'][m]:.3g})" if _finite(c["st_c"][m]) else m,
            )
        band = c.get("ehd_pv_st_c_band", {})
        if _finite(band.get("low")) and _finite(band.get("high")):
            lo, hi = (
                min(band["low"], band["high"], band.get("nominal", band["low"])),
                max(band["low"], band["high"], band.get("nominal", band["high"])),
            )
            ax.axvspan(
                lo,
                hi,
                color=MODEL_STYLE["ehd-pv"]["color"],
                alpha=0.18,
                lw=0,
                label=f"ehd-pv St_c over the alpha range ({lo:.3g}-{hi:.3g})",
            )
        ax.set_xlabel("St")
        ax.set_ylabel("e_w")
        ax.set_title(f"{c['label'] or c['case']} ({c['viscosity_cP']:g} cP)")
        ax.set_xlim(0, st.max())
        ax.set_ylim(-0.02, 1.0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7.5, loc="lower right")
    fig.suptitle("Two-body wet restitution: ehd-pv (piezoviscous EHD) beside kd2006 and the current model", fontsize=10)
    fig.tight_layout()
    return fig


def fig_three_body_ew(curves: Sequence[Mapping], rows: Mapping[str, Mapping]):
    """Three-body e_w,1-2 and e_w,2-3 against St, ehd-pv beside the series model; experimental St range shaded."""
    fig, axes = plt.subplots(1, len(curves), figsize=(5.2 * len(curves), 4.0), squeeze=False)
    for ax, c in zip(axes[0], curves):
        st = np.asarray(c["stokes"])
        for model, lw in (("ehd-pv", 1.6), ("current", 1.0)):
            sty = MODEL_STYLE[model]
            ax.plot(
                st,
                c[model]["e_w12"],
                color=sty["color"],
                ls="-",
                lw=lw,
                marker=sty["marker"],
                ms=3,
                label=f"e_w,1-2 {model}",
            )
            ax.plot(
                st,
                c[model]["e_w23"],
                color=sty["color"],
                ls="--",
                lw=lw,
                marker=sty["marker"],
                ms=3,
                mfc="none",
                label=f"e_w,2-3 {model}",
            )
        r = rows.get(c["case"])
        if r is not None:
            ax.axvspan(
                r["st_exp_min"],
                r["st_exp_max"],
                color="0.5",
                alpha=0.2,
                lw=0,
                label=f"experiment: {', '.join(r['experimental'])}",
            )
            seq = ", ".join(r["ehd_pv"]["nominal"]["in_range"])
            ax.text(0.02, 0.97, f"ehd-pv in range: {seq}", transform=ax.transAxes, va="top", fontsize=8)
        ax.set_xlabel("St (pair 1-2)")
        ax.set_ylabel("e_w")
        ax.set_title(c["label"] or c["case"])
        ax.set_xlim(0, st.max())
        ax.set_ylim(-0.02, 1.0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="center right")
    fig.suptitle("Three-body wet restitution: ehd-pv (both films EHD) beside the series model", fontsize=10)
    fig.tight_layout()
    return fig


def fig_st_c_viscosity(
    rows: Sequence[Mapping], simultaneous: Mapping[str, Mapping] | None = None, two_body: Sequence[Mapping] = ()
):
    """St_c against viscosity for every model (cases spread slightly around their viscosity),
    the experimental St range of each three-body case as a grey bar, ehd-pv's alpha band as an error bar."""
    simultaneous = simultaneous or {}
    panels = [("12", "three-body St_c,1-2"), ("23", "three-body St_c,2-3")] + (
        [("tb", "two-body St_c")] if two_body else []
    )
    fig, axes = plt.subplots(1, len(panels), figsize=(5.0 * len(panels), 4.4), squeeze=False)
    visc = sorted({r["viscosity_cP"] for r in rows})
    for ax, (pair, title) in zip(axes[0], panels):
        if pair == "tb":
            for k, t in enumerate(two_body):
                for j, m in enumerate(t["models"]):
                    sty = MODEL_STYLE.get(m, {})
                    x = t["viscosity_cP"] * (1 + 0.04 * (j - 1))
                    y = t["st_c"][m]
                    if m == "ehd-pv" and _finite(t["ehd_pv_st_c_band"].get("low")):
                        # St_c need not be monotone in alpha: the bar spans all three values
                        vals = (t["ehd_pv_st_c_band"]["low"], t["ehd_pv_st_c_band"]["high"], y)
                        lo, hi = min(vals), max(vals)
                        ax.errorbar([x], [y], yerr=[[y - lo], [hi - y]], color=sty["color"], capsize=3, lw=1)
                    ax.plot(
                        [x],
                        [y],
                        marker=sty.get("marker"),
                        color=sty.get("color"),
                        ls="none",
                        label=m if k == 0 else None,
                    )
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("viscosity (cP)")
            ax.set_ylabel("St_c")
            ax.set_title(title + " (" + ", ".join(t["case"] for t in two_body) + ")", fontsize=9)
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=7.5)
            continue
        n = len(rows)
        marked = False
        for i, r in enumerate(rows):
            x0 = r["viscosity_cP"] * (1 + 0.05 * (i % 4 - 1.5))
            ax.plot(
                [x0, x0],
                [r["st_exp_min"], r["st_exp_max"]],
                color="0.6",
                lw=5,
                alpha=0.6,
                solid_capstyle="butt",
                label="experimental St range" if i == 0 else None,
            )
            models = [("current", r["series"][f"st_c{pair}"], None)]
            s = simultaneous.get(r["case"])
            if s is not None:
                try:
                    models.append(("simultaneous", float(s[f"simultaneous_st_c{pair}"]), None))
                except (TypeError, ValueError, KeyError):
                    pass
            pv = r["ehd_pv"]
            band = None
            if "low" in pv and "high" in pv:
                band = (
                    sorted(
                        v
                        for v in (pv["low"][f"st_c{pair}"], pv["high"][f"st_c{pair}"], pv["nominal"][f"st_c{pair}"])
                        if _finite(v)
                    )
                    or None
                )
            models.append(("ehd-pv", pv["nominal"][f"st_c{pair}"], band))
            for j, (m, y, b) in enumerate(models):
                sty = MODEL_STYLE[m]
                x = x0 * (1 + 0.012 * (j - 1))
                if not _finite(y):
                    continue
                if b:
                    ax.errorbar(
                        [x], [y], yerr=[[max(y - b[0], 0)], [max(b[-1] - y, 0)]], color=sty["color"], capsize=2, lw=0.8
                    )
                ax.plot(
                    [x],
                    [y],
                    marker=sty["marker"],
                    color=sty["color"],
                    ls="none",
                    ms=5,
                    label=m + (" (bar: alpha range)" if m == "ehd-pv" else "") if i == 0 else None,
                )
                if m == "ehd-pv" and (r.get("grid_error") or {}).get("outcome_changes"):
                    # an in-range outcome of this case changes on grid refinement
                    ax.plot(
                        [x],
                        [y],
                        marker="o",
                        mfc="none",
                        mec="red",
                        ms=11,
                        ls="none",
                        label="ehd-pv: outcome changes on grid refinement" if not marked else None,
                    )
                    marked = True
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xticks(visc)
        ax.set_xticklabels([f"{v:g}" for v in visc])
        ax.minorticks_off()
        ax.set_xlabel(f"viscosity (cP); {n} cases, spread around their oil's value")
        ax.set_ylabel("St_c")
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7.5)
    fig.suptitle("Critical Stokes numbers against viscosity, every model, beside the experiments", fontsize=10)
    fig.tight_layout()
    return fig


def fig_film_history(histories: Sequence[Mapping]):
    """Per two-body case, the film history just above the ehd-pv St_c beside kd2006 at the same
    St: central and minimum film thickness, frozen-film radius, and the energy bound (kinetic plus
    stored elastic energy) against time."""
    fig, axes = plt.subplots(len(histories), 3, figsize=(13.0, 3.4 * len(histories)), squeeze=False)
    for row, h in zip(axes, histories):
        for name, color in (("ehd-pv", MODEL_STYLE["ehd-pv"]["color"]), ("kd2006", MODEL_STYLE["kd2006"]["color"])):
            d = h[name]
            row[0].plot(d["T"], d["h_axis"], color=color, label=f"{name}: central")
            row[0].plot(d["T"], d["h_min"], color=color, ls="--", label=f"{name}: minimum")
            row[1].plot(d["T"], d["frozen_radius"], color=color, label=name)
            row[2].plot(d["T"], d["energy_bound"], color=color, label=f"{name} (e_w = {d['e_w']:.3g})")
        row[0].set_ylabel("film thickness / x0")
        row[1].set_ylabel("frozen radius (mu > 1000 mu0) / sqrt(a x0)")
        row[2].set_ylabel("(kinetic + elastic energy) / initial kinetic")
        row[2].set_yscale("log")
        for ax in row:
            ax.set_xlabel("time (x0 / v0)")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        row[0].set_title(
            f"{h['case']}, St = {h['stokes']:.4g} ({h['law']}, alpha = {h['alpha_per_Pa'] * 1e9:g} /GPa)", fontsize=9
        )
    fig.suptitle("Film history just above the ehd-pv St_c: the centre freezes into a dimple, then drains", fontsize=10)
    fig.tight_layout()
    return fig

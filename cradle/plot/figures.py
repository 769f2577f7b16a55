"""Figures 5-12 of Donahue et al. (2010) as pure functions: Datasets in, matplotlib Figure out.

Inputs are the workflow's datasets (``results/<study>.nc``: dims case, model,
p_gt, velocity; variables stokes, e_w12, e_w23, outcome, or e_w for two-body
studies), the critical-Stokes tables and the traced regime boundaries of
:mod:`cradle.analysis.boundaries`. Nothing here computes physics: critical Stokes
numbers and boundaries arrive precomputed, so a figure's marks are exact to
the tracer's tolerance, not to the plotting grid.

Conventions, the same in every figure:

* one colour per outcome (:data:`OUTCOME_COLORS`), used for regime-map regions
  and for the outcome strips above the e_w plots;
* e_w,1-2 solid, e_w,2-3 dashed; the current model thick, comparison models thin;
* the experimental St range of a case and its observed outcome sequence
  (Table 2) as a hatched band, never as invented points;
* a footer naming model(s), solver(s) and p_gt.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import matplotlib

from cradle.plot.style import (
    CASE_COLORS,
    EW_LABEL,
    FLAGGED_LABEL,
    MODEL_STYLES,
    OUTCOME_COLORS,
    OUTSIDE_VALIDITY_LABEL,
    PAIR_LABELS,
    PAIR_STYLES,
    ST_LABEL,
)

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from cradle.config.figures import EFFECT_PAIRS, FIG05_CASE, FIG05_MODELS  # noqa: E402
from cradle.physics.parameters import OUTCOME_NAMES  # noqa: E402
from cradle.solvers.series import stokes_number

# --------------------------------------------------------------------------- data access


@dataclass(frozen=True)
class Experiment:
    """A case's experimental St range and observed outcome sequence (Table 2)."""

    st_min: float
    st_max: float
    outcomes: tuple[str, ...]

    @property
    def text(self) -> str:
        return "experiment (Table 2): " + " \u2192 ".join(self.outcomes)


def table2_label(case: str) -> str:
    """Table 2 notation: hmu_cs_tk -> hµ_cs_tk."""
    return case.replace("mu_", "\u00b5_")


def _model_style(model: str) -> dict:
    return dict(MODEL_STYLES.get(model, {"color": "tab:gray", "linewidth": 1.2, "label": model}))


def solver_of(ds: xr.Dataset, model: str) -> str:
    if "solver" in ds.coords and "model" in ds["solver"].dims:
        return str(ds["solver"].sel(model=model).item())
    return str(ds.attrs.get("solver", "closed_form"))


def p_gt_text(p_gt: float) -> str:
    if p_gt is None or not math.isfinite(p_gt):
        return "p_gt: not used"
    e = int(math.floor(math.log10(p_gt)))
    return f"p_gt = {p_gt / 10**e:g}\u00d710^{e} Pa"


def pick_p_gt(ds: xr.Dataset, p_gt: float | None) -> float | None:
    if "p_gt" not in ds.dims:
        return p_gt
    values = ds["p_gt"].values
    if p_gt is None:
        if values.size != 1:
            raise ValueError(f"dataset has {values.size} p_gt values; say which to plot")
        return float(values[0])
    k = int(np.argmin(np.abs(values - p_gt)))
    if not np.isclose(values[k], p_gt, rtol=1e-9):
        raise ValueError(f"p_gt = {p_gt!r} Pa not in the dataset (has {list(values)})")
    return float(values[k])


def curve(ds: xr.Dataset, case: str, model: str, variable: str, p_gt: float | None = None):
    """(St, variable) of one case and model, sorted by St."""
    sel = {"case": case, "model": model}
    if "p_gt" in ds.dims:
        sel["p_gt"] = pick_p_gt(ds, p_gt)
    y = ds[variable].sel(sel)
    st = ds["stokes"].sel(case=case)
    extra = [d for d in y.dims if d != "velocity"]
    if extra:
        raise ValueError(f"{variable} of {case}/{model} still has dims {extra}; select them first")
    order = np.argsort(st.values)
    return st.values[order], y.values[order]


def mark_flagged(ax, ds: xr.Dataset, case: str, model: str, variable: str, p_gt: float | None = None):
    """Red crosses on the lanes of one curve that the dataset's ``flagged`` variable marks.

    Returns the line handle (for a legend) or None when no lane is flagged.
    """
    if "flagged" not in ds:
        return None
    sel = {"case": case, "model": model}
    if "p_gt" in ds["flagged"].dims:
        sel["p_gt"] = pick_p_gt(ds, p_gt)
    f = ds["flagged"].sel(sel)
    if [d for d in f.dims if d != "velocity"]:
        return None
    bad = f.values.astype(bool)
    if not bad.any():
        return None
    st = ds["stokes"].sel(case=case).values
    y = ds[variable].sel(sel).values
    shade = None
    if "outside_validity" in ds and "invariant" in ds:
        outside = ds["outside_validity"].sel(sel).values != 0
        # lanes flagged only for leaving the models' assumptions are shaded, not crossed
        only = (
            outside
            & (ds["invariant"].sel(sel).values == 0)
            & (ds["solver_status"].sel(sel).values == 0)
            & (ds["marginal"].sel(sel).values == 0)
            & np.isfinite(y)
        )
        if "capped" in ds:
            only &= ds["capped"].sel(sel).values == 0
        if outside.any():
            first = OUTSIDE_VALIDITY_LABEL not in ax.get_legend_handles_labels()[1]  # one legend entry per axes
            shade = ax.axvspan(
                st[outside].min(),
                st[outside].max(),
                color="0.85",
                zorder=0,
                label=OUTSIDE_VALIDITY_LABEL if first else "_nolegend_",
            )
            shade = shade if first else None
        bad &= ~only
    if not bad.any():
        return shade
    (h,) = ax.plot(
        st[bad], y[bad], linestyle="none", marker="x", color="red", markersize=6, zorder=6, label=FLAGGED_LABEL
    )
    return h


def experiments_from_dataset(ds: xr.Dataset) -> dict[str, Experiment]:
    """Experimental St ranges of the cases of a study dataset, from its case coordinates.

    The experimental velocity range becomes a St range through the dataset's
    own St/velocity ratio of each case (eq 1 is linear in the speed).
    """
    out = {}
    names = {
        "vmin": ("experimental_velocity_min", "v_min", "experimental_v_min"),
        "vmax": ("experimental_velocity_max", "v_max", "experimental_v_max"),
        "seq": ("experimental_outcomes", "experimental"),
    }

    def find(keys):
        for k in keys:
            if k in ds.coords or k in ds.data_vars:
                return ds[k]
        return None

    vmin, vmax, seq = find(names["vmin"]), find(names["vmax"]), find(names["seq"])
    if vmin is None or vmax is None or seq is None:
        return out
    for case in ds["case"].values:
        st = ds["stokes"].sel(case=case).values
        v = ds["velocity"].values
        ratio = float(np.median(st / v))
        outcomes = str(seq.sel(case=case).item())
        lo, hi = float(vmin.sel(case=case)), float(vmax.sel(case=case))
        if math.isfinite(lo) and math.isfinite(hi) and outcomes:
            out[str(case)] = Experiment(lo * ratio, hi * ratio, tuple(s.strip() for s in outcomes.split(",")))
    return out


def experiments_from_library(library, cases: Sequence[str]) -> dict[str, Experiment]:
    """Experimental St ranges from the case data (``cradle.load_library``)."""

    out = {}
    for name in cases:
        c = library.case(name)
        if c.kind != "three_body" or not c.experimental_outcomes:
            continue
        lo, hi = stokes_number(c, np.asarray(c.velocity_range))
        out[name] = Experiment(float(lo), float(hi), tuple(c.experimental_outcomes))
    return out


# --------------------------------------------------------------------------- drawing helpers


def figure_footer(fig, models: Sequence[str], solvers: Sequence[str], p_gt_text: str, extra: str = "") -> None:
    ms = ", ".join(f"{m} ({s})" for m, s in zip(models, solvers))
    text = f"model (solver): {ms}  |  {p_gt_text}"
    if extra:
        text += "  |  " + extra
    fig.text(0.5, 0.005, text, ha="center", va="bottom", fontsize=7.5, color="0.25")


def experiment_band(
    ax, exp: Experiment | None, level: int = 0, color: str = "0.35", label_case: str = ""
) -> Patch | None:
    """Hatched strip at the bottom of ``ax`` over the experimental St range, with its outcomes."""
    if exp is None:
        return None
    y0, h = 0.01 + 0.065 * level, 0.055
    ax.axvspan(
        exp.st_min,
        exp.st_max,
        ymin=y0,
        ymax=y0 + h,
        facecolor="none",
        edgecolor=color,
        hatch="////",
        linewidth=0.8,
        zorder=1,
    )
    ax.text(
        math.sqrt(exp.st_min * exp.st_max) if ax.get_xscale() == "log" else 0.5 * (exp.st_min + exp.st_max),
        y0 + h + 0.005,
        " \u2192 ".join(exp.outcomes),
        transform=ax.get_xaxis_transform(),
        ha="center",
        va="bottom",
        fontsize=7,
        color=color,
    )
    who = f" {table2_label(label_case)}" if label_case else ""
    return Patch(
        facecolor="none",
        edgecolor=color,
        hatch="////",
        label=f"experimental St range{who}: " + " \u2192 ".join(exp.outcomes),
    )


def outcome_strip(
    ax, transitions: Sequence[tuple[float, int]], first: int, st_lo: float, st_hi: float, level: int, label: str
) -> None:
    """Coloured strip at the top of ``ax``: the outcome along St (exact transitions)."""
    edges = [st_lo] + [s for s, _ in transitions if st_lo < s < st_hi] + [st_hi]
    codes = [first] + [c for s, c in transitions if st_lo < s < st_hi]
    y0 = 0.955 - 0.05 * level
    for a, b, c in zip(edges[:-1], edges[1:], codes):
        name = OUTCOME_NAMES[int(c)]
        ax.axvspan(a, b, ymin=y0, ymax=y0 + 0.04, facecolor=OUTCOME_COLORS[name], edgecolor="none", zorder=2)
    ax.text(1.005, y0 + 0.02, label, transform=ax.transAxes, fontsize=7, va="center", ha="left")


def _transitions_of(critical: xr.Dataset, case: str, model: str):
    """[(St, outcome after)] and the outcome at the bottom of the range, from a critical table."""
    row = critical.sel(case=case, model=model)
    n = int(row["n_transitions"])
    st = row["transition_stokes"].values[:n]
    after = row["transition_after"].values[:n]
    return list(zip(st.tolist(), after.tolist())), int(row["outcome_first"])


def _mark_critical(
    ax,
    critical: xr.Dataset,
    case: str,
    model: str,
    color: str,
    level: int = 0,
    xmax: float = math.inf,
    pairs=("12", "23"),
    linestyle=":",
):
    """Dotted lines at St_c,1-2 and St_c,2-3 of one model (inside the plotted range), labelled."""
    for pair in pairs:
        st = float(critical[f"st_c{pair}"].sel(case=case, model=model))
        if not (math.isfinite(st) and st <= xmax):
            continue
        ax.axvline(st, color=color, linestyle=linestyle, linewidth=1.0, zorder=3)
        y = 0.87 - 0.14 * level - (0.065 if pair == "23" else 0.0)
        ax.text(
            st,
            y,
            f" St_c,{pair[0]}-{pair[1]} = {st:.3g}",
            transform=ax.get_xaxis_transform(),
            fontsize=7,
            color=color,
            ha="left",
            va="top",
            zorder=6,
            bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.7, "pad": 0.5},
        )


def _outcome_legend_handles(names=OUTCOME_NAMES):
    return [Patch(facecolor=OUTCOME_COLORS[n], label=n) for n in names]


def _finish_ew_axes(ax, st_max: float):
    ax.set_xlabel(ST_LABEL)
    ax.set_ylabel(EW_LABEL)
    ax.set_xlim(0, st_max)
    ax.set_ylim(-0.02, 1.0)
    ax.grid(alpha=0.25)


# --------------------------------------------------------------------------- e_w figures


def _ew_panel(ax, ds: xr.Dataset, critical: xr.Dataset, case: str, models, p_gt, st_max, strip_label) -> float:
    """e_w of both pairs against St for each model of a three-body case, with each model's St_c
    and outcome strip (labelled ``strip_label(model)``); returns the St axis limit."""
    xmax = 0.0
    for m in models:
        style = _model_style(m)
        for var in ("e_w12", "e_w23"):
            st, y = curve(ds, case, m, var, p_gt)
            xmax = max(xmax, float(st.max()))
            ax.plot(
                st,
                y,
                color=style["color"],
                linewidth=style["linewidth"],
                linestyle=PAIR_STYLES[var],
                label=f"{PAIR_LABELS[var]}, {style['label']}",
                zorder=4,
            )
            mark_flagged(ax, ds, case, m, var, p_gt)
    xmax = min(xmax, st_max) if st_max else xmax
    _finish_ew_axes(ax, xmax)
    for level, m in enumerate(models):
        _mark_critical(ax, critical, case, m, _model_style(m)["color"], level, xmax)
        tr, first = _transitions_of(critical, case, m)
        outcome_strip(ax, tr, first, 0.0, xmax, level, strip_label(m))
    return xmax


def fig05(
    ds: xr.Dataset,
    critical: xr.Dataset,
    case: str = FIG05_CASE,
    p_gt: float | None = None,
    experiments: Mapping[str, Experiment] | None = None,
    models=FIG05_MODELS,
    st_max: float | None = None,
):
    """Figure 5: e_w of both pairs against St, with and without the bridge, outcome regions and St_c."""
    p_gt = pick_p_gt(ds, p_gt)
    fig, ax = plt.subplots(figsize=(8.5, 7.0))
    _ew_panel(ax, ds, critical, case, models, p_gt, st_max, strip_label=lambda m: f"outcomes, {m}")
    handles, _ = ax.get_legend_handles_labels()
    band = experiment_band(ax, (experiments or {}).get(case))
    handles += ([band] if band else []) + _outcome_legend_handles()
    ax.legend(handles=handles, fontsize=7.5, loc="upper left", bbox_to_anchor=(0.0, -0.13), ncol=2, frameon=False)
    ax.set_title(f"Figure 5: e_w against St, case {table2_label(case)}, with and without the 2-3 bridge", fontsize=10)
    figure_footer(
        fig, models, [solver_of(ds, m) for m in models], p_gt_text(p_gt), "dotted lines: St_c of each model (traced)"
    )
    fig.tight_layout(rect=(0, 0.03, 0.9, 1))
    return fig


def fig08(
    ds: xr.Dataset,
    critical: xr.Dataset,
    cases: Sequence[str] = ("hmu_cs_tk", "lmu_cs_tn"),
    p_gt: float | None = None,
    experiments: Mapping[str, Experiment] | None = None,
    models=("drg2002", "current"),
    st_max: float | None = None,
):
    """Figure 8: three-body e_w against St, modified DRG (thin) against the current model (thick)."""
    p_gt = pick_p_gt(ds, p_gt)
    fig, axes = plt.subplots(1, len(cases), figsize=(6.6 * len(cases), 7.0), squeeze=False)
    for k, (ax, case) in enumerate(zip(axes[0], cases)):
        _ew_panel(ax, ds, critical, case, models, p_gt, st_max, strip_label=str)
        handles, _ = ax.get_legend_handles_labels()
        band = experiment_band(ax, (experiments or {}).get(case))
        handles += ([band] if band else []) + _outcome_legend_handles()
        ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.13), ncol=2, frameon=False)
        visc = float(ds["viscosity"].sel(case=case)) * 1e3 if "viscosity" in ds.coords else None  # Pa s -> cP
        vtxt = f"{visc:g} cP, " if visc else ""
        ax.set_title(f"({chr(97 + k)}) {vtxt}case {table2_label(case)}", fontsize=10)
    fig.suptitle("Figure 8: three-body e_w against St, modified DRG (thin) and current model (thick)", fontsize=10)
    figure_footer(
        fig, models, [solver_of(ds, m) for m in models], p_gt_text(p_gt), "dotted lines: St_c of each model (traced)"
    )
    fig.tight_layout(rect=(0, 0.03, 0.94, 0.97))
    return fig


def fig_effect(
    ds: xr.Dataset,
    critical: xr.Dataset,
    panels: Sequence[tuple[str, str]],
    title: str,
    panel_titles: Sequence[str] | None = None,
    model: str = "current",
    p_gt: float | None = None,
    experiments: Mapping[str, Experiment] | None = None,
    st_max: float | None = None,
):
    """Figures 10-12: e_w of two cases per panel, solid vertical lines at each case's St_c,1-2."""
    p_gt = pick_p_gt(ds, p_gt)
    fig, axes = plt.subplots(1, len(panels), figsize=(6.6 * len(panels), 7.0), squeeze=False)
    for k, (ax, pair_of_cases) in enumerate(zip(axes[0], panels)):
        xmax = 0.0
        handles = []
        for j, case in enumerate(pair_of_cases):
            color = CASE_COLORS[j % len(CASE_COLORS)]
            for var in ("e_w12", "e_w23"):
                st, y = curve(ds, case, model, var, p_gt)
                xmax = max(xmax, float(st.max()))
                (h,) = ax.plot(
                    st,
                    y,
                    color=color,
                    linewidth=1.8,
                    linestyle=PAIR_STYLES[var],
                    label=f"{PAIR_LABELS[var]}, {table2_label(case)}",
                    zorder=4,
                )
                handles.append(h)
                hf = mark_flagged(ax, ds, case, model, var, p_gt)
                if hf is not None and hf.get_label() not in [x.get_label() for x in handles]:
                    handles.append(hf)
            st_c = float(critical["st_c12"].sel(case=case, model=model))
            if math.isfinite(st_c):
                ax.axvline(st_c, color=color, linestyle="-", linewidth=1.0, alpha=0.8, zorder=3)
                handles.append(
                    Line2D([], [], color=color, linewidth=1.0, label=f"St_c,1-2 {table2_label(case)} = {st_c:.3g}")
                )
        xmax = min(xmax, st_max) if st_max else xmax
        _finish_ew_axes(ax, xmax)
        for j, case in enumerate(pair_of_cases):
            tr, first = _transitions_of(critical, case, model)
            outcome_strip(ax, tr, first, 0.0, xmax, j, table2_label(case))
            band = experiment_band(
                ax, (experiments or {}).get(case), level=j, color=CASE_COLORS[j % len(CASE_COLORS)], label_case=case
            )
            if band:
                handles.append(band)
        handles += _outcome_legend_handles()
        ax.legend(handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.13), ncol=2, frameon=False)
        sub = panel_titles[k] if panel_titles else " vs ".join(table2_label(c) for c in pair_of_cases)
        ax.set_title(f"({chr(97 + k)}) {sub}", fontsize=10)
    fig.suptitle(title, fontsize=10)
    figure_footer(fig, [model], [solver_of(ds, model)], p_gt_text(p_gt), "solid vertical lines: St_c,1-2 (traced)")
    fig.tight_layout(rect=(0, 0.03, 0.94, 0.97))
    return fig


def fig10(ds, critical, **kw):
    """Figure 10: effect of oil viscosity."""
    return fig_effect(
        ds,
        critical,
        EFFECT_PAIRS["fig10"],
        "Figure 10: effect of oil viscosity (12000 cP against 5120 cP)",
        ["chrome steel, thicker layer", "stainless steel, thinner layer"],
        **kw,
    )


def fig11(ds, critical, **kw):
    """Figure 11: effect of particle material (dry restitution coefficient)."""
    return fig_effect(
        ds,
        critical,
        EFFECT_PAIRS["fig11"],
        "Figure 11: effect of particle material (chrome steel e_d = 0.99, stainless steel e_d = 0.90)",
        ["12000 cP, thicker layer", "5120 cP, thinner layer"],
        **kw,
    )


def fig12(ds, critical, **kw):
    """Figure 12: effect of oil-layer thickness."""
    return fig_effect(
        ds,
        critical,
        EFFECT_PAIRS["fig12"],
        "Figure 12: effect of oil-layer thickness (thick against thin)",
        ["12000 cP, chrome steel", "5120 cP, stainless steel"],
        **kw,
    )


def fig07(
    datasets: Sequence[xr.Dataset] | xr.Dataset,
    critical: xr.Dataset,
    cases: Sequence[str] = ("tb_hmu_ss", "tb_lmu_cs"),
    p_gt: float | None = None,
    models: Sequence[str] = ("drg2002", "kd2006", "current"),
    labels: Mapping[str, str] | None = None,
    st_max: float | None = None,
):
    """Figure 7: two-body e_w against St from one or more two-body datasets.

    Each (case, model) curve is taken from the first dataset holding both; a
    requested model that no dataset holds is named in the legend as not drawn.
    """
    datasets = [datasets] if isinstance(datasets, xr.Dataset) else list(datasets)

    def source(case, model):
        for d in datasets:
            if model in list(d["model"].values) and case in list(d["case"].values):
                return d
        return None

    fig, axes = plt.subplots(1, len(cases), figsize=(6.2 * len(cases), 4.8), squeeze=False)
    drawn: dict[str, str] = {}
    p_texts = set()
    for k, (ax, case) in enumerate(zip(axes[0], cases)):
        xmax = 0.0
        handles = []
        for m in models:
            style = _model_style(m)
            d = source(case, m)
            if d is None:
                handles.append(
                    Line2D(
                        [],
                        [],
                        color=style["color"],
                        linestyle="none",
                        label=f"{style['label']}: not drawn (no results for model {m})",
                    )
                )
                continue
            pg = pick_p_gt(d, p_gt)
            if m != "kd2006":
                p_texts.add(p_gt_text(pg))
            drawn[m] = solver_of(d, m)
            st, y = curve(d, case, m, "e_w", pg)
            xmax = max(xmax, float(st.max()))
            ls = "--" if m == "kd2006" else ("-." if m == "drg2002" else "-")
            sparse = st.size < 50  # a few costly points (formal EHD): show them, do not interpolate
            (h,) = ax.plot(
                st,
                y,
                color=style["color"],
                linewidth=style["linewidth"],
                linestyle="none" if sparse else ls,
                marker="o" if sparse else None,
                markersize=5,
                label=style["label"] + (" (computed points, not interpolated)" if sparse else ""),
                zorder=4,
            )
            handles.append(h)
            hf = mark_flagged(ax, d, case, m, "e_w", pg)
            if hf is not None and FLAGGED_LABEL not in [x.get_label() for x in handles]:
                handles.append(hf)
            if "st_c" in critical and m in list(critical["model"].values) and case in list(critical["case"].values):
                st_c = float(critical["st_c"].sel(case=case, model=m))
                if math.isfinite(st_c):
                    ax.axvline(st_c, color=style["color"], linestyle=":", linewidth=1.0)
                    ax.text(
                        st_c,
                        0.97 - 0.06 * list(models).index(m),
                        f" St_c = {st_c:.3g}",
                        color=style["color"],
                        transform=ax.get_xaxis_transform(),
                        fontsize=7,
                        va="top",
                    )
        xmax = min(xmax, st_max) if st_max else xmax
        ax.set_xlabel(ST_LABEL)
        ax.set_ylabel(EW_LABEL)
        ax.set_xlim(0, xmax)
        ax.set_ylim(-0.02, 1.0)
        ax.grid(alpha=0.25)
        ax.legend(handles=handles, fontsize=7.5, loc="lower right", framealpha=0.9)
        lab = (labels or {}).get(case, case)
        ax.set_title(f"({chr(97 + k)}) {lab}", fontsize=9.5)
    fig.suptitle("Figure 7: two-body wet restitution coefficient against St", fontsize=10)
    figure_footer(
        fig,
        list(drawn),
        list(drawn.values()),
        " / ".join(sorted(p_texts)) + " (glass transition: current model)",
        "dotted lines: St_c (traced, closed form)",
    )
    fig.tight_layout(rect=(0, 0.03, 1, 0.97))
    return fig


# --------------------------------------------------------------------------- regime maps


def _row_edges(values: np.ndarray, log: bool) -> np.ndarray:
    v = np.log(values) if log else values
    mid = 0.5 * (v[1:] + v[:-1])
    edges = (
        np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])
        if v.size > 1
        else np.array([v[0] - 0.5, v[0] + 0.5])
    )
    return np.exp(edges) if log else edges


def regime_map(
    bds: xr.Dataset,
    ax=None,
    log_y: bool = True,
    dashed: Sequence[tuple[float, str]] = (),
    experiment: Experiment | None = None,
):
    """Draw a traced regime map (``cradle.analysis.boundaries.regime_boundaries``) on ``ax``.

    Between two neighbouring rows with the same sequence of outcomes the
    regions are painted as trapezoids joining the traced boundary points, so the
    fill follows the traced boundaries instead of stepping row by row; where the
    sequence changes between rows, each row keeps its own sequence up to the
    midpoint. The boundaries are drawn as lines through the traced points (dots),
    one line per kind of change (before -> after), broken where a row lacks it.
    """
    sweep = bds.attrs["sweep"]
    values = bds[sweep].values
    order = np.argsort(values)
    values = values[order]
    b = bds.isel({sweep: order})
    st_min, st_max = float(bds.attrs["st_min"]), float(bds.attrs["st_max"])
    edges = _row_edges(values, log_y)
    polys, colors, seen = [], [], set()
    points: dict[tuple[int, int, int], list[tuple[float, float]]] = {}
    row_xs, row_cs = [], []

    def band(xs, cs, y0, y1, xs1=None):
        # the regions of one row between heights y0 and y1 (trapezoids up to row xs1 when given)
        xs1 = xs if xs1 is None else xs1
        for k, code in enumerate(cs):
            polys.append([(xs[k], y0), (xs[k + 1], y0), (xs1[k + 1], y1), (xs1[k], y1)])
            colors.append(OUTCOME_COLORS[OUTCOME_NAMES[int(code)]])
            seen.add(OUTCOME_NAMES[int(code)])

    for r in range(values.size):
        n = int(b["n_transitions"].values[r])
        st = np.sqrt(b["stokes_lower"].values[r, :n] * b["stokes_upper"].values[r, :n])
        after = b["outcome_after"].values[r, :n]
        before = b["outcome_before"].values[r, :n]
        row_xs.append([st_min] + st.tolist() + [st_max])
        row_cs.append([int(b["outcome_first"].values[r])] + [int(a) for a in after])
        count: dict[tuple[int, int], int] = {}
        for s, c0, c1 in zip(st, before, after):
            key = (int(c0), int(c1))
            count[key] = count.get(key, 0) + 1
            points.setdefault(key + (count[key],), []).append((r, s))
    band(row_xs[0], row_cs[0], edges[0], values[0])
    band(row_xs[-1], row_cs[-1], values[-1], edges[-1])
    for r in range(values.size - 1):
        y0, y1 = values[r], values[r + 1]
        if row_cs[r] == row_cs[r + 1]:
            band(row_xs[r], row_cs[r], y0, y1, row_xs[r + 1])
        else:
            ym = math.sqrt(y0 * y1) if log_y else 0.5 * (y0 + y1)
            band(row_xs[r], row_cs[r], y0, ym)
            band(row_xs[r + 1], row_cs[r + 1], ym, y1)
    if ax is None:
        _, ax = plt.subplots()
    # opaque, lightened outcome colours: translucent polygons would darken where neighbours touch
    from matplotlib.colors import to_rgb  # noqa: PLC0415

    light = [tuple(0.45 + 0.55 * np.array(to_rgb(c))) for c in colors]
    ax.add_collection(PolyCollection(polys, facecolors=light, edgecolors=light, linewidths=0.3, antialiaseds=False))
    for pts in points.values():
        rows = np.array([p[0] for p in pts])
        st = np.array([p[1] for p in pts])
        y = values[rows]
        # break the line where consecutive rows do not both carry this boundary
        breaks = np.flatnonzero(np.diff(rows) != 1) + 1
        for seg_r, seg_s in zip(np.split(y, breaks), np.split(st, breaks)):
            ax.plot(seg_s, seg_r, color="black", linewidth=1.1, marker=".", markersize=2.5, zorder=4)
    ax.set_xscale("log")
    if log_y:
        ax.set_yscale("log")
    ax.set_xlim(st_min, st_max)
    ax.set_ylim(edges[0], edges[-1])
    for y, text in dashed:
        ax.axhline(y, color="black", linestyle="--", linewidth=1.2, zorder=5)
        ax.text(st_min * 1.05, y, " " + text, va="bottom", ha="left", fontsize=7.5, zorder=6)
    handles = _outcome_legend_handles([n for n in OUTCOME_NAMES if n in seen])
    handles.append(Line2D([], [], color="black", marker=".", label="traced boundary (bisection, points = rows)"))
    if experiment is not None:
        ax.axvspan(
            experiment.st_min,
            experiment.st_max,
            facecolor="none",
            edgecolor="0.2",
            hatch="\\\\",
            linewidth=0.6,
            zorder=3,
        )
        handles.append(
            Patch(
                facecolor="none",
                edgecolor="0.2",
                hatch="\\\\",
                label="experimental St range: " + " \u2192 ".join(experiment.outcomes),
            )
        )
    ax.set_xlabel(ST_LABEL)
    return ax, handles


def _experiment_from_attrs(bds: xr.Dataset) -> Experiment | None:
    a = bds.attrs
    if "experimental_stokes_min" not in a or not a.get("experimental_outcomes"):
        return None
    lo, hi = float(a["experimental_stokes_min"]), float(a["experimental_stokes_max"])
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return None
    return Experiment(lo, hi, tuple(str(a["experimental_outcomes"]).split(",")))


def fig06(bds: xr.Dataset):
    """Figure 6: regime map of x_f,2-3 (log) against St, dashed at x_0,2-3 and x_excess,2-3."""
    fig, ax = plt.subplots(figsize=(8.0, 5.4))
    a = bds.attrs
    dashed = [
        (a["x0_23_m"], f"x_0,2-3 = {a['x0_23_m'] * 1e6:g} \u00b5m"),
        (a["x_excess_23_m"], f"x_excess,2-3 = {a['x_excess_23_m'] * 1e6:g} \u00b5m"),
    ]
    ax, handles = regime_map(bds, ax, log_y=True, dashed=dashed, experiment=_experiment_from_attrs(bds))
    ax.set_ylabel("final 2-3 film thickness x_f,2-3 (m)")
    ax.legend(handles=handles, fontsize=7.5, loc="lower right", framealpha=0.9)
    ax.set_title(f"Figure 6: regime map, x_f,2-3 against St, case {table2_label(a['case'])}", fontsize=10)
    figure_footer(
        fig,
        [a["model"]],
        [a["solver"]],
        p_gt_text(float(a["p_gt_Pa"])),
        f"{bds.sizes['x_f23']} rows, boundaries to rtol {a['rtol']:g}",
    )
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    return fig


def fig09(bds: xr.Dataset, reported_range: tuple[float, float] = (4e8, 7e8)):
    """Figure 9: regime map of p_gt against St, dashed at the reported p_gt range."""
    fig, ax = plt.subplots(figsize=(8.0, 5.4))
    a = bds.attrs
    dashed = [
        (reported_range[0], f"p_gt = {reported_range[0]:.1e} Pa (Bair 2008)"),
        (reported_range[1], f"p_gt = {reported_range[1]:.1e} Pa (Angel et al. 2007)"),
    ]
    ax, handles = regime_map(bds, ax, log_y=True, dashed=dashed, experiment=_experiment_from_attrs(bds))
    ax.set_ylabel("glass-transition pressure p_gt (Pa)")
    ax.legend(handles=handles, fontsize=7.5, loc="lower right", framealpha=0.9)
    ax.set_title(f"Figure 9: regime map, p_gt against St, case {table2_label(a['case'])}", fontsize=10)
    figure_footer(
        fig,
        [a["model"]],
        [a["solver"]],
        "p_gt swept (y axis)",
        f"x_f,2-3 = {a['x_f23_m'] * 1e6:g} \u00b5m; {bds.sizes['p_gt']} rows, boundaries to rtol {a['rtol']:g}",
    )
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    return fig


def save(fig, stem_or_paths) -> None:
    """Save ``fig`` to each path (PNG at 150 dpi, PDF vector) and close it."""
    paths = [stem_or_paths] if isinstance(stem_or_paths, str) else list(stem_or_paths)
    for p in paths:
        fig.savefig(p, dpi=150)
    plt.close(fig)

"""Figures of the chain studies, from their datasets (:mod:`cradle.io.chains`)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from matplotlib.colors import ListedColormap
from matplotlib.patches import Patch, Rectangle

from cradle.analysis.chains import outside_stokes
from cradle.physics.validity import describe
from cradle.plot.style import EW_LABEL

_CONTACT_COLORS = ("#0072B2", "#E69F00", "#009E73", "#CC79A7", "#D55E00", "#56B4E9", "#F0E442", "0.3")


def _footer(fig, ds: xr.Dataset) -> None:
    fig.text(
        0.01,
        0.005,
        f"chains, model {ds.attrs.get('model')}, solver {ds.attrs.get('solver')}, "
        f"p_gt = {ds.attrs.get('p_gt_Pa', float('nan')):.3g} Pa",
        fontsize=7,
        color="0.35",
    )


def _st_c_bits(ds: xr.Dataset) -> np.ndarray:
    if "st_c_outside_validity" in ds:
        return ds["st_c_outside_validity"].values.astype(int)
    return np.zeros(ds["st_c"].shape, int)


def _points(ax, x, y, bits, marker, color, ls="-", label=None) -> None:
    """A line of St_c points, filled; an open marker drawn over each point whose ``bits`` flag the
    lane at that St_c outside the models' validity."""
    x, y, out = np.asarray(x), np.asarray(y, dtype=float), np.asarray(bits) != 0
    ax.plot(x, y, ls=ls, marker=marker, color=color, label=label)
    if out.any():
        ax.plot(x[out], y[out], marker, ls="none", mfc="white", mec=color, mew=1.4, zorder=3)


def _lanes_patch(color: str = "0.85") -> Patch:
    return Patch(facecolor=color, edgecolor="0.5", hatch="///")


def _validity_legend(ax, bits_list, extra=(), loc=None, outside: bool = False) -> None:
    """The legend, with an entry for the open markers of St_c outside validity (naming the failed
    checks) when there are any, and ``extra`` (handle, label) pairs (the shading)."""
    bits = int(np.bitwise_or.reduce(np.concatenate([np.ravel(b) for b in bits_list]).astype(int)))
    handles, labels = ax.get_legend_handles_labels()
    if bits:
        handles.append(plt.Line2D([], [], marker="o", ls="none", mfc="white", mec="0.2", mew=1.4))
        labels.append(f"St_c outside the models' validity (fails {describe(bits)})")
    for h, lab in extra:
        handles.append(h)
        labels.append(lab)
    if outside:  # beside the axes, off the shading
        ax.legend(handles, labels, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    else:
        ax.legend(handles, labels, fontsize=7, loc=loc)


def _shade_lanes(ax, ds: xr.Dataset, xs, width: float, offset: float = 0.0, color="0.85") -> bool:
    """Per row (chain length), a hatched bar over the St of contact 1-2 whose lanes are outside
    validity (any contact). Returns whether anything was shaded."""
    if "outside_validity" not in ds:
        return False
    st = ds["stokes"].values
    shaded = False
    for i, x in enumerate(xs):
        for lo, hi, _ in outside_stokes(st, ds["outside_validity"].values[i]):
            hi = ax.get_ylim()[1] if hi >= st[-1] else hi
            ax.add_patch(
                Rectangle(
                    (x + offset - width / 2, lo),
                    width,
                    hi - lo,
                    facecolor=color,
                    edgecolor="0.5",
                    hatch="///",
                    lw=0.0,
                    zorder=0,
                )
            )
            shaded = True
    return shaded


def _axis_is_chain_st(ds: xr.Dataset) -> bool:
    """Whether each contact's own St is the St of contact 1-2 (like spheres, one oil): then St_c
    and the lanes' St share the axis."""
    a, b = ds["st_c"].values, ds["st_c_chain"].values
    ok = np.isfinite(a) & np.isfinite(b)
    return bool(np.allclose(a[ok], b[ok], rtol=1e-9))


def fig_chain_st_c(ds: xr.Dataset):
    """Each contact's critical St against the number of spheres: the striker's contact, the last
    contact, and the interior (bridged) contacts; open markers where the lane at that St_c is
    outside the models' validity, and (where every contact's St is the chain's St) the St whose
    lanes are outside it hatched."""
    fig, ax = plt.subplots(figsize=(9.0, 4.4))
    ns = ds["n_bodies"].values
    st = ds["st_c"].values
    bits = _st_c_bits(ds)
    first = st[:, 0]
    last = np.array([st[i, n - 2] for i, n in enumerate(ns)])
    last_bits = np.array([bits[i, n - 2] for i, n in enumerate(ns)])
    _points(ax, ns, first, bits[:, 0], "o", _CONTACT_COLORS[0], label="contact 1-2 (striker leaves)")
    _points(ax, ns, last, last_bits, "s", _CONTACT_COLORS[1], label="last contact (N-1)-N (last ball leaves)")
    for i, n in enumerate(ns):
        inner = st[i, 1 : n - 2]
        if inner.size:
            _points(
                ax,
                np.full(inner.size, n),
                inner,
                bits[i, 1 : n - 2],
                "^",
                _CONTACT_COLORS[2],
                ls="none",
                label="interior contacts" if i == int(np.argmax(ns > 3)) else None,
            )
    ax.set_yscale("log")
    shaded = _axis_is_chain_st(ds) and _shade_lanes(ax, ds, ns, 0.5)
    ax.set_xlabel("number of spheres N")
    ax.set_ylabel("critical St of the contact, St_c (dimensionless)")
    ax.set_xticks(ns)
    ax.grid(True, which="both", alpha=0.3)
    extra = [(_lanes_patch(), "lanes outside the models' validity (St of contact 1-2)")] if shaded else []
    _validity_legend(ax, [bits], extra, outside=True)
    ax.set_title("Critical St per contact against chain length", fontsize=10)
    _footer(fig, ds)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    return fig


def fig_chain_outcomes(ds: xr.Dataset):
    """Along St, for each chain length, which contacts end agglomerated (one stripe per contact)."""
    ns = ds["n_bodies"].values
    st = ds["stokes"].values
    agg = ds["agglomerated"].values  # (n_bodies, stokes, contact), -1 beyond the chain
    rows, labels, ticks = [], [], []
    for i, n in enumerate(ns):
        for c in range(n - 1):
            rows.append(agg[i, :, c])
            labels.append(f"N={n}  {c + 1}-{c + 2}" if c in (0, n - 2) else f"{c + 1}-{c + 2}")
        rows.append(np.full(st.size, -1))
        labels.append("")
        ticks.append(len(rows) - 1)
    img = np.array(rows[:-1], dtype=float)
    labels = labels[:-1]
    fig, ax = plt.subplots(figsize=(7.2, 0.16 * len(labels) + 1.6))
    cmap = ListedColormap(["white", "#CC79A7", "#0072B2"])
    ax.pcolormesh(st, np.arange(len(labels) + 1) - 0.5, img[:, :-1] + 1, cmap=cmap, vmin=0, vmax=2, shading="flat")
    hatched = 0
    if "outside_validity" in ds:
        row = 0
        for i, n in enumerate(ns):
            for c in range(n - 1):
                for lo, hi, b in outside_stokes(st, ds["outside_validity"].values[i, :, c]):
                    j = int(np.searchsorted(st, hi))  # the cell of grid point j spans st[j] .. st[j + 1]
                    right = st[min(j + 1, st.size - 1)]
                    ax.add_patch(
                        Rectangle((lo, row - 0.5), right - lo, 1.0, fill=False, hatch="xxx", ec="0.15", lw=0.0)
                    )
                    hatched |= b
                row += 1
            row += 1
    ax.set_xscale("log")
    if hatched:
        ax.legend(
            [Patch(facecolor="white", edgecolor="0.15", hatch="xxx")],
            [f"contact outside the models' validity (fails {describe(hatched)})"],
            fontsize=7,
            loc="upper left",
            bbox_to_anchor=(0.0, -0.12 - 0.6 / len(labels)),
        )
    ax.set_yticks(np.arange(len(labels)))
    ax.set_yticklabels(labels, fontsize=6)
    ax.invert_yaxis()
    ax.set_xlabel("Stokes number of contact 1-2 at the striker speed (dimensionless)")
    ax.set_title("Contacts agglomerated (blue) or separated (pink) along St, per chain length", fontsize=10)
    _footer(fig, ds)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    return fig


def fig_wall_vs_sphere(ds: xr.Dataset):
    """e_w against the contact's own St for a sphere on a wall and the same sphere on a like sphere,
    with St_c marked."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    st = ds["stokes"].values
    bits = _st_c_bits(ds)
    for i in range(ds.sizes["case"]):
        color = _CONTACT_COLORS[i]
        wall = bool(ds["wall"].values[i])
        label = ("sphere on a wetted wall" if wall else "sphere on a like wetted sphere") + f" ({ds['case'].values[i]})"
        ax.plot(st, ds["e_w"].values[i], color=color, lw=1.8, label=label)
        s = float(ds["st_c"].values[i])
        if np.isfinite(s):
            out = int(bits[i])
            ax.axvline(
                s,
                color=color,
                ls=":" if out else "--",
                lw=1.0,
                label=f"St_c = {s:.4g}" + (f", outside the models' validity (fails {describe(out)})" if out else ""),
            )
        if "outside_validity" in ds:
            for k, (lo, hi, b) in enumerate(outside_stokes(st, ds["outside_validity"].values[i])):
                ax.axvspan(
                    lo,
                    hi,
                    facecolor=color,
                    alpha=0.12,
                    hatch="//" if i % 2 == 0 else "\\\\",
                    edgecolor=color,
                    lw=0.0,
                    label=f"outside the models' validity from St {lo:.3g} (fails {describe(b)})" if k == 0 else None,
                )
    ax.set_xscale("log")
    ax.set_xlim(st[0], st[-1])
    ax.set_ylim(bottom=0)
    ax.set_xlabel("Stokes number of the contact, m~ v0 / (6 pi mu a~^2) (dimensionless)")
    ax.set_ylabel(EW_LABEL)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title("Sphere on a wall beside the two-sphere collision of the same sphere", fontsize=10)
    _footer(fig, ds)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    return fig


def fig_striker_st_c(ds: xr.Dataset):
    """St_c of both contacts of a three-body chain against the striker's radius ratio."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    r = ds["radius_ratio"].values
    bits = _st_c_bits(ds)
    for c, lab in enumerate(ds["contact_label"].values):
        _points(
            ax,
            r,
            ds["st_c"].values[:, c],
            bits[:, c],
            "o",
            _CONTACT_COLORS[c],
            label=f"St_c,{lab} (the contact's own St)",
        )
        if c:  # contact 1-2's own St is the chain's St axis
            _points(
                ax,
                r,
                ds["st_c_chain"].values[:, c],
                bits[:, c],
                "D",
                _CONTACT_COLORS[c],
                ls=":",
                label=f"St_c,{lab} as the St of contact 1-2",
            )
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ticks = [r[0]]
    for x in r[1:]:  # label the ratios that do not crowd the previous label
        if np.log2(x / ticks[-1]) > 0.2:
            ticks.append(x)
    if ticks[-1] != r[-1]:
        ticks[-1] = r[-1]
    ax.set_xticks(ticks)
    ax.set_xticklabels([f"{x:g}" for x in ticks])
    ax.xaxis.set_minor_locator(plt.FixedLocator(r))
    ax.xaxis.set_minor_formatter(plt.NullFormatter())
    ax.set_xlabel("striker radius / target radius (dimensionless)")
    ax.set_ylabel("critical Stokes number St_c (dimensionless)")
    ax.grid(True, which="both", alpha=0.3)
    _validity_legend(ax, [bits])
    ax.set_title("Three-body chain with a striker of another size", fontsize=10)
    _footer(fig, ds)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    return fig


def fig_models_st_c(series: xr.Dataset, other: xr.Dataset):
    """St_c of the striker's and of the last contact against N under two models (the series model
    and, beside it, one that acts on every film at once), at the striker speed (the chain's St)."""
    fig, ax = plt.subplots(figsize=(9.6, 4.4))
    all_bits = []
    for ds, ls, mark in ((series, "-", "o"), (other, "--", "s")):
        ns = ds["n_bodies"].values
        st = ds["st_c_chain"].values
        bits = _st_c_bits(ds)
        all_bits.append(bits)
        name = f"{ds.attrs.get('model')} ({ds.attrs.get('solver')})"
        _points(ax, ns, st[:, 0], bits[:, 0], mark, _CONTACT_COLORS[0], ls, label=f"contact 1-2, {name}")
        last = np.array([st[i, n - 2] for i, n in enumerate(ns)])
        last_bits = np.array([bits[i, n - 2] for i, n in enumerate(ns)])
        _points(ax, ns, last, last_bits, mark, _CONTACT_COLORS[1], ls, label=f"last contact, {name}")
    ax.set_yscale("log")
    extra = []
    for ds, offset, color in ((series, -0.15, "0.85"), (other, 0.15, "#f3d9b1")):
        if _shade_lanes(ax, ds, ds["n_bodies"].values, 0.28, offset, color):
            side = "left" if offset < 0 else "right"
            extra.append(
                (_lanes_patch(color), f"lanes outside the models' validity, {ds.attrs.get('model')} ({side} of N)")
            )
    ax.set_xlabel("number of spheres N")
    ax.set_ylabel("St of contact 1-2 at the contact's St_c (dimensionless)")
    ax.set_xticks(series["n_bodies"].values)
    ax.grid(True, which="both", alpha=0.3)
    _validity_legend(ax, all_bits, extra, outside=True)
    ax.set_title(
        f"When the striker and the last ball leave: {series.attrs.get('model')} beside {other.attrs.get('model')}",
        fontsize=10,
    )
    fig.text(
        0.01,
        0.005,
        f"chains, p_gt = {series.attrs.get('p_gt_Pa', float('nan')):.3g} Pa; interior contacts: see the "
        "per-model figures",
        fontsize=7,
        color="0.35",
    )
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    return fig


__all__ = ["fig_chain_outcomes", "fig_chain_st_c", "fig_models_st_c", "fig_striker_st_c", "fig_wall_vs_sphere"]

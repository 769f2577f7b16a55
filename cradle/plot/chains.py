"""Figures of the chain studies, from their datasets (:mod:`cradle.io.chains`)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from matplotlib.colors import ListedColormap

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


def fig_chain_st_c(ds: xr.Dataset):
    """Each contact's critical St against the number of spheres: the striker's contact, the last
    contact, and the interior (bridged) contacts."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ns = ds["n_bodies"].values
    st = ds["st_c"].values
    first = st[:, 0]
    last = np.array([st[i, n - 2] for i, n in enumerate(ns)])
    ax.plot(ns, first, "o-", color=_CONTACT_COLORS[0], label="contact 1-2 (striker leaves)")
    ax.plot(ns, last, "s-", color=_CONTACT_COLORS[1], label="last contact (N-1)-N (last ball leaves)")
    for i, n in enumerate(ns):
        inner = st[i, 1 : n - 2]
        if inner.size:
            ax.plot(
                np.full(inner.size, n),
                inner,
                "^",
                color=_CONTACT_COLORS[2],
                label="interior contacts" if i == int(np.argmax(ns > 3)) else None,
            )
    ax.set_yscale("log")
    ax.set_xlabel("number of spheres N")
    ax.set_ylabel("critical St of the contact, St_c (dimensionless)")
    ax.set_xticks(ns)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="center right")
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
    ax.set_xscale("log")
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
    for i in range(ds.sizes["case"]):
        color = _CONTACT_COLORS[i]
        wall = bool(ds["wall"].values[i])
        label = ("sphere on a wetted wall" if wall else "sphere on a like wetted sphere") + f" ({ds['case'].values[i]})"
        ax.plot(st, ds["e_w"].values[i], color=color, lw=1.8, label=label)
        s = float(ds["st_c"].values[i])
        if np.isfinite(s):
            ax.axvline(s, color=color, ls="--", lw=1.0, label=f"St_c = {s:.4g}")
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
    for c, lab in enumerate(ds["contact_label"].values):
        ax.plot(r, ds["st_c"].values[:, c], "o-", color=_CONTACT_COLORS[c], label=f"St_c,{lab} (the contact's own St)")
        if c:  # contact 1-2's own St is the chain's St axis
            ax.plot(
                r,
                ds["st_c_chain"].values[:, c],
                "x:",
                color=_CONTACT_COLORS[c],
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
    ax.legend(fontsize=8)
    ax.set_title("Three-body chain with a striker of another size", fontsize=10)
    _footer(fig, ds)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    return fig


def fig_models_st_c(series: xr.Dataset, other: xr.Dataset):
    """St_c of the striker's and of the last contact against N under two models (the series model
    and, beside it, one that acts on every film at once), at the striker speed (the chain's St)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for ds, ls, mark in ((series, "-", "o"), (other, "--", "s")):
        ns = ds["n_bodies"].values
        st = ds["st_c_chain"].values
        name = f"{ds.attrs.get('model')} ({ds.attrs.get('solver')})"
        ax.plot(ns, st[:, 0], ls, marker=mark, color=_CONTACT_COLORS[0], label=f"contact 1-2, {name}")
        last = np.array([st[i, n - 2] for i, n in enumerate(ns)])
        ax.plot(ns, last, ls, marker=mark, color=_CONTACT_COLORS[1], label=f"last contact, {name}")
    ax.set_yscale("log")
    ax.set_xlabel("number of spheres N")
    ax.set_ylabel("St of contact 1-2 at the contact's St_c (dimensionless)")
    ax.set_xticks(series["n_bodies"].values)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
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

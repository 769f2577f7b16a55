"""The million-point regime map figure: outcome at every (St, p_gt) point with the traced St_c."""

from __future__ import annotations

import numpy as np

from cradle.analysis.regime import RegimeMap
from cradle.physics.constants import P_GT_RANGE
from cradle.physics.parameters import OUTCOME_NAMES
from cradle.plot.style import OUTCOME_COLORS


def plot_regime_map(rm: RegimeMap, trace: dict | None = None):
    """The outcome at every grid point (St on a log axis, p_gt on a log axis), with the traced
    St_c,1-2 and St_c,2-3 of ``trace`` (from :func:`trace_critical_stokes` over p_gt rows) drawn on it."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    fig, ax = plt.subplots(figsize=(7.5, 5.2), constrained_layout=True)
    palette = [OUTCOME_COLORS[n] for n in OUTCOME_NAMES]
    cmap = ListedColormap(palette)
    norm = BoundaryNorm(np.arange(-0.5, len(OUTCOME_NAMES)), cmap.N)
    ax.pcolormesh(rm.stokes, rm.p_gt, rm.outcome.T, cmap=cmap, norm=norm, shading="nearest", rasterized=True)
    handles = [Patch(color=c, label=n) for c, n in zip(palette, OUTCOME_NAMES)]
    if trace is not None:
        (l12,) = ax.plot(trace["st_c12"], trace["p_gt"], "k-", lw=1.4, label="St_c,1-2 (traced, rtol 1e-8)")
        (l23,) = ax.plot(trace["st_c23"], trace["p_gt"], "w--", lw=1.4, label="St_c,2-3 (traced, rtol 1e-8)")
        handles += [l12, l23]
    for p in P_GT_RANGE:
        ax.axhline(p, color="0.2", lw=0.8, ls=":")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("Stokes number St of pair 1-2 (eq 1) / 1")
    ax.set_ylabel("glass-transition pressure p_gt / Pa")
    n_st, n_p = rm.outcome.shape
    ax.set_title(
        f"Regime map of {rm.case}: model {rm.model}, closed form, {n_st} x {n_p} points "
        f"({rm.elapsed_s:.1f} s, {rm.workers} thread(s))\nx_f,2-3 = {rm.x_f23 * 1e6:.4g} um; "
        f"dotted: reported p_gt range {P_GT_RANGE[0]:.0e}-{P_GT_RANGE[1]:.0e} Pa",
        fontsize=9,
    )
    ax.legend(handles=handles, fontsize=8, loc="upper left", framealpha=0.85)
    return fig

"""The work-precision figure: error in e_w against cost, one line per integrator and tolerance sweep."""

from __future__ import annotations

import numpy as np

from cradle.analysis.workprecision import summarise

#: Errors below this are drawn at this floor, the bottom of the plot (a run can agree
#: exactly: e_w = 0 for both when both agglomerate), so that no point leaves the axes.
ERROR_FLOOR = 2e-13


def plot_work_precision(ds):
    """Two panels: worst e_w error against mean wall time and against nfev per collision.

    Solid lines: two-body collisions (both films); dashed: three-body series.
    A red-edged X marks a (method, rtol) point at which at least one run failed
    (solver status, time limit, misclassified outcome or missed event); it is drawn
    at the worst error including the failed runs, or on the 'failed' band at the top
    when the failed runs have no error to show.
    """
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(14.5, 5.6), constrained_layout=True)
    colors = plt.get_cmap("tab10")
    fail_y = 3.0
    groups = [(("two_body_12", "two_body_23"), "-", "o", "two-body"), (("three_body",), "--", "s", "three-body")]
    for ax, xkey, xlabel in (
        (axes[0], "time", "mean wall time per problem / s (two-body: one collision; three-body: one series)"),
        (axes[1], "nfev", "function evaluations per problem"),
    ):
        for kinds, ls, mk, glabel in groups:
            if not np.isin(ds["kind"].values, list(kinds)).any():
                continue
            s = summarise(ds, kinds)
            for im, meth in enumerate(ds.method.values):
                x = s[xkey][im]
                y = np.clip(s["error"][im], ERROR_FLOOR, None)
                ax.plot(x, y, ls=ls, marker=mk, ms=5, color=colors(im), label=f"{meth} ({glabel})")
                bad = s["n_failed"][im] > 0
                if np.any(bad):
                    yb = np.where(
                        np.isfinite(s["error_including_failures"][im]),
                        np.clip(s["error_including_failures"][im], ERROR_FLOOR, None),
                        fail_y,
                    )
                    ax.scatter(
                        x[bad],
                        yb[bad],
                        marker="X",
                        s=90,
                        facecolor=colors(im),
                        edgecolor="red",
                        linewidths=1.5,
                        zorder=5,
                    )
                    for xi, yi, nf in zip(x[bad], yb[bad], s["n_failed"][im][bad]):
                        ax.annotate(
                            f"{nf}/{s['n_problems']}",
                            (xi, yi),
                            textcoords="offset points",
                            xytext=(4, 4),
                            fontsize=7,
                            color="red",
                        )
        if xkey == "time":
            two = np.isin(ds["kind"].values, ["two_body_12", "two_body_23"])
            t_lane = float(np.nanmean(ds["closed_form_time_per_lane"].values[two]))
            t_one = float(np.nanmean(ds["closed_form_time_single"].values[two]))
            ax.axvline(t_lane, color="k", lw=1.2, ls=":")
            ax.axvline(t_one, color="k", lw=1.2, ls="-.")
            ax.text(
                t_lane, 3 * ERROR_FLOOR, " closed form\n (reference)\n vectorised,\n per lane", fontsize=7, va="bottom"
            )
            ax.text(t_one, 3 * ERROR_FLOOR, " closed form,\n one call\n per collision", fontsize=7, va="bottom")
        ax.axhline(fail_y, color="red", lw=0.8, alpha=0.5)
        ax.text(
            ax.get_xlim()[0] if xkey == "nfev" else 1e-7,
            fail_y * 1.3,
            "failed (no error to show)",
            fontsize=7,
            color="red",
        )
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(ERROR_FLOOR / 2, 30)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("worst |e_w(ode) - e_w(closed form)| / 1")
        ax.grid(True, which="major", alpha=0.3)
    axes[0].set_xlim(left=3e-7)
    cases = ", ".join(sorted(set(ds["case"].values.tolist())))
    rts = sorted(float(r) for r in ds.rtol.values)
    rt = ", ".join(f"{r:g}" for r in rts[::-1]) if len(rts) <= 4 else f"{rts[-1]:g} ... {rts[0]:g} ({len(rts)} values)"
    fig.suptitle(
        f"Work-precision: time integrators (solve_ivp; compiled_dopri5; CVODE by scikit-sundae, numbalsoda_lsoda by "
        f"numbalsoda) against the closed form (reference), "
        f"model {ds.attrs['model']}, "
        f"p_gt = {ds.attrs['p_gt_Pa']:.3g} Pa\ncases {cases}; rtol {rt} (points left to right: looser to tighter); "
        f"v_threshold {ds.attrs['v_threshold']:g} v0, t_max {ds.attrs['t_max']:g} x0/v0; X = failed runs (count)"
        + (
            f"; not installed here: {ds.attrs['methods_not_installed']}"
            if ds.attrs.get("methods_not_installed")
            else ""
        ),
        fontsize=9,
    )
    from matplotlib.lines import Line2D
    from matplotlib.ticker import LogFormatterSciNotation, LogLocator, NullFormatter

    axes[0].xaxis.set_minor_formatter(NullFormatter())
    axes[1].xaxis.set_minor_locator(LogLocator(subs=(2.0, 5.0)))
    axes[1].xaxis.set_minor_formatter(LogFormatterSciNotation(labelOnlyBase=False, minor_thresholds=(3, 1)))
    handles, labels = axes[1].get_legend_handles_labels()
    handles.append(Line2D([], [], ls="none", marker="X", ms=9, mfc="0.6", mec="red", mew=1.5))
    labels.append("at least one failed run (failed/total)")
    # beside the panels: with the peers there are up to ten methods, too many to sit over the data
    axes[1].legend(handles, labels, fontsize=7, ncol=1, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return fig

"""The uncertainty study's figure: robust and ambiguous outcome bands along St, per case."""

from __future__ import annotations

import numpy as np

from cradle.analysis.uncertainty import INPUTS, case_bands, mask_names
from cradle.physics.parameters import OUTCOME_NAMES
from cradle.plot.style import OUTCOME_COLORS


def plot_robust_bands(ds, st_limits: tuple[float, float] | None = None):
    """One horizontal bar per case along St: robust segments in the outcome's colour, ambiguous
    segments hatched (colours of the outcomes they can take), experimental St range and observed
    sequence annotated, nominal transitions marked."""
    import matplotlib.pyplot as plt  # noqa: PLC0415
    from matplotlib.patches import Patch, Rectangle  # noqa: PLC0415

    colors = OUTCOME_COLORS
    cases = [str(c) for c in ds.case.values]
    fig, ax = plt.subplots(figsize=(10, 0.8 * len(cases) + 2.2))
    if st_limits is None and not np.any(np.isfinite(ds.experimental_st_lower.values)):
        st_limits = (float(ds.stokes[0]), float(ds.stokes[-1]))  # no case has an experimental range
    if st_limits is None:
        lo = float(np.nanmin(ds.experimental_st_lower)) / 3
        hi = float(np.nanmax(ds.experimental_st_upper)) * 10
        st_limits = (max(lo, float(ds.stokes[0])), min(hi, float(ds.stokes[-1])))
    for row, c in enumerate(cases):
        y = len(cases) - 1 - row
        for s_lo, s_hi, mk in case_bands(ds, c):
            names = mask_names(mk).split("+")
            if len(names) == 1:
                ax.add_patch(Rectangle((s_lo, y - 0.3), s_hi - s_lo, 0.6, facecolor=colors[names[0]], edgecolor="none"))
            else:  # one fixed stripe per possible outcome (FA at the bottom), hatched over
                h = 0.6 / len(OUTCOME_NAMES)
                for i, n in enumerate(OUTCOME_NAMES):
                    if n in names:
                        ax.add_patch(
                            Rectangle(
                                (s_lo, y - 0.3 + i * h),
                                s_hi - s_lo,
                                h,
                                facecolor=colors[n],
                                alpha=0.55,
                                edgecolor="none",
                            )
                        )
                ax.add_patch(
                    Rectangle(
                        (s_lo, y - 0.3),
                        s_hi - s_lo,
                        0.6,
                        facecolor="none",
                        hatch="///",
                        edgecolor="black",
                        linewidth=0.0,
                    )
                )
        d = ds.sel(case=c)
        for tr in str(d.nominal_transitions.values).split("; "):
            if "@" in tr:
                ax.plot([float(tr.split("@")[1])] * 2, [y - 0.36, y + 0.36], color="black", lw=1.0)
        e_lo, e_hi = float(d.experimental_st_lower), float(d.experimental_st_upper)
        if np.isfinite(e_lo):
            ax.annotate(
                "",
                xy=(e_lo, y + 0.42),
                xytext=(e_hi, y + 0.42),
                arrowprops={"arrowstyle": "|-|", "color": "tab:purple", "lw": 1.2, "shrinkA": 0, "shrinkB": 0},
            )
            ax.text(
                np.sqrt(e_lo * e_hi),
                y + 0.47,
                f"exp. {d.experimental_sequence.values}",
                ha="center",
                va="bottom",
                fontsize=7,
                color="tab:purple",
            )
        ax.text(
            st_limits[1] * 0.97,
            y + 0.47,
            f"nominal: {d.nominal_sequence.values}",
            ha="right",
            va="bottom",
            fontsize=7,
            color="black",
        )
    ax.set_xscale("log")
    ax.set_xlim(*st_limits)
    ax.set_ylim(-0.5, len(cases) - 0.2)
    ax.set_yticks(range(len(cases)))
    ax.set_yticklabels([str(ds.sel(case=c).case_label.values) for c in reversed(cases)])
    ax.set_xlabel("St of the nominal 1-2 pair, St = v0 / K_nominal (eq 1)  [-]")
    handles = [Patch(facecolor=colors[n], label=f"{n} (robust)") for n in OUTCOME_NAMES]
    handles.append(
        Patch(
            facecolor="white",
            edgecolor="black",
            hatch="///",
            label="ambiguous: stripes = possible outcomes (FA, NC, RNC, FS bottom to top)",
        )
    )
    handles.append(plt.Line2D([], [], color="black", lw=1.0, label="transition at nominal inputs"))
    handles.append(plt.Line2D([], [], color="tab:purple", lw=1.2, label="experimental St range, observed sequence"))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=4, fontsize=7, frameon=False)
    inputs = ", ".join(sorted({INPUTS[k][3].split(" ")[-1] for k in INPUTS if f"{INPUTS[k][0]}_lower" in ds}))
    ax.set_title(
        f"Outcome robustness over the input box ({inputs}); model {ds.attrs.get('model')}, "
        f"closed-form solver, nominal p_gt = {float(ds.attrs.get('p_gt_nominal_Pa')):.3g} Pa",
        fontsize=9,
    )
    fig.tight_layout()
    return fig

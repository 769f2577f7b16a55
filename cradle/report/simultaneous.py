"""The simultaneous-model comparison as tables (Markdown, CSV, JSON rows) and the claim-12 verdict.

Three models per case (:data:`cradle.analysis.simultaneous.ATTRIBUTION_MODELS`): the series
model, the series model with the simultaneous model's gap bookkeeping ("continuous gaps") and
the simultaneous model. Each St_c shift from the first to the last is split into a bookkeeping
and a simultaneity part (:func:`cradle.analysis.simultaneous.attribute_shift`), and the outcome
windows along St are compared, not only the sequences.
"""

from __future__ import annotations

import math

import numpy as np

from cradle.analysis.simultaneous import attribute_shift
from cradle.analysis.transitions import pair_agglomerated
from cradle.analysis.windows import windows_from_changes
from cradle.physics.parameters import OUTCOME_NAMES
from cradle.report.claims import HOLDS, NOT, PARTLY, UNDECIDED, Claim
from cradle.report.tables import csv_text, markdown_table

TABLE_COLUMNS = (
    "case",
    "viscosity_cP",
    "st_exp_min",
    "st_exp_max",
    "experimental",
    "paper_predicted",
    "series_full",
    "series_in_range",
    "series_st_c12",
    "series_st_c23",
    "simultaneous_full",
    "simultaneous_in_range",
    "simultaneous_st_c12",
    "simultaneous_st_c23",
    "towards_experiment",
    "flagged",
    "continuous_full",
    "continuous_st_c12",
    "continuous_st_c23",
    "bookkeeping_shift_12",
    "simultaneity_shift_12",
    "bookkeeping_shift_23",
    "simultaneity_shift_23",
)

#: How each model of a row is named in the tables and the verdict.
MODEL_LABELS = {"series": "series", "continuous": "series, continuous gaps", "simultaneous": "simultaneous"}


def _distance_to_experiment(row: dict, which: str) -> float:
    """How far a model's St_c lie from the experimental St range (0 inside), in decades (log10 St).

    The experiments see FA, RNC, FS inside their range: both pairs separate within it.
    """
    lo, hi = math.log10(row["st_exp_min"]), math.log10(row["st_exp_max"])
    d = 0.0
    for pair in ("12", "23"):
        st = row[f"{which}_st_c{pair}"]
        if not math.isfinite(st):
            d += 3.0  # never separates in the traced range: count as far away
            continue
        x = math.log10(st)
        d += max(lo - x, 0.0, x - hi)
    return d


def towards_experiment(row: dict) -> str:
    """Does the simultaneous treatment move this case's prediction towards the experiment?

    "yes" when its in-range sequence matches the experiment and the series one does not,
    "no" when the reverse; otherwise decided by whether the St_c move closer to the
    experimental St range (sum of log10 distances), "same" within 0.01 decade.
    """
    exp = tuple(row["experimental"])
    s_ok = tuple(row["series_in_range"]) == exp
    m_ok = tuple(row["simultaneous_in_range"]) == exp
    if m_ok != s_ok:
        return "yes" if m_ok else "no"
    ds, dm = _distance_to_experiment(row, "series"), _distance_to_experiment(row, "simultaneous")
    if abs(ds - dm) < 0.01:
        return "same"
    return "yes" if dm < ds else "no"


def _fmt_seq(seq) -> str:
    return ", ".join(seq) if seq else "(none)"


def shifts(row: dict) -> dict:
    """:func:`cradle.analysis.simultaneous.attribute_shift` of both pairs of a row: {'12': ..., '23': ...}."""
    return {
        pair: attribute_shift(row[f"series_st_c{pair}"], row[f"continuous_st_c{pair}"], row[f"simultaneous_st_c{pair}"])
        for pair in ("12", "23")
    }


def windows(row: dict, which: str) -> list[tuple[str, float, float]]:
    """The outcome windows (outcome, St from, St to) of model ``which`` of a row, over its traced St range."""
    seq = row[f"{which}_full"]
    return windows_from_changes(seq[0], row[f"{which}_transitions"], *row["st_range"])


def _fmt_windows(wins) -> str:
    return ", ".join(f"{name} {lo:.3g}-{hi:.3g}" for name, lo, hi in wins)


def _fmt_shift(x: float) -> str:
    if not math.isfinite(x):
        return "n/a"
    return "0" if x == 0 else f"{x:+.3g}"


def table_markdown(rows: list[dict], title: str = "") -> str:
    """Table 2 with the simultaneous model's sequences and St_c next to the series model and the experiment."""
    lines = [f"# {title or 'Table 2: series and simultaneous three-body models'}", ""]
    if rows:
        r0 = rows[0]
        lines += [
            (
                f"p_gt = {r0['p_gt']:.3g} Pa. Sequences traced along St over {r0['st_range'][0]:g}-"
                f"{r0['st_range'][1]:g} ({r0['n_grid']}-point log grid, bisection to rtol {r0['rtol']:g}); 'in range' "
                "over the experimental St range of the case. Series: model `current`, closed form. Simultaneous: model "
                f"`simultaneous` (cradle.solvers.simultaneous, {r0.get('integrator', 'integrator not recorded')}). "
                "St_c: first St at which the pair is no longer agglomerated. The attribution of the St_c shifts to the "
                "gap bookkeeping and to simultaneity is the table below."
            ),
            "",
        ]
    head = (
        "case",
        "exp. St range",
        "experiment",
        "paper",
        "series (in range)",
        "series (full)",
        "series St_c,1-2 / 2-3",
        "simultaneous (in range)",
        "simultaneous (full)",
        "simult. St_c,1-2 / 2-3",
        "towards experiment?",
        "flagged lanes",
    )
    lines.append(
        markdown_table(
            [
                [
                    r["label"],
                    f"{r['st_exp_min']:.3g}-{r['st_exp_max']:.3g}",
                    _fmt_seq(r["experimental"]),
                    _fmt_seq(r["paper_predicted"]),
                    _fmt_seq(r["series_in_range"]),
                    _fmt_seq(r["series_full"]),
                    f"{r['series_st_c12']:.4g} / {r['series_st_c23']:.4g}",
                    _fmt_seq(r["simultaneous_in_range"]),
                    _fmt_seq(r["simultaneous_full"]),
                    f"{r['simultaneous_st_c12']:.4g} / {r['simultaneous_st_c23']:.4g}",
                    towards_experiment(r),
                    str(r["flagged"]),
                ]
                for r in rows
            ],
            head,
        )
    )
    if rows:
        lines += ["", attribution_markdown(rows)]
    return "\n".join(lines) + "\n"


def attribution_markdown(rows: list[dict], level: int = 2) -> str:
    """Per case: St_c of the three models, each shift split into bookkeeping and simultaneity,
    the outcome windows of each model, and what the bookkeeping changes lane by lane.
    ``level``: the heading level of the section."""
    lines = [
        f"{'#' * level} Attribution of the St_c shifts",
        "",
        (
            "Series: model `current`, closed form, every repeat of a pair from its x0. Series, continuous gaps: the "
            "same, with the simultaneous model's gap bookkeeping (each repeat of a pair starts where its last "
            "collision left it: its rest gap, or x_f after separating, x_excess for the 2-3 pair). Bookkeeping shift "
            "= St_c(continuous gaps) - St_c(series); simultaneity shift = St_c(simultaneous) - St_c(continuous gaps); "
            "they add up to the total shift."
        ),
        "",
    ]
    head = (
        "case",
        "pair",
        "St_c series",
        "St_c continuous gaps",
        "St_c simultaneous",
        "bookkeeping shift",
        "simultaneity shift",
        "total shift",
    )
    cells = []
    for r in rows:
        sh = shifts(r)
        for pair in ("12", "23"):
            a = sh[pair]
            cells.append(
                [
                    r["label"],
                    f"{pair[0]}-{pair[1]}",
                    f"{r[f'series_st_c{pair}']:.4g}",
                    f"{r[f'continuous_st_c{pair}']:.4g}",
                    f"{r[f'simultaneous_st_c{pair}']:.4g}",
                    _fmt_shift(a["bookkeeping"]),
                    _fmt_shift(a["simultaneity"]),
                    _fmt_shift(a["total"]),
                ]
            )
    lines.append(markdown_table(cells, head))
    lines += ["", f"{'#' * (level + 1)} Outcome windows along St", ""]
    head = ("case", *(MODEL_LABELS[w] for w in ("series", "continuous", "simultaneous")), "bookkeeping, lane by lane")
    cells = []
    for r in rows:
        e = r.get("continuous_effect") or {}
        eff = (
            f"{e.get('outcome_changes', 0)} outcome changes, max abs. e_w change {e.get('max_ew_difference', 0.0):.2g}, "
            f"{e.get('rebound_count_changes', 0)} rebound-count changes in {e.get('repeat_lanes', 0)} of "
            f"{e.get('lanes', 0)} lanes with a repeated collision"
        )
        cells.append(
            [r["label"], *(_fmt_windows(windows(r, w)) for w in ("series", "continuous", "simultaneous")), eff]
        )
    lines.append(markdown_table(cells, head))
    return "\n".join(lines) + "\n"


def _csv_cell(v) -> str:
    if isinstance(v, tuple):
        return ",".join(v)
    return f"{v:.10g}" if isinstance(v, float) else str(v)


def table_csv(rows: list[dict]) -> str:
    """The comparison as CSV: sequences comma-joined, numbers to 10 significant digits; the
    bookkeeping and simultaneity parts of each St_c shift (:func:`shifts`)."""

    def cell(r, sh, col):
        if col == "towards_experiment":
            return towards_experiment(r)
        if col.startswith(("bookkeeping_shift_", "simultaneity_shift_")):
            part, pair = col.rsplit("_shift_", 1)
            return sh[pair][part]
        return r[col]

    out = []
    for r in rows:
        sh = shifts(r)
        out.append([_csv_cell(cell(r, sh, col)) for col in TABLE_COLUMNS])
    return csv_text(out, TABLE_COLUMNS)


def _allowance(row: dict, which: str, pair: str) -> float:
    """How far model ``which``'s own St_c of ``pair`` moves over the p_gt range 4-7e8 Pa (St)."""
    a = row[f"{which}_st_c{pair}"]
    ref = [v for v in row[f"{which}_st_c{pair}_p_gt_range"] if math.isfinite(v)]
    return max((abs(v - a) for v in ref), default=0.0) if math.isfinite(a) else 0.0


def _modest(row: dict, pair: str, base: str = "series", other: str = "simultaneous") -> tuple[bool, float, float]:
    """Whether St_c of ``pair`` moved from model ``base`` to ``other`` by no more than the p_gt
    uncertainty moves ``base``'s own St_c.

    Returns (modest, |change|, allowance), both in St.
    """
    a, b = row[f"{base}_st_c{pair}"], row[f"{other}_st_c{pair}"]
    allowance = _allowance(row, base, pair)
    if not (math.isfinite(a) and math.isfinite(b)):
        same = math.isfinite(a) == math.isfinite(b)
        return same, (0.0 if same else math.inf), allowance
    return abs(b - a) <= allowance, abs(b - a), allowance


def _edge_allowances(row: dict, which: str) -> list[float]:
    """How far each outcome change (window edge) of model ``which`` moves over the p_gt range 4-7e8 Pa.

    From the model's traces at the ends of the range (``{which}_transitions_p_gt_range``) where
    its sequence there is the nominal one; where it is not at either end (or the traces are
    absent), the St_c allowance (:func:`_allowance`) of the pairs that change state at the edge.
    """
    nominal = row[f"{which}_transitions"]
    names = [n for _, n in nominal]
    matched = [tr for tr in row.get(f"{which}_transitions_p_gt_range", ()) if [n for _, n in tr] == names]
    out = []
    before = OUTCOME_NAMES.index(row[f"{which}_full"][0])
    for i, (st, name) in enumerate(nominal):
        after = OUTCOME_NAMES.index(name)
        if matched:
            out.append(max(abs(tr[i][0] - st) for tr in matched))
        else:
            changed = [p for p in ("12", "23") if pair_agglomerated(before, p) != pair_agglomerated(after, p)]
            out.append(max((_allowance(row, which, p) for p in changed), default=0.0))
        before = after
    return out


def _windows_kept(row: dict, base: str, other: str) -> tuple[bool, float]:
    """Whether ``other``'s outcome windows are ``base``'s within the p_gt uncertainty.

    The sequences must be equal and every window edge (an outcome change) move by no more
    than the same edge of ``base`` moves over the p_gt range (:func:`_edge_allowances`).
    Returns (kept, largest edge move in St; inf when the sequences differ).
    """
    if tuple(row[f"{base}_full"]) != tuple(row[f"{other}_full"]):
        return False, math.inf
    kept, worst = True, 0.0
    for (st_a, _), (st_b, _), allowance in zip(
        row[f"{base}_transitions"], row[f"{other}_transitions"], _edge_allowances(row, base)
    ):
        kept &= abs(st_b - st_a) <= allowance
        worst = max(worst, abs(st_b - st_a))
    return kept, worst


def simultaneous_claim_verdict(rows: list[dict], ew_difference: float | None = None):
    """Reproduction-report entry for section 3's statement that a three-body treatment "leads to
    modest quantitative changes though does not appreciably change the predicted outcomes
    (i.e., regime map)".

    Decided from :func:`cradle.analysis.simultaneous.compare_with_series` rows, on what treating
    both films at once changes: the series model with the simultaneous model's gap bookkeeping
    (continuous gaps) against the simultaneous model, so that the bookkeeping, which a series
    model can adopt as well, is not counted as a three-body effect; the bookkeeping's own part
    is reported beside it. Quantitative part ("modest"): both St_c of a case move by no more
    than the continuous-gap series model's own St_c move when p_gt spans the literature range
    4-7e8 Pa (``cradle.physics.constants.P_GT_RANGE``). Outcome part ("regime map"): the
    sequences are equal and every outcome window's edge moves by no more than that edge of the
    continuous-gap series model moves over the same p_gt range (:func:`_windows_kept`). ``ew_difference``: largest |e_w| difference on a common grid,
    reported only. Returns a :class:`cradle.report.claims.Claim` (number 12): holds when both
    parts hold in every case, partly when some part holds somewhere, else does not hold.
    """

    statement = (
        "Section 3: a three-body treatment leads to modest quantitative changes but does not "
        "appreciably change the predicted outcomes (regime map)"
    )
    source = "results/table2_simultaneous.md, results/simultaneous/simultaneous_ew.png"
    if not rows:
        return Claim(12, statement, UNDECIDED, [], source, "no simultaneous-model results yet")
    numbers = []
    n_modest = n_windows = n_same_seq = n_book_modest = n_direct = 0
    sum_book = sum_sim = 0.0
    largest = {"bookkeeping": (0.0, ""), "simultaneity": (0.0, "")}
    lanes = {"outcome_changes": 0, "max_ew_difference": 0.0, "repeat_lanes": 0, "lanes": 0, "rebound_count_changes": 0}
    for r in rows:
        sh = shifts(r)
        parts = [_modest(r, pair, "continuous", "simultaneous") for pair in ("12", "23")]
        book = [_modest(r, pair, "series", "continuous") for pair in ("12", "23")]
        modest = all(p[0] for p in parts)
        kept, worst_edge = _windows_kept(r, "continuous", "simultaneous")
        n_modest += modest
        n_windows += kept
        n_same_seq += tuple(r["continuous_full"]) == tuple(r["simultaneous_full"])
        n_book_modest += all(b[0] for b in book) and _windows_kept(r, "series", "continuous")[0]
        # the paper's comparison as it stands, bookkeeping and simultaneity together
        n_direct += (
            all(_modest(r, pair, "series", "simultaneous")[0] for pair in ("12", "23"))
            and _windows_kept(r, "series", "simultaneous")[0]
        )
        for pair in ("12", "23"):
            for part in ("bookkeeping", "simultaneity"):
                x = sh[pair][part]
                if math.isfinite(x):
                    if part == "bookkeeping":
                        sum_book += abs(x)
                    else:
                        sum_sim += abs(x)
                    if abs(x) > largest[part][0]:
                        largest[part] = (abs(x), f"{r['case']} St_c,{pair[0]}-{pair[1]}")
        e = r.get("continuous_effect") or {}
        for k in ("outcome_changes", "repeat_lanes", "lanes", "rebound_count_changes"):
            lanes[k] += int(e.get(k, 0))
        lanes["max_ew_difference"] = max(lanes["max_ew_difference"], float(e.get("max_ew_difference", 0.0)))
        numbers.append(
            f"{r['case']}: St_c,1-2 / 2-3 series {r['series_st_c12']:.4g} / {r['series_st_c23']:.4g}, continuous "
            f"gaps {r['continuous_st_c12']:.4g} / {r['continuous_st_c23']:.4g}, simultaneous "
            f"{r['simultaneous_st_c12']:.4g} / {r['simultaneous_st_c23']:.4g}; bookkeeping shift "
            f"{_fmt_shift(sh['12']['bookkeeping'])} / {_fmt_shift(sh['23']['bookkeeping'])}, simultaneity shift "
            f"{_fmt_shift(sh['12']['simultaneity'])} / {_fmt_shift(sh['23']['simultaneity'])} against the p_gt "
            f"allowance {parts[0][2]:.3g} / {parts[1][2]:.3g} ({'modest' if modest else 'larger'}); windows: "
            f"series {_fmt_windows(windows(r, 'series'))}; continuous gaps {_fmt_windows(windows(r, 'continuous'))}; "
            f"simultaneous {_fmt_windows(windows(r, 'simultaneous'))} (edges "
            f"{'within' if kept else 'beyond'} the allowance"
            + (f", largest move {worst_edge:.3g}" if math.isfinite(worst_edge) else ", other sequence")
            + f"); experiment {_fmt_seq(r['experimental'])}"
        )
    if ew_difference is not None:
        numbers.append(f"largest |e_w(simultaneous) - e_w(series)| on the study grid: {ew_difference:.3g}")
    n = len(rows)
    verdict = HOLDS if n_modest == n and n_windows == n else (PARTLY if (n_modest or n_windows) else NOT)
    total = sum_book + sum_sim
    share = (
        f"{100.0 * sum_book / total:.3g} % to the gap bookkeeping and {100.0 * sum_sim / total:.3g} % to simultaneity"
        if total > 0
        else "nothing to either (no St_c moved)"
    )

    def _largest(part):
        x, where = largest[part]
        return f"{x:.3g} ({where})" if where else "0"

    expl = (
        f"Attribution: of the summed |St_c shift| from the series to the simultaneous model over the {n} cases and "
        f"both pairs ({total:.3g} in St), {share}. The largest bookkeeping shift is {_largest('bookkeeping')}, the "
        f"largest simultaneity shift {_largest('simultaneity')}. Lane by lane on the traced St grids the bookkeeping "
        f"changes {lanes['outcome_changes']} outcomes and e_w by at most {lanes['max_ew_difference']:.2g}, the "
        f"number of rebounds in {lanes['rebound_count_changes']} lanes ({lanes['repeat_lanes']} of {lanes['lanes']} "
        "lanes have a repeated pair collision, where it can act); its "
        f"St_c shifts and windows stay within the p_gt allowance in {n_book_modest} of {n} cases. The x_r "
        "bookkeeping (the simultaneous model's running maximum of the approach speed) is eq 12's initial speed "
        "whenever an approach starts impulsively, as every series approach does: it differs only where an "
        "approach starts smoothly because the other film acts at the same time, so it is counted as simultaneity. "
        f"Treating both films at once (continuous gaps -> simultaneous): sequences (St {rows[0]['st_range'][0]:g}-"
        f"{rows[0]['st_range'][1]:g}) unchanged in {n_same_seq} of {n} cases, outcome windows within the p_gt = "
        f"4-7e8 Pa uncertainty in {n_windows} of {n}, both St_c within it in {n_modest} of {n}; the verdict is "
        "decided on this part. Series -> simultaneous directly (bookkeeping and simultaneity together, the "
        f"comparison as the paper states it): St_c and windows within the allowance in {n_direct} of {n}. The paper's own "
        "three-body treatment is unpublished ('in-house, preliminary'); this verdict is for the simultaneous model of "
        "cradle.solvers.simultaneous (both films act at once, the current model's rebound criteria per film)."
    )
    return Claim(12, statement, verdict, numbers, source, expl)


def row_to_json(row: dict) -> dict:
    """A :func:`compare_with_series` row as plain JSON (NaN as null, tuples as lists)."""

    def plain(v):
        if isinstance(v, float):
            return None if not math.isfinite(v) else v
        if isinstance(v, (tuple, list)):
            return [plain(x) for x in v]
        if isinstance(v, np.generic):
            return plain(v.item())
        return v

    return {k: plain(v) for k, v in row.items()}


_MODELS = ("series", "continuous", "simultaneous")
_SEQ_KEYS = ("experimental", "paper_predicted", *(f"{m}_{w}" for m in _MODELS for w in ("full", "in_range")))


def row_from_json(d: dict) -> dict:
    """Inverse of :func:`row_to_json`."""
    row = dict(d)
    for k in _SEQ_KEYS:
        row[k] = tuple(row[k])
    for m in _MODELS:
        for pair in ("12", "23"):
            k = f"{m}_st_c{pair}"
            row[k] = math.nan if row[k] is None else float(row[k])
        row[f"{m}_transitions"] = [(float(s), str(n)) for s, n in row[f"{m}_transitions"]]
    for k in (
        "series_st_c12_p_gt_range",
        "series_st_c23_p_gt_range",
        "continuous_st_c12_p_gt_range",
        "continuous_st_c23_p_gt_range",
    ):
        row[k] = tuple(math.nan if v is None else float(v) for v in row[k])
    for k in ("series_transitions_p_gt_range", "continuous_transitions_p_gt_range"):
        if k in row:
            row[k] = [[(float(s), str(n)) for s, n in tr] for tr in row[k]]
    row["st_range"] = tuple(row["st_range"])
    return row


def claim_markdown(claim, details: str = "") -> str:
    """One reproduction-report entry (a :class:`cradle.report.claims.Claim`) as Markdown;
    ``details`` (Markdown, headings below level 2) follows the numbers."""
    lines = [
        f"## Claim {claim.number}: {claim.statement}",
        "",
        f"**Verdict: {claim.verdict}.** {claim.explanation}",
        "",
    ]
    lines += [f"- {x}" for x in claim.numbers]
    if details:
        lines += ["", details.rstrip()]
    lines += ["", f"Source: {claim.figure}", ""]
    return "\n".join(lines)

"""The reproduction report: the paper's eleven checkable claims (physics-notes section 7), decided
from this project's own results.

Each ``claim_N`` function is pure: it takes the deciding numbers (outcome
sequences, critical Stokes numbers, ratios) and returns a :class:`Claim` with a
computed verdict, so a test can feed it results in which the claim is false
and see the verdict change. The ``*_inputs`` helpers extract those numbers
from the workflow's datasets and tables; :func:`x0_23_bound_sequences` and
:func:`dimensionless_groups` compute the two claims that need their own model
runs (section 2.2's x_0,2-3 bounds; section 3.1's Re and Ca).
:func:`render` writes the Markdown report.

Verdicts: ``holds``, ``partly``, ``does not hold``, or ``not yet decidable``
(a needed result does not exist yet, e.g. the KD 2006 curves; never a guess).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import xarray as xr

from cradle.analysis.boundaries import case_sequence, sequences_from_boundaries
from cradle.analysis.transitions import pair_agglomerated, sequence_over
from cradle.analysis.windows import outcome_windows
from cradle.physics.constants import P_GT_DEFAULT, P_GT_RANGE, ROUGHNESS_APPROACH, X0_23_MEASUREMENT_ERROR
from cradle.physics.lubrication import glass_transition_gap
from cradle.physics.models import build_pairs, criteria_for, get_model
from cradle.physics.parameters import OUTCOME_NAMES, ThreeBodyCase
from cradle.report.tables import markdown_table
from cradle.solvers.base import CRITERION_NAMES
from cradle.solvers.registry import solve_pair

HOLDS, PARTLY, NOT, UNDECIDED = "holds", "partly", "does not hold", "not yet decidable"
#: A claim about a regime that the model does not produce where the claim places it.
PREMISE_ABSENT = "undecided (premise absent)"

Seq = tuple[str, ...]


@dataclass
class Claim:
    number: int
    statement: str
    verdict: str
    numbers: list[str] = field(default_factory=list)
    figure: str = ""
    explanation: str = ""


def _seq(s) -> Seq:
    if isinstance(s, str):
        return tuple(x.strip() for x in s.split(",") if x.strip())
    return tuple(s)


def _fmt(s) -> str:
    return ", ".join(_seq(s)) if len(_seq(s)) else "(none)"


def _count_verdict(n_true: int, n_total: int) -> str:
    if n_total == 0:
        return UNDECIDED
    return HOLDS if n_true == n_total else (PARTLY if n_true else NOT)


# --------------------------------------------------------------------------- the claims


def claim_1(rows: Sequence[Mapping[str, str]]) -> Claim:
    """Table 2 predicted sequences, all eight cases, p_gt = 5.5e8 Pa."""
    numbers, ok = [], 0
    for r in rows:
        match = _seq(r["predicted_full"]) == _seq(r["paper_predicted"])
        ok += match
        numbers.append(
            f"{r['case']}: model {_fmt(r['predicted_full'])} / paper {_fmt(r['paper_predicted'])}"
            f" / experiment {_fmt(r['experimental'])}; St_c,1-2 = {float(r['st_c12']):.4g},"
            f" St_c,2-3 = {float(r['st_c23']):.4g} ({'match' if match else 'differs'})"
        )
    verdict = _count_verdict(ok, len(rows))
    expl = f"{ok} of {len(rows)} cases reproduce the paper's predicted sequence over the Table 2 study grid."
    wrong = [r for r in rows if _seq(r["predicted_full"]) != _seq(r["paper_predicted"])]
    if wrong:
        nc_not_rnc = [
            r["case"] for r in wrong if "RNC" in _seq(r["paper_predicted"]) and "RNC" not in _seq(r["predicted_full"])
        ]
        if nc_not_rnc:
            expl += (
                f" In {', '.join(nc_not_rnc)} the literal model has St_c,2-3 < St_c,1-2, so pair 2-3"
                " separates first and the window between them is NC instead of RNC: the paper's"
                " FA, NC, RNC, FS needs an RNC window above NC that the model does not produce."
            )
    return Claim(
        1,
        "Table 2: predicted outcome sequences of all eight cases at p_gt = 5.5e8 Pa",
        verdict,
        numbers,
        "results/table2.md",
        expl,
    )


def claim_2(no_bridge: Seq, bridge: Seq, map_rows: Mapping[str, Seq] | None = None, case: str = "hmu_cs_tk") -> Claim:
    """Figures 5-6: without the bridge FA then NC only; with it FA, RNC, FS."""
    a = _seq(no_bridge) == ("FA", "NC")
    b = _seq(bridge) == ("FA", "RNC", "FS")
    numbers = [
        f"{case}, x_f,2-3 = x_0,2-3 (no bridge): {_fmt(no_bridge)} (paper: FA, NC)",
        f"{case}, x_f,2-3 = x_excess,2-3 (current): {_fmt(bridge)} (paper: FA, RNC, FS)",
    ]
    for k, v in (map_rows or {}).items():
        numbers.append(f"Figure 6 row {k}: {_fmt(v)}")
    return Claim(
        2,
        "Figures 5-6: without the bridge only FA then NC; with it FA, RNC, FS (hµ_cs_tk)",
        _count_verdict(a + b, 2),
        numbers,
        "fig05, fig06",
        "Both sequences are traced along St (bisection) over the plotted St range.",
    )


def claim_3(
    drg_12000: Seq, drg_5120: Seq, cases: tuple[str, str], alternatives: Mapping[str, Seq] | None = None
) -> Claim:
    """Figure 8: modified DRG gives FA, NC at 12000 cP and FA, RNC, NC at 5120 cP."""
    a = _seq(drg_12000) == ("FA", "NC")
    b = _seq(drg_5120) == ("FA", "RNC", "NC")
    numbers = [
        f"(a) {cases[0]}, modified DRG: {_fmt(drg_12000)} (paper: FA, NC)",
        f"(b) {cases[1]}, modified DRG: {_fmt(drg_5120)} (paper: FA, RNC, NC)",
    ]
    for k, v in (alternatives or {}).items():
        numbers.append(f"other reading of the caption, {k}, modified DRG: {_fmt(v)}")
    return Claim(
        3,
        "Figure 8: modified DRG gives FA, NC at 12000 cP and FA, RNC, NC at 5120 cP",
        _count_verdict(a + b, 2),
        numbers,
        "fig08",
        "Sequences over the plotted St range of Figure 8, traced by bisection.",
    )


def claim_4(
    p_gt_values: Sequence[float],
    sequences: Sequence[Seq],
    reported=P_GT_RANGE,
    p_test: float = 3e8,
    case: str = "lmu_cs_tn",
) -> Claim:
    """Figure 9: p_gt = 3e8 Pa gives FA, RNC, FS; the reported 4-7e8 Pa range lies near a transition."""
    p = np.asarray(p_gt_values, dtype=float)
    order = np.argsort(p)
    p = p[order]
    seqs = [_seq(sequences[i]) for i in order]
    k = int(np.argmin(np.abs(p - p_test)))
    at_test = seqs[k]
    a = at_test == ("FA", "RNC", "FS") and math.isclose(p[k], p_test, rel_tol=1e-9)
    changes = [math.sqrt(p[i] * p[i + 1]) for i in range(len(p) - 1) if seqs[i] != seqs[i + 1]]
    lo, hi = reported
    width = hi - lo
    dist = [0.0 if lo <= c <= hi else min(abs(c - lo), abs(c - hi)) for c in changes]
    nearest = changes[int(np.argmin(dist))] if changes else math.nan
    b = bool(changes) and min(dist) <= width
    in_range = sorted({seqs[i] for i in range(len(p)) if lo <= p[i] <= hi})
    numbers = [
        f"{case}, p_gt = {p[k]:.3g} Pa: {_fmt(at_test)} (paper: FA, RNC, FS)",
        f"sequences for p_gt in [{lo:.1e}, {hi:.1e}] Pa: " + "; ".join(_fmt(s) for s in in_range),
        "p_gt at which the sequence changes (row midpoints): "
        + (", ".join(f"{c:.3g}" for c in changes) if changes else "none")
        + " Pa",
        f"nearest change to the reported range: {nearest:.3g} Pa, "
        f"{(min(dist) if dist else math.nan):.3g} Pa outside it (criterion: within one range width, {width:.1e} Pa)",
    ]
    expl = ""
    if not a:
        fa_rnc_fs = [p[i] for i in range(len(p)) if seqs[i] == ("FA", "RNC", "FS")]
        if fa_rnc_fs:
            expl = (
                f"The model gives FA, RNC, FS only for p_gt up to {max(x for x in fa_rnc_fs if x < lo):.3g} Pa"
                if any(x < lo for x in fa_rnc_fs)
                else ""
            )
            expl = (expl + " (rows of the traced map); at 3e8 Pa it already gives " + _fmt(at_test) + ".").strip()
    return Claim(
        4,
        "Figure 9: for lµ_cs_tn, p_gt = 3e8 Pa gives FA, RNC, FS, and the reported 4-7e8 Pa range "
        "lies near a transition",
        _count_verdict(a + b, 2),
        numbers,
        "fig09",
        expl,
    )


def claim_5(counts: Mapping[str, Mapping[str, Mapping[str, Mapping[str, int]]]]) -> Claim:
    """x_gt is reached before x_r and x_b throughout the experimental parameter space.

    ``counts[case][pair]["first"][criterion]``: lanes in the experimental velocity range whose
    first rebound had that criterion (``none``: agglomerated on approach, no rebound);
    ``counts[case][pair]["separated"][criterion]``: of those, the lanes in which the pair
    went on to separate, i.e. the rebounds that decided the outcome.

    The verdict reads the paper literally ("for the parameter space examined here, x_gt is always
    encountered before x_r or x_b"): a case holds where no in-range lane of either pair meets x_r
    or x_b first. A lane without any rebound meets neither and does not count against it. Beside
    it, as a secondary line, the narrower count on the rebounds that decide an outcome (the pair
    then separates).
    """
    numbers, decided, ok, literal = [], 0, 0, 0
    for case, per_pair in counts.items():
        first_other = sum(per_pair[p]["first"].get(k, 0) for p in per_pair for k in ("r", "b"))
        sep_total = sum(sum(per_pair[p]["separated"].values()) for p in per_pair)
        sep_other = sum(per_pair[p]["separated"].get(k, 0) for p in per_pair for k in ("r", "b"))
        literal += first_other == 0
        if sep_total:
            decided += 1
            ok += sep_other == 0
        head = "x_gt first in every lane" if first_other == 0 else f"x_r or x_b first in {first_other} lanes"
        numbers.append(
            f"{case}: {head}; "
            + "; ".join(
                f"pair {p[0]}-{p[1]}: first criterion "
                + (", ".join(f"{k} {v}" for k, v in per_pair[p]["first"].items() if v) or "none")
                + "; deciding (pair separates) "
                + (", ".join(f"{k} {v}" for k, v in per_pair[p]["separated"].items() if v) or "none")
                for p in per_pair
            )
        )
    return Claim(
        5,
        "x_gt is reached before x_r and x_b throughout the experimental parameter space",
        _count_verdict(literal, len(counts)),
        numbers,
        "results/table2.nc (first_criterion_12/_23, outcome)",
        f"Read as the paper states it (the first criterion met in every lane inside the experimental "
        f"ranges): x_gt comes first in every lane in {literal} of {len(counts)} cases. Secondary, on the "
        f"narrower premise of the rebounds that decide an outcome (the pair then separates): x_gt decides "
        f"every such rebound in {ok} of the {decided} cases that have one; {len(counts) - decided} cases "
        "have none (every pair agglomerates in range).",
    )


def claim_6(comparisons: Sequence[tuple[str, str, str, float, float, float, float]]) -> Claim:
    """Figures 10-12: St_c,1-2 and St_c,2-3 fall with higher viscosity, higher e_d, thinner films.

    ``comparisons``: (effect, case expected lower, case expected higher, st_c12 of each, st_c23 of each).
    """
    ok, total, numbers = 0, 0, []
    for effect, low, high, c12_low, c12_high, c23_low, c23_high in comparisons:
        for pair, a, b in (("1-2", c12_low, c12_high), ("2-3", c23_low, c23_high)):
            good = a < b
            ok += good
            total += 1
            numbers.append(f"{effect}: St_c,{pair} {low} = {a:.4g} {'<' if good else '>='} {high} = {b:.4g}")
    return Claim(
        6,
        "Figures 10-12: St_c,1-2 and St_c,2-3 fall with higher viscosity, higher e_d and thinner films",
        _count_verdict(ok, total),
        numbers,
        "fig10, fig11, fig12",
        f"{ok} of {total} comparisons as claimed.",
    )


def claim_7(
    st_c_current: Mapping[str, float],
    st_c_drg: Mapping[str, float],
    ew_high: Mapping[str, tuple[float, float, float]] | None,
) -> Claim:
    """Figure 7: current St_c < modified DRG St_c; current e_w > KD e_w at high St.

    ``ew_high[case] = (St, e_w current, e_w KD)`` at the highest St of the figure, or
    None while model kd2006 has no results.
    """
    a_ok = sum(st_c_current[c] < st_c_drg[c] for c in st_c_current)
    numbers = [f"{c}: St_c current = {st_c_current[c]:.4g}, modified DRG = {st_c_drg[c]:.4g}" for c in st_c_current]
    a = a_ok == len(st_c_current)
    if ew_high is None:
        return Claim(
            7,
            "Figure 7: the current model has a lower St_c than modified DRG and a larger e_w than KD 2006 at high St",
            UNDECIDED,
            numbers,
            "fig07",
            f"Part 1 {'holds' if a else 'does not hold'} ({a_ok} of {len(st_c_current)} cases); part 2 "
            "needs the kd2006 (formal EHD) results, which do not exist yet.",
        )
    b_ok = 0
    for c, (st, e_cur, e_kd) in ew_high.items():
        b_ok += e_cur > e_kd
        numbers.append(f"{c} at St = {st:.3g}: e_w current = {e_cur:.4g}, KD 2006 = {e_kd:.4g}")
    b = b_ok == len(ew_high)
    return Claim(
        7,
        "Figure 7: the current model has a lower St_c than modified DRG and a larger e_w than KD 2006 at high St",
        _count_verdict(a + b, 2),
        numbers,
        "fig07",
        f"St_c: {a_ok} of {len(st_c_current)} cases; e_w at high St: {b_ok} of {len(ew_high)} cases.",
    )


def claim_8(ratios: Mapping[str, float]) -> Claim:
    """x_excess,2-3 is one to two orders of magnitude above x_0,2-3.

    Read as: the ratio's order of magnitude, round(log10(ratio)), is 1 or 2,
    i.e. 10^0.5 <= ratio < 10^2.5; the strict 10 <= ratio <= 100 is reported too.
    """
    ok = sum(1 <= round(math.log10(r)) <= 2 for r in ratios.values())
    strict = sum(10 <= r <= 100 for r in ratios.values())
    numbers = [f"{c}: x_excess/x_0 = {r:.1f} (log10 = {math.log10(r):.2f})" for c, r in ratios.items()]
    return Claim(
        8,
        "x_excess,2-3 is one to two orders of magnitude above x_0,2-3",
        _count_verdict(ok, len(ratios)),
        numbers,
        "Table 2 data (config/cases.yaml)",
        f"Order of magnitude (nearest power of ten) 1 or 2 in {ok} of {len(ratios)} cases; strictly "
        f"between 10 and 100 in {strict} of {len(ratios)} (the others lie just above 100).",
    )


#: Reading of claim 9 with the paper's own definitions (section 3.1): x = x_0,1-2, the particle
#: radius, the striker's initial speed (the initial relative speed of pair 1-2).
PAPER_READING = "paper"


def _quoted_interval(value: float) -> tuple[float, float]:
    """The interval a number quoted to its significant digits stands for: 0.06 -> [0.055, 0.065),
    3400 -> [3350, 3450) (half a unit of the last quoted digit either side)."""
    digits = f"{value:g}".lstrip("0.").rstrip("0") or "0"
    exponent = math.floor(math.log10(abs(value))) - (len(digits.replace(".", "")) - 1)
    half = 0.5 * 10.0**exponent
    return value - half, value + half


def claim_9(
    groups: Mapping[str, Mapping[str, float]],
    re_limit: float = 0.06,
    ca_limit: float = 3400.0,
    primary: str = PAPER_READING,
) -> Claim:
    """Re < 0.06 and Ca > 3400 over the experimental parameters (section 3.1).

    ``groups[reading] = {'re_max': .., 'ca_min': .., 're_case': .., 'ca_case': ..}``. The verdict
    uses ``primary``: by default the paper's own definitions (:data:`PAPER_READING`), under which
    the paper's two numbers are its extremes over the experimental parameters, quoted to their
    digits: the claim holds for Re where max Re lies below the upper end of what 0.06 stands for
    (< 0.065), for Ca where min Ca reaches the lower end of what 3400 stands for (>= 3350). The
    other readings are shown beside it.
    """
    re_hi = _quoted_interval(re_limit)[1]
    ca_lo = _quoted_interval(ca_limit)[0]
    g = groups[primary]
    a = g["re_max"] < re_hi
    b = g["ca_min"] >= ca_lo
    numbers = []
    for reading, v in groups.items():
        tag = (
            "the paper's definitions (x = x_0,1-2, the particle radius, the initial speed)"
            if reading == PAPER_READING
            else f"variant: x = {reading}, the reduced radius"
        )
        numbers.append(
            f"{tag}: max Re = {v['re_max']:.3g} ({v['re_case']}; paper {re_limit:g}), "
            f"min Ca = {v['ca_min']:.4g} ({v['ca_case']}; paper {ca_limit:g})"
        )
    return Claim(
        9,
        "Re < 0.06 and Ca > 3400 over the experimental parameters (section 3.1)",
        _count_verdict(a + b, 2),
        numbers,
        "computed from config data and the closed form",
        "Decided with the paper's own definitions (section 3.1): Re = rho v x / mu and Ca = 3 mu a v / "
        "(sigma x) with x = x_0,1-2, a the particle radius and v the striker's initial speed (the initial "
        "relative speed of pair 1-2, on which the paper bases Ca), over every case's experimental speed "
        "range; sigma = 0.0215 N/m from config/oils.yaml (the paper's '2.4 N/m^2' is erratum 3). The "
        "paper's 0.06 and 3400 are its extremes quoted to one and two digits, so the claim holds where "
        f"max Re < {re_hi:g} and min Ca >= {ca_lo:g}. Variants beside it: x = x_min (the gap at which "
        "the pair's first approach ended) and x = x_0 of each pair, both with the reduced radius and both "
        "pairs (the 2-3 pair at its speed after the 1-2 collision); with the reduced radius Ca is half "
        "the paper's, which is a change of convention, not a failure of the regime (Re << 1, Ca >> 1).",
    )


def claim_10(
    rnc_ew12: Mapping[str, Sequence[float]],
    threshold: float = 0.1,
    reference: Mapping[str, Sequence[float]] | None = None,
    elsewhere: Sequence = (),
) -> Claim:
    """Within RNC at 5120 cP, e_w,1-2 is small (max e_w,1-2 in RNC lanes <= ``threshold``).

    ``rnc_ew12``: e_w,1-2 of the RNC lanes of each 5120 cP case at the study's inputs.
    ``elsewhere``: :class:`cradle.analysis.windows.Window` objects, RNC windows of the 5120 cP
    cases found at other inputs (p_gt, x_0,2-3); where the study's inputs give no RNC window
    the claim's premise is absent there and the statement is tested at these instead.
    """
    numbers = []
    present = {c: np.asarray(v, float) for c, v in rnc_ew12.items() if len(v)}
    for c, v in rnc_ew12.items():
        numbers.append(
            f"{c}: {len(v)} RNC grid points" + (f", e_w,1-2 from {min(v):.3g} to {max(v):.3g}" if len(v) else "")
        )
    for c, v in (reference or {}).items():
        if len(v):
            numbers.append(f"12000 cP reference {c}: e_w,1-2 in RNC up to {max(v):.3g}")
    statement = "Within RNC at 5120 cP, e_w,1-2 is small"
    if present:
        ok = sum(float(v.max()) <= threshold for v in present.values())
        return Claim(
            10,
            statement,
            _count_verdict(ok, len(present)),
            numbers,
            "fig08, results/table2.nc",
            f"'Small' read as max e_w,1-2 <= {threshold} within the RNC grid points; {ok} of {len(present)} "
            "5120 cP cases with an RNC window satisfy it.",
        )
    windows = [w for w in elsewhere if w.n_points]
    numbers += ["elsewhere: " + w.text() for w in windows]
    if not windows:
        return Claim(
            10,
            statement,
            PREMISE_ABSENT,
            numbers,
            "fig08, results/table2.nc",
            "The model predicts no RNC window at 5120 cP at the study's inputs (see claim 1), nor at any "
            "of the other inputs scanned, so there is no RNC region in which e_w,1-2 could be small.",
        )
    small = [w for w in windows if w.e_w12_max <= threshold]
    cases = sorted({w.case for w in windows})
    verdict = HOLDS if len(small) == len(windows) else (PARTLY if small else NOT)
    return Claim(
        10,
        statement,
        f"{PREMISE_ABSENT} at the study's inputs; tested elsewhere: {verdict}",
        numbers,
        "results/table2.nc; the RNC windows scanned over p_gt and x_0,2-3 (cradle.analysis.windows)",
        f"At the study's inputs the model gives no RNC window at 5120 cP, so the premise is absent there. "
        f"RNC windows exist elsewhere in the parameter space for {', '.join(cases)} ({len(windows)} windows "
        f"over the p_gt and x_0,2-3 values scanned); 'small' read as max e_w,1-2 <= {threshold}: "
        f"{len(small)} of {len(windows)} windows satisfy it.",
    )


def claim_11(sequences: Mapping[str, Mapping[str, Seq]], notes: Sequence[str] = ()) -> Claim:
    """Outcomes robust when x_0,2-3 is set to x_b or raised by 10 um (section 2.2).

    ``sequences[case] = {'nominal': seq, 'x_b': seq, '+10um': seq}`` (any variant names;
    'nominal' is the reference).
    """
    ok, numbers = 0, []
    for case, v in sequences.items():
        ref = _seq(v["nominal"])
        same = all(_seq(s) == ref for s in v.values())
        ok += same
        numbers.append(
            f"{case}: " + "; ".join(f"{k}: {_fmt(s)}" for k, s in v.items()) + ("" if same else "  <- changes")
        )
    numbers += list(notes)
    return Claim(
        11,
        "Outcomes do not change qualitatively when x_0,2-3 is set to x_b or raised by 10 µm (section 2.2)",
        _count_verdict(ok, len(sequences)),
        numbers,
        "computed (series model with modified x_0,2-3)",
        f"{ok} of {len(sequences)} cases keep their outcome sequence at both bounds (x_excess,2-3 held at its "
        f"Table 2 value; lower bound x_0,2-3 = (1 + {ROUGHNESS_APPROACH:g}) x_b, since the film must exceed "
        "the roughness).",
    )


# --------------------------------------------------------------------------- inputs from results


def read_table2_csv(path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def criterion_counts(ds: xr.Dataset, model: str = "current", p_gt: float | None = None) -> dict:
    """First rebound criterion of each pair over the grid points inside each case's experimental
    range (``first``), and the same counted only over lanes in which the pair separates
    (``separated``: the rebounds that decided the outcome)."""
    out = {}
    sel = {"model": model}
    if "p_gt" in ds.dims:
        sel["p_gt"] = ds["p_gt"].values[0] if p_gt is None else p_gt
    v = ds["velocity"].values
    for case in ds["case"].values:
        lo, hi = float(ds["experimental_v_min"].sel(case=case)), float(ds["experimental_v_max"].sel(case=case))
        inside = (v >= lo) & (v <= hi)
        outcome = ds["outcome"].sel(sel).sel(case=case).values[inside]
        per = {}
        for pair in ("12", "23"):
            codes = ds[f"first_criterion_{pair}"].sel(sel).sel(case=case).values[inside]
            separated = ~pair_agglomerated(outcome, pair)
            per[pair] = {
                "first": {name: int(np.sum(codes == k)) for k, name in enumerate(CRITERION_NAMES)},
                "separated": {name: int(np.sum((codes == k) & separated)) for k, name in enumerate(CRITERION_NAMES)},
            }
        out[str(case)] = per
    return out


def rnc_ew12(ds: xr.Dataset, cases: Sequence[str], model: str = "current") -> dict[str, list[float]]:
    """e_w,1-2 at the grid points whose outcome is RNC, per case."""
    out = {}
    sel = {"model": model}
    if "p_gt" in ds.dims:
        sel["p_gt"] = ds["p_gt"].values[0]
    for c in cases:
        lane = ds.sel(sel).sel(case=c)
        mask = lane["outcome"].values == OUTCOME_NAMES.index("RNC")
        out[c] = lane["e_w12"].values[mask].tolist()
    return out


def critical_sequence(critical: xr.Dataset, case: str, model: str, st_lo: float, st_hi: float) -> Seq:
    row = critical.sel(case=case, model=model)
    n = int(row["n_transitions"])
    tr = list(zip(row["transition_stokes"].values[:n].tolist(), row["transition_after"].values[:n].tolist()))
    return sequence_over(int(row["outcome_first"]), tr, st_lo, st_hi)


def x0_23_bound_sequences(
    cases: Sequence[ThreeBodyCase],
    st_ranges: Mapping[str, tuple[float, float]],
    model: str = "current",
    p_gt: float = P_GT_DEFAULT,
    error: float = X0_23_MEASUREMENT_ERROR,
) -> dict[str, dict[str, Seq]]:
    """Outcome sequences at the nominal x_0,2-3, at its lower bound x_b and at x_0,2-3 + ``error``."""
    out = {}
    for case in cases:
        x_b = case.material.roughness
        variants = {
            "nominal": case,
            "x_b": replace(case, x0_23=x_b * (1.0 + ROUGHNESS_APPROACH)),  # the film must exceed the roughness
            f"+{error * 1e6:g}um": replace(
                case, x0_23=case.x0_23 + error, x_excess_23=max(case.x_excess_23, case.x0_23 + error)
            ),
        }
        out[case.name] = {
            k: case_sequence(c, model, p_gt, st_range=st_ranges[case.name])[0] for k, c in variants.items()
        }
    return out


def dimensionless_groups(cases: Sequence[ThreeBodyCase], n_speeds: int = 40, p_gt: float = P_GT_DEFAULT) -> dict:
    """Max Re and min Ca over the experimental parameters (section 3.1), in three readings: the
    paper's (:data:`PAPER_READING`: pair 1-2, x = x_0,1-2, the particle radius, the striker's speed),
    and x = x_min and x = x_0 of both pairs with the reduced radius.

    For the last two, for each case, over ``n_speeds`` striker speeds in its experimental range, the
    first 1-2 collision (relative speed v0) and the first 2-3 collision (relative
    speed v2 after the 1-2 collision) under the current model; x_min is the gap
    at which that collision's approach ended (rebound or agglomeration gap).
    """
    model = get_model("current")
    readings = (PAPER_READING, "x_min", "x_0")
    best = {r: {"re_max": -math.inf, "ca_min": math.inf, "re_case": "", "ca_case": ""} for r in readings}
    for case in cases:
        lo, hi = case.velocity_range
        v0 = np.linspace(lo, hi, n_speeds)
        # the paper's definitions: x = x_0,1-2, the particle radius, the initial relative speed v0
        mu, sigma = case.oil.viscosity, case.oil.surface_tension
        _extremes(
            best[PAPER_READING],
            case.name,
            case.oil.density * v0 * case.x0_12 / mu,
            3 * mu * case.material.radius * v0 / (sigma * case.x0_12),
        )
        p12, p23 = build_pairs(case, model)
        m1, m2, _ = case.particle_masses
        r12 = solve_pair(p12, criteria_for(p12, model, p_gt), v0, final_gap=True)
        v2 = m1 * v0 / (m1 + m2) + r12.separating_speed * m1 / (m1 + m2)
        r23 = solve_pair(p23, criteria_for(p23, model, p_gt), v2, final_gap=True)
        for pair, res, v in ((p12, r12, v0), (p23, r23, v2)):
            x_min = np.where(np.isfinite(res.rebound_gap), res.rebound_gap, res.final_gap)
            rho, mu, sigma, a = case.oil.density, case.oil.viscosity, case.oil.surface_tension, pair.reduced_radius
            for reading, x in (("x_min", x_min), ("x_0", np.full_like(v, pair.film.x0))):
                _extremes(best[reading], case.name, rho * np.abs(v) * x / mu, 3 * mu * a * v / (sigma * x))
    return best


def _extremes(b: dict, case: str, re, ca) -> None:
    if np.nanmax(re) > b["re_max"]:
        b["re_max"], b["re_case"] = float(np.nanmax(re)), case
    if np.nanmin(ca) < b["ca_min"]:
        b["ca_min"], b["ca_case"] = float(np.nanmin(ca)), case


# --------------------------------------------------------------------------- report


def render(claims: Sequence[Claim], header: str = "") -> str:
    lines = ["# Reproduction report: Donahue et al. (2010), the eleven checkable claims", ""]
    if header:
        lines += [header, ""]
    lines += [
        markdown_table(
            [[c.number, c.statement, f"**{c.verdict}**", c.figure] for c in claims],
            ("#", "claim", "verdict", "figure / source"),
        ),
        "",
    ]
    for c in claims:
        lines += [f"## Claim {c.number}: {c.statement}", "", f"**Verdict: {c.verdict}.** {c.explanation}".rstrip(), ""]
        lines += [f"- {n}" for n in c.numbers]
        lines.append("")
    return "\n".join(lines)


# --------------------------------------------------------------------------- all claims from results

#: Figures 10-12: (effect, case expected to have the lower St_c, case expected higher).
#: p_gt values (Pa) scanned for an outcome window the study's inputs do not give.
P_GT_SCAN = tuple(float(p) for p in np.geomspace(1e8, 1e9, 11))

EFFECT_PAIRS = (
    ("viscosity (fig10a)", "hmu_cs_tk", "lmu_cs_tk"),
    ("viscosity (fig10b)", "hmu_ss_tn", "lmu_ss_tn"),
    ("e_d (fig11a)", "hmu_cs_tk", "hmu_ss_tk"),
    ("e_d (fig11b)", "lmu_cs_tn", "lmu_ss_tn"),
    ("thickness (fig12a)", "hmu_cs_tn", "hmu_cs_tk"),
    ("thickness (fig12b)", "lmu_ss_tn", "lmu_ss_tk"),
)


def _st_range(ds: xr.Dataset, case: str, st_max: float | None = None) -> tuple[float, float]:
    st = ds["stokes"].sel(case=case).values
    hi = float(st.max())
    return float(st.min()), (min(hi, st_max) if st_max else hi)


def all_claims(
    table2_rows: Sequence[Mapping[str, str]],
    table2: xr.Dataset,
    threebody: xr.Dataset,
    twobody: Sequence[xr.Dataset],
    critical: xr.Dataset,
    critical_two_body: xr.Dataset,
    fig06: xr.Dataset,
    fig09: xr.Dataset,
    library,
    fig08_cases: Sequence[str] = ("hmu_cs_tk", "lmu_cs_tn"),
    st_max: float | None = None,
    claim_11_decided: Claim | None = None,
) -> list[Claim]:
    """The eleven claims, decided from the workflow's results.

    ``claim_11_decided``: claim 11 decided elsewhere (from the uncertainty study,
    :func:`cradle.report.uncertainty.claim_11_from_uncertainty`); without it claim 11
    is computed here from the series model at the x_0,2-3 bounds (:func:`x0_23_bound_sequences`).
    """

    claims = [claim_1(table2_rows)]

    case = "hmu_cs_tk"
    lo, hi = _st_range(threebody, case, st_max)
    rows6 = {}
    seqs6 = sequences_from_boundaries(fig06)
    for label, x in (("x_0,2-3", fig06.attrs["x0_23_m"]), ("x_excess,2-3", fig06.attrs["x_excess_23_m"])):
        k = int(np.argmin(np.abs(fig06["x_f23"].values - x)))
        rows6[
            f"x_f,2-3 = {fig06['x_f23'].values[k] * 1e6:.4g} um ({label}), St {fig06.attrs['st_min']:g}-"
            f"{fig06.attrs['st_max']:g}"
        ] = seqs6[k]
    claims.append(
        claim_2(
            critical_sequence(critical, case, "no-bridge", lo, hi),
            critical_sequence(critical, case, "current", lo, hi),
            rows6,
            case,
        )
    )

    a, b = fig08_cases
    alt = {}
    for c in ("hmu_ss_tk", "lmu_ss_tn", "lmu_cs_tn", "hmu_cs_tk"):
        if c not in fig08_cases and c in list(critical["case"].values) and "drg2002" in list(critical["model"].values):
            alt[c] = critical_sequence(critical, c, "drg2002", *_st_range(threebody, c, st_max))
    claims.append(
        claim_3(
            critical_sequence(critical, a, "drg2002", *_st_range(threebody, a, st_max)),
            critical_sequence(critical, b, "drg2002", *_st_range(threebody, b, st_max)),
            (a, b),
            alt,
        )
    )

    claims.append(claim_4(fig09["p_gt"].values, sequences_from_boundaries(fig09), case=fig09.attrs["case"]))

    claims.append(claim_5(criterion_counts(table2)))

    comps = []
    for effect, low, high in EFFECT_PAIRS:
        g = lambda c, v: float(critical[v].sel(case=c, model="current"))  # noqa: E731
        comps.append((effect, low, high, g(low, "st_c12"), g(high, "st_c12"), g(low, "st_c23"), g(high, "st_c23")))
    claims.append(claim_6(comps))

    two_cases = list(critical_two_body["case"].values)
    st_c_cur = {c: float(critical_two_body["st_c"].sel(case=c, model="current")) for c in two_cases}
    st_c_drg = {c: float(critical_two_body["st_c"].sel(case=c, model="drg2002")) for c in two_cases}
    kd = [d for d in twobody if "kd2006" in list(d["model"].values)]
    ew_high = None
    if kd:
        cur = [d for d in twobody if "current" in list(d["model"].values)][0]
        ew_high = {}
        for c in two_cases:
            dk = [d for d in kd if c in list(d["case"].values)]
            if not dk:
                ew_high = None
                break
            dk = dk[0]
            st_k = dk["stokes"].sel(case=c).values
            e_k = dk["e_w"].sel(case=c, model="kd2006").isel(p_gt=0).values
            st_c = cur["stokes"].sel(case=c).values
            e_c = cur["e_w"].sel(case=c, model="current").isel(p_gt=0).values
            j = int(np.argmax(st_k))
            ew_high[c] = (float(st_k[j]), float(np.interp(st_k[j], st_c, e_c)), float(e_k[j]))
    claims.append(claim_7(st_c_cur, st_c_drg, ew_high))

    three = [library.case(str(c)) for c in table2["case"].values]
    claims.append(claim_8({c.name: c.x_excess_23 / c.x0_23 for c in three}))
    claims.append(claim_9(dimensionless_groups(three)))

    low_visc = [c.name for c in three if c.viscosity_cP < 6000]
    high_visc = [c.name for c in three if c.viscosity_cP >= 6000]
    present = rnc_ew12(table2, low_visc)
    elsewhere = []
    if not any(len(v) for v in present.values()):  # premise absent here: look for RNC at other inputs
        for c in three:
            if c.name in low_visc:
                elsewhere += outcome_windows(
                    c, "RNC", P_GT_SCAN, (c.x0_23, c.material.roughness * (1 + ROUGHNESS_APPROACH))
                )
    claims.append(claim_10(present, reference=rnc_ew12(table2, high_visc), elsewhere=elsewhere))

    if claim_11_decided is not None:
        claims.append(claim_11_decided)
        return claims
    ranges = {c.name: _st_range(table2, c.name) for c in three}
    notes = []
    for c in three:
        st_c23 = float(critical["st_c23"].sel(case=c.name, model="current"))
        p12, p23 = build_pairs(c, get_model("current"))
        v23 = 0.5 * st_c23 * p12.stokes_velocity  # 1-2 agglomerated: pair 2-3 approaches at v0/2
        x_gt = float(glass_transition_gap(v23, p23.viscosity, p23.reduced_radius, p23.film.x_max, P_GT_DEFAULT))
        notes.append(
            f"{c.name}: x_gt of pair 2-3 at its approach speed at St_c,2-3 ({v23:.3g} m/s) = "
            f"{x_gt * 1e6:.3g} um against x_0,2-3 = {c.x0_23 * 1e6:g} um (nominal), "
            f"{(c.x0_23 + X0_23_MEASUREMENT_ERROR) * 1e6:g} um (raised)"
        )
    seqs = x0_23_bound_sequences(three, ranges)
    claim = claim_11(seqs, notes)
    claim.explanation += (
        " Likely why: where x_gt of pair 2-3 (at its approach speed near St_c,2-3) exceeds x_0,2-3, "
        "pair 2-3 rebounds at once at x_0,2-3 with its full approach speed; moving x_0,2-3 across "
        "x_gt switches between that immediate rebound and a lubricated approach, moving St_c,2-3 "
        "relative to St_c,1-2 and swapping NC and RNC. The x_gt values below show which bounds cross "
        "x_gt; the raised 5120 cP variants change without crossing it; their cause was not "
        "isolated here."
    )
    claims.append(claim)
    return claims

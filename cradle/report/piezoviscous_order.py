"""What sets St_c,2-3 < St_c,1-2 in the three-body EHD model, from the order study of
:mod:`cradle.analysis.piezoviscous_order`: a table per case and reading, and the finding as one
paragraph (every number and count from the rows)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from cradle.report.tables import markdown_table

#: readings in the order they are shown: (key, what it is)
READING_LABELS = (
    ("bridge", "both films at once, 2-3 film with the bridge liquid (the model)"),
    ("simultaneous", "both films at once, 2-3 film without the bridge liquid"),
    ("sequential", "the same two films one pair collision at a time (ball 2 never feels both)"),
)

#: the order of the two critical St of one reading
FIRST_23, FIRST_12, NO_ORDER = "St_c,2-3 < St_c,1-2", "St_c,1-2 < St_c,2-3", "undecided"


def _g(x, fmt=".4g") -> str:
    return format(x, fmt) if isinstance(x, (int, float)) and math.isfinite(x) else "–"


def st_c_text(value: float, st_range: Sequence[float]) -> str:
    """A traced St_c as text: NaN is beyond the traced range ("> max"), the range's lower end is
    a pair separated from the start ("<= min")."""
    lo, hi = float(st_range[0]), float(st_range[1])
    if not math.isfinite(value):
        return f"> {hi:g}"
    if value <= lo * (1.0 + 1e-9):
        return f"≤ {lo:g}"
    return _g(value)


def order_of(st_c12: float, st_c23: float, flagged: int = 0) -> str:
    """Which pair separates at the lower striker St. NaN is beyond the traced range (so a finite
    value is the lower one); undecided where both are NaN, they are equal, or lanes were flagged."""
    if flagged:
        return NO_ORDER
    a, b = (x if math.isfinite(x) else math.inf for x in (st_c12, st_c23))
    if a == b:
        return NO_ORDER
    return FIRST_23 if b < a else FIRST_12


def readings(row: Mapping) -> dict[float, dict[str, dict]]:
    """Per alpha (1/GPa) of the order study: reading -> {st_c12, st_c23, in_range, flagged} (the
    bridge reading from the alpha sweep point, or the nominal trace, at that alpha)."""
    study = row.get("order_study") or {}
    sweep = {p["alpha_per_GPa"]: p for p in (row.get("alpha_sweep") or {}).get("barus", [])}
    nominal = row["ehd_pv"]["nominal"]
    out: dict[float, dict[str, dict]] = {}
    for alpha in study.get("alpha_per_GPa", []):
        got: dict[str, dict] = {}
        bridge = sweep.get(alpha)
        if bridge is None and math.isclose(alpha, 1e9 * row["alpha_per_Pa"]["nominal"], rel_tol=1e-9):
            bridge = nominal
        if bridge is not None:
            got["bridge"] = bridge
        for p in study["points"]:
            if p["alpha_per_GPa"] == alpha:
                got[p["reading"]] = p
        out[alpha] = {
            k: {
                "st_c12": float(p["st_c12"]),
                "st_c23": float(p["st_c23"]),
                "in_range": list(p["in_range"]),
                "flagged": int(p.get("flagged", 0)),
                "order": order_of(float(p["st_c12"]), float(p["st_c23"]), int(p.get("flagged", 0))),
            }
            for k, p in got.items()
        }
    return out


def _count(rows, alpha_key, reading, order) -> tuple[int, int]:
    """(cases with ``order``, cases decided) for ``reading`` at alpha index ``alpha_key`` (0: 0, 1: nominal)."""
    hit = decided = 0
    for r in rows:
        rd = readings(r)
        alphas = sorted(rd)
        if len(alphas) <= alpha_key or reading not in rd[alphas[alpha_key]]:
            continue
        o = rd[alphas[alpha_key]][reading]["order"]
        decided += o != NO_ORDER
        hit += o == order
    return hit, decided


def _isolated_counts(rows) -> tuple[int, int]:
    """(cases whose 2-3 film alone rebounds at a lower St than the 1-2 film alone, cases decided), kd2006."""
    hit = decided = 0
    for r in rows:
        iso = (r.get("order_study") or {}).get("isolated_films")
        if not iso:
            continue
        a, b = iso["st_c"]["kd2006_12"], iso["st_c"]["kd2006_23"]
        if iso["failed"]["kd2006_12"] or iso["failed"]["kd2006_23"]:
            continue
        o = order_of(a, b)
        decided += o != NO_ORDER
        hit += o == FIRST_23
    return hit, decided


def _closer(rows) -> tuple[int, int]:
    """(cases in which, at alpha = 0, the simultaneous reading has St_c,1-2 lower and St_c,2-3 higher
    than the sequential one, cases compared): ball 2 feeling both films draws the two St_c together."""
    hit = n = 0
    for r in rows:
        rd = readings(r)
        if not rd:
            continue
        a0 = rd[min(rd)]
        if "simultaneous" not in a0 or "sequential" not in a0:
            continue
        sim, seq = a0["simultaneous"], a0["sequential"]
        if sim["flagged"] or seq["flagged"]:
            continue
        s12 = seq["st_c12"] if math.isfinite(seq["st_c12"]) else math.inf
        n += 1
        hit += sim["st_c12"] < s12 and sim["st_c23"] > seq["st_c23"]
    return hit, n


def order_finding(rows: Sequence[Mapping]) -> str:
    """The finding on what sets St_c,2-3 < St_c,1-2, decided from the order study's rows ("" without one)."""
    rows = [r for r in rows if r.get("order_study")]
    if not rows:
        return ""
    n = len(rows)
    counts = {(k, rd): _count(rows, k, rd, FIRST_23) for k in (0, 1) for rd in ("bridge", "simultaneous", "sequential")}
    iso, iso_n = _isolated_counts(rows)
    closer, closer_n = _closer(rows)
    raised = raised_n = 0
    for r in rows:
        rd = readings(r)
        if len(rd) == 2 and all("bridge" in v for v in rd.values()):
            a0, a1 = (rd[a]["bridge"]["st_c12"] for a in sorted(rd))
            if math.isfinite(a0) and math.isfinite(a1):
                raised_n += 1
                raised += a1 > a0
    seq0, seq0_n = counts[(0, "sequential")]
    sim0, sim0_n = counts[(0, "simultaneous")]

    def c(key):
        hit, dec = counts[key]
        return f"{hit} of {dec} decided" + (f" ({n - dec} undecided: flagged lanes)" if dec < n else "")

    if seq0_n and seq0 == seq0_n and sim0 == sim0_n:
        verdict = (
            "Ball 2 feeling both films at once does not set the order: with the same two films one pair "
            "collision at a time (ball 2 never feels both), St_c,2-3 < St_c,1-2 still"
        )
    elif seq0_n and seq0 == 0 and sim0 == sim0_n and sim0_n:
        verdict = (
            "Ball 2 feeling both films at once sets the order: one pair collision at a time, the same films give "
            "St_c,1-2 < St_c,2-3, and only the simultaneous coupling reverses it"
        )
    else:
        verdict = "The order is not set by one ingredient alike in every case"
    return (
        f"**What sets St_c,2-3 < St_c,1-2.** {verdict}. At alpha = 0 (the isoviscous three-body EHD model), "
        f"St_c,2-3 < St_c,1-2 in {c((0, 'bridge'))} cases with the bridge liquid, in "
        f"{c((0, 'simultaneous'))} without it, and in {c((0, 'sequential'))} with the films one at a time; "
        f"at the nominal alpha in {c((1, 'bridge'))}, {c((1, 'simultaneous'))} and {c((1, 'sequential'))}. "
        f"Each film alone (two-body, isoviscous, its own St): the 2-3 film rebounds at a lower St than the 1-2 "
        f"film in {iso} of {iso_n} cases"
        + (", so the order is already in the films themselves" if iso_n and iso == iso_n else "")
        + f". Ball 2 feeling both films at once draws the two St_c together (St_c,1-2 lower and St_c,2-3 "
        f"higher than one at a time, alpha = 0) in {closer} of {closer_n} cases. The pressure-dependent "
        f"viscosity raises St_c,1-2 of the model (bridge reading, nominal alpha against alpha = 0) in {raised} "
        f"of {raised_n} cases, which widens the NC window. Table: `results/piezoviscous/order.md`."
    )


def order_table_markdown(rows: Sequence[Mapping]) -> str:
    """Per case, alpha and reading: the in-range sequence, St_c,1-2, St_c,2-3 and their order;
    then each film alone."""
    rows = [r for r in rows if r.get("order_study")]
    lines = ["# What sets St_c,2-3 < St_c,1-2 in the three-body EHD model (model ehd-pv)", ""]
    if not rows:
        return "\n".join(lines + ["The order study was not run (it runs with `piezoviscous.alpha_sweep`).", ""])
    st_range = rows[0]["st_range"]
    lines += [
        "Readings: "
        + "; ".join(f"**{k}**: {what}" for k, what in READING_LABELS)
        + f". Traced over St {st_range[0]:g}-{st_range[1]:g}; '> max': the pair never separates in the "
        "traced range; '≤ min': separated from its start. Undecided: the reading had flagged lanes.",
        "",
    ]
    cells = []
    for r in rows:
        for alpha, by in readings(r).items():
            for key, _ in READING_LABELS:
                if key not in by:
                    continue
                p = by[key]
                cells.append(
                    [
                        r["case"],
                        f"{alpha:g}",
                        key,
                        ", ".join(p["in_range"]) or "(none)",
                        st_c_text(p["st_c12"], st_range),
                        st_c_text(p["st_c23"], st_range),
                        p["order"],
                        str(p["flagged"]),
                    ]
                )
    head = ("case", "alpha /GPa", "reading", "in range", "St_c,1-2", "St_c,2-3", "order", "flagged")
    lines.append(markdown_table(cells, head))
    lines += [
        "",
        "Each film alone: two-body St_c of the first collision (its own pair St), the 2-3 film without the bridge.",
        "",
    ]
    iso_cells = []
    for r in rows:
        iso = r["order_study"].get("isolated_films")
        if not iso:
            continue
        rng = iso["st_range"]
        iso_cells.append(
            [r["case"]]
            + [
                st_c_text(iso["st_c"][k], rng) + (f" ({iso['failed'][k]} failed)" if iso["failed"][k] else "")
                for k in ("kd2006_12", "kd2006_23", "ehd-pv_12", "ehd-pv_23")
            ]
        )
    lines.append(
        markdown_table(iso_cells, ("case", "kd2006 1-2 film", "kd2006 2-3 film", "ehd-pv 1-2 film", "ehd-pv 2-3 film"))
    )
    finding = order_finding(rows)
    return "\n".join(lines + ["", finding, ""])


__all__ = [
    "FIRST_12",
    "FIRST_23",
    "NO_ORDER",
    "order_finding",
    "order_of",
    "order_table_markdown",
    "readings",
    "st_c_text",
]

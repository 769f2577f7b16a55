"""The ehd-pv results page: a summary of the piezoviscous study (plain JSON, every number taken from
the study's rows) and the Markdown page written from that summary alone.

Two steps, so that a page can be checked against its data anywhere: :func:`summary` reads the
case, two-body rows of the `piezoviscous` target (the JSON rows its jobs write) and returns
plain data; :func:`summary_markdown` turns that data, and nothing else, into the page. The
workflow writes both (``results/piezoviscous/summary.json``, ``results/piezoviscous/results.md``);
the docs embed a copy of the page (``docs/generated/ehd_pv_results.md``) made from a copy of the
summary (``docs/generated/ehd_pv_summary.json``) by :func:`refresh_docs`, and a test regenerates
the page from that summary and compares.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

from cradle.analysis.piezoviscous_alpha import sweep_answer
from cradle.report.piezoviscous import alpha_provenance, claim_13, outcome_changes
from cradle.report.piezoviscous_alpha import shift_paragraph, sweeps_of
from cradle.report.piezoviscous_order import order_finding, readings, st_c_text
from cradle.report.tables import markdown_table

#: the docs' copies of the summary and of the page made from it (repository-relative)
DOCS_SUMMARY = "docs/generated/ehd_pv_summary.json"
DOCS_PAGE = "docs/generated/ehd_pv_results.md"


def _f(x) -> float | None:
    """A number for JSON (None for NaN/inf, which JSON cannot hold)."""
    x = float(x)
    return x if math.isfinite(x) else None


def _pct(new, old) -> float | None:
    new, old = float(new), float(old)
    return _f(100.0 * (new / old - 1.0)) if math.isfinite(new) and math.isfinite(old) and old else None


def _grid(row: Mapping) -> dict | None:
    ge = row.get("grid_error")
    if not ge:
        return None
    out = {"grids": list(ge["grids"]), "outcome_changes": [_f(s) for s in outcome_changes(row)]}
    for p in ("12", "23"):
        out[f"st_c{p}"] = [_f(x) for x in ge[f"st_c{p}"]]
        for k in ("order", "error"):
            out[f"st_c{p}_{k}"] = _f(ge[f"st_c{p}_{k}"])
        out[f"st_c{p}_verdict"] = str(ge[f"st_c{p}_verdict"])
    out["flagged"] = int(ge.get("flagged", 0))
    return out


def case_cpu_s(row: Mapping) -> float:
    """CPU seconds a case job spent in its parts (the traces, the alpha sweep, the grid study, the
    order study and its films alone), as the row records them."""
    study = row.get("order_study") or {}
    return float(
        row.get("cpu_s", 0.0)
        + (row.get("alpha_sweep") or {}).get("cpu_s", 0.0)
        + (row.get("grid_error") or {}).get("cpu_s", 0.0)
        + study.get("cpu_s", 0.0)
        + (study.get("isolated_films") or {}).get("cpu_s", 0.0)
    )


def _case(row: Mapping) -> dict:
    nom = row["ehd_pv"]["nominal"]
    sweep = row.get("alpha_sweep") or {}
    iso = next((p for p in sweep.get("barus", []) if p["alpha_per_GPa"] == 0.0), None)
    out = {
        "case": row["case"],
        "label": row["label"],
        "viscosity_cP": float(row["viscosity_cP"]),
        "st_exp": [_f(row["st_exp_min"]), _f(row["st_exp_max"])],
        "experimental": list(row["experimental"]),
        "series_in_range": list(row["series"]["in_range"]),
        "in_range": list(nom["in_range"]),
        "full": list(nom["full"]),
        "st_c12": _f(nom["st_c12"]),
        "st_c23": _f(nom["st_c23"]),
        "flagged": int(row["flagged"]),
        "cpu_s": _f(case_cpu_s(row)),
        "grid": _grid(row),
        "alpha0": None,
        "sweep": None,
        "order": None,
    }
    if iso is not None:
        out["alpha0"] = {
            "st_c12": _f(iso["st_c12"]),
            "st_c23": _f(iso["st_c23"]),
            "in_range": list(iso["in_range"]),
            "shift12_pct": _pct(nom["st_c12"], iso["st_c12"]),
            "shift23_pct": _pct(nom["st_c23"], iso["st_c23"]),
        }
    if sweep:
        pts = list(sweep["barus"]) + ([sweep["roelands"]] if sweep.get("roelands") else [])
        out["sweep"] = {
            "points": [
                {
                    "law": p["law"],
                    "alpha_per_GPa": float(p["alpha_per_GPa"]),
                    "in_range": list(p["in_range"]),
                    "st_c12": _f(p["st_c12"]),
                    "st_c23": _f(p["st_c23"]),
                    "flagged": int(p["flagged"]),
                }
                for p in pts
            ],
            "matching_alpha_per_GPa": list(sweep["matching_alpha_per_GPa"]),
            "roelands_matches": bool(sweep.get("roelands_matches", False)),
        }
    rd = readings(row)
    if rd:
        films = (row.get("order_study") or {}).get("isolated_films") or {}
        out["order"] = {
            "readings": [
                {"alpha_per_GPa": a, "reading": k, **{**v, "st_c12": _f(v["st_c12"]), "st_c23": _f(v["st_c23"])}}
                for a, by in rd.items()
                for k, v in by.items()
            ],
            "isolated_films": {k: _f(v) for k, v in films.get("st_c", {}).items()},
            "isolated_failed": dict(films.get("failed", {})),
            "isolated_st_range": list(films.get("st_range", [])),
        }
    return out


def _two_body(t: Mapping) -> dict:
    ge = ((t.get("grid_error") or {}).get("models") or {}).get("ehd-pv")
    pv, kd = t["st_c"].get("ehd-pv", math.nan), t["st_c"].get("kd2006", math.nan)
    return {
        "case": t["case"],
        "viscosity_cP": float(t["viscosity_cP"]),
        "st_c": {m: _f(v) for m, v in t["st_c"].items()},
        "st_c_failed": dict(t.get("st_c_failed", {})),
        "shift_pct": _pct(pv, kd),
        "grid": None
        if not ge
        else {
            "grids": list(ge["grids"]),
            "st_c": [_f(x) for x in ge["st_c"]],
            "st_c_error": _f(ge["st_c_error"]),
            "st_c_order": _f(ge["st_c_order"]),
            "st_c_asymptotic": bool(ge["st_c_asymptotic"]),
        },
    }


def summary(rows: Sequence[Mapping], two_body: Sequence[Mapping]) -> dict:
    """The study's results as plain data (every number from ``rows`` and ``two_body``, the JSON
    rows of the target's case and two-body jobs): per case the nominal trace with its grid
    error, alpha = 0 and the shift, the alpha sweep, the order study; per two-body case St_c per
    model and the shift against kd2006; claim 13 and the paragraphs the report prints."""
    claim = claim_13(rows)
    r0 = rows[0] if rows else {}
    return {
        "law": r0.get("law"),
        "st_range": list(r0.get("st_range", [])),
        "n_grid": r0.get("n_grid"),
        "rtol": r0.get("rtol"),
        "alpha_provenance": alpha_provenance(rows),
        "cases": [_case(r) for r in rows],
        "two_body": [_two_body(t) for t in two_body],
        "claim13": {"verdict": claim.verdict, "explanation": claim.explanation, "numbers": list(claim.numbers)},
        "sweep_answer": sweep_answer(sweeps_of(rows)),
        "shift_paragraph": shift_paragraph(rows, two_body),
        "order_finding": order_finding(rows),
        "n_collisions": int(sum(r.get("n_collisions", 0) for r in rows)),
    }


def _g(x, fmt=".4g") -> str:
    return "–" if x is None else format(x, fmt)


def _seq(s) -> str:
    return ", ".join(s) if s else "(none)"


def _pm(values, error, verdict) -> str:
    """The default grid's value (the middle grid) ± its estimate, with the check's verdict."""
    mid = values[len(values) // 2] if values else None
    tag = "" if verdict == "asymptotic" else f", {verdict}"
    return f"{_g(mid)} ± {_g(error, '.2g')}{tag}"


def _pct_text(x) -> str:
    return "–" if x is None else f"{x:+.1f} %"


def summary_markdown(s: Mapping) -> str:
    """The ehd-pv results page from a :func:`summary` (nothing else is read)."""
    rng = s["st_range"] or [math.nan, math.nan]
    lines = [
        "<!-- written by cradle.report.piezoviscous_pages from the piezoviscous study's summary; do not edit -->",
        "",
        "### Critical Stokes numbers per Table 2 case",
        "",
        (
            f"Viscosity law {s['law']}, the oil's nominal alpha; three-body St_c (of the striker) traced over St "
            f"{rng[0]:g}-{rng[1]:g} ({s['n_grid']}-point log grid, bisection to {s['rtol']:g}). With grid error: "
            "St_c bisected again on half and twice the default radial cells, the default grid's value ± its "
            "estimated error (Richardson where the check finds the sequence asymptotic, else the largest "
            "difference between grids: an estimate, not a bound). alpha = 0: the isoviscous three-body EHD "
            "model, traced as the alpha sweep traces; the shift compares the nominal trace with it (both to "
            "the trace's tolerance). " + s["alpha_provenance"]
        ),
        "",
    ]
    cells = []
    for c in s["cases"]:
        g = c["grid"]
        cells.append(
            [
                c["label"],
                f"{c['viscosity_cP']:g}",
                f"{_g(c['st_exp'][0], '.3g')}-{_g(c['st_exp'][1], '.3g')}",
                _seq(c["experimental"]),
                _seq(c["in_range"]) + (" †" if g and g["outcome_changes"] else ""),
                _pm(g["st_c12"], g["st_c12_error"], g["st_c12_verdict"]) if g else _g(c["st_c12"]),
                _pm(g["st_c23"], g["st_c23_error"], g["st_c23_verdict"]) if g else _g(c["st_c23"]),
                f"{_g(c['alpha0']['st_c12'])} / {_g(c['alpha0']['st_c23'])}" if c["alpha0"] else "–",
                f"{_pct_text(c['alpha0']['shift12_pct'])} / {_pct_text(c['alpha0']['shift23_pct'])}"
                if c["alpha0"]
                else "–",
                str(c["flagged"] + (g["flagged"] if g else 0)),
                _g(c["cpu_s"], ".0f"),
            ]
        )
    head = (
        "case",
        "viscosity cP",
        "exp. St range",
        "experiment",
        "ehd-pv in range",
        "St_c,1-2 ± grid error",
        "St_c,2-3 ± grid error",
        "alpha = 0: St_c,1-2 / 2-3",
        "shift 1-2 / 2-3",
        "flagged",
        "CPU s",
    )
    lines += [markdown_table(cells, head), ""]
    if any(c["grid"] and c["grid"]["outcome_changes"] for c in s["cases"]):
        lines += ["†: an outcome inside the experimental range changes on grid refinement.", ""]
    per_grid = [
        f"- {c['case']}: St_c,1-2 on {' / '.join(str(n) for n in c['grid']['grids'])} cells "
        f"{' / '.join(_g(x) for x in c['grid']['st_c12'])} (order {_g(c['grid']['st_c12_order'], '.3g')}); "
        f"St_c,2-3 {' / '.join(_g(x) for x in c['grid']['st_c23'])} (order {_g(c['grid']['st_c23_order'], '.3g')})"
        for c in s["cases"]
        if c["grid"]
    ]
    if per_grid:
        lines += ["Per grid:", ""] + per_grid + [""]
    if s["two_body"]:
        lines += ["### Two-body St_c against kd2006", ""]
        tb = []
        for t in s["two_body"]:
            g = t["grid"]
            err = (
                ""
                if not g
                else f" ± {_g(g['st_c_error'], '.2g')}" + ("" if g["st_c_asymptotic"] else ", not asymptotic")
            )
            tb.append(
                [
                    t["case"],
                    f"{t['viscosity_cP']:g}",
                    _g(t["st_c"].get("kd2006")),
                    _g(t["st_c"].get("ehd-pv")) + err,
                    _pct_text(t["shift_pct"]),
                    _g(t["st_c"].get("current")),
                ]
            )
        lines += [
            markdown_table(tb, ("case", "viscosity cP", "kd2006 St_c", "ehd-pv St_c", "shift", "current St_c")),
            "",
        ]
    if s["shift_paragraph"]:
        lines += [s["shift_paragraph"], ""]
    swept = [c for c in s["cases"] if c["sweep"]]
    if swept:
        pts = swept[0]["sweep"]["points"]
        lines += [
            "### The inverse question for alpha",
            "",
            "In-range sequence per swept alpha (Barus; Roelands at the nominal alpha in the last column).",
            "",
        ]
        head2 = ["case", "experiment"] + [
            f"{'Barus' if p['law'] == 'barus' else 'Roelands'} {p['alpha_per_GPa']:g} /GPa" for p in pts
        ]
        rows2 = []
        for c in swept:
            cells2 = [c["case"], _seq(c["experimental"])]
            for p in c["sweep"]["points"]:
                seq = _seq(p["in_range"])
                cells2.append(
                    (f"**{seq}**" if p["in_range"] == c["experimental"] else seq)
                    + (f" ({p['flagged']} flagged)" if p["flagged"] else "")
                )
            rows2.append(cells2)
        lines += [markdown_table(rows2, tuple(head2)), "", s["sweep_answer"], ""]
    ordered = [c for c in s["cases"] if c["order"]]
    if ordered:
        lines += ["### What sets St_c,2-3 < St_c,1-2", ""]
        cells3 = []
        for c in ordered:
            for p in c["order"]["readings"]:
                cells3.append(
                    [
                        c["case"],
                        f"{p['alpha_per_GPa']:g}",
                        p["reading"],
                        _seq(p["in_range"]),
                        st_c_text(math.nan if p["st_c12"] is None else p["st_c12"], rng),
                        st_c_text(math.nan if p["st_c23"] is None else p["st_c23"], rng),
                        p["order"],
                        str(p["flagged"]),
                    ]
                )
        lines += [
            markdown_table(
                cells3, ("case", "alpha /GPa", "reading", "in range", "St_c,1-2", "St_c,2-3", "order", "flagged")
            ),
            "",
        ]
        iso = [c for c in ordered if c["order"]["isolated_films"]]
        if iso:
            lines += ["Each film alone (two-body St_c of the first collision, its own pair St):", ""]
            cells4 = []
            for c in iso:
                o = c["order"]
                r_iso = o["isolated_st_range"] or rng
                cells4.append(
                    [c["case"]]
                    + [
                        st_c_text(math.nan if o["isolated_films"][k] is None else o["isolated_films"][k], r_iso)
                        + (f" ({o['isolated_failed'][k]} failed)" if o["isolated_failed"].get(k) else "")
                        for k in ("kd2006_12", "kd2006_23", "ehd-pv_12", "ehd-pv_23")
                    ]
                )
            lines += [
                markdown_table(
                    cells4, ("case", "kd2006 1-2 film", "kd2006 2-3 film", "ehd-pv 1-2 film", "ehd-pv 2-3 film")
                ),
                "",
            ]
        lines += [s["order_finding"], ""]
    cl = s["claim13"]
    lines += ["### Claim 13", "", f"**Verdict: {cl['verdict']}.** {cl['explanation']}", ""]
    lines += [f"- {x}" for x in cl["numbers"]] + [""]
    return "\n".join(lines)


def summary_json(s: Mapping) -> str:
    return json.dumps(s, indent=1, sort_keys=True, ensure_ascii=False) + "\n"


def refresh_docs(summary_path: str | Path, root: str | Path = ".") -> tuple[Path, Path]:
    """Copy a workflow summary (``results/piezoviscous/summary.json``) into the docs and write the
    docs page from it: returns (summary copy, page)."""
    root = Path(root)
    s = json.loads(Path(summary_path).read_text(encoding="utf-8"))
    out_s, out_p = root / DOCS_SUMMARY, root / DOCS_PAGE
    out_s.parent.mkdir(parents=True, exist_ok=True)
    out_s.write_text(summary_json(s), encoding="utf-8")
    out_p.write_text(summary_markdown(s), encoding="utf-8")
    return out_s, out_p


__all__ = ["DOCS_PAGE", "DOCS_SUMMARY", "case_cpu_s", "refresh_docs", "summary", "summary_json", "summary_markdown"]


if __name__ == "__main__":  # python -m cradle.report.piezoviscous_pages results/piezoviscous/summary.json
    import sys

    if len(sys.argv) != 2:
        raise SystemExit("usage: python -m cradle.report.piezoviscous_pages SUMMARY_JSON")
    for path in refresh_docs(sys.argv[1]):
        print(path)

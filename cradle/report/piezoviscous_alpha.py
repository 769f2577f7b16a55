"""The alpha sweep (the inverse question for the pressure-viscosity coefficient) and the
piezoviscous St_c shift, as a Markdown table and the paragraph claim 13 carries into the
reproduction report. Every number comes from the study's rows."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from cradle.analysis.piezoviscous_alpha import is_monotone, sweep_answer
from cradle.report.piezoviscous_order import order_finding
from cradle.report.tables import markdown_table


def _g(x, fmt=".4g") -> str:
    return format(x, fmt) if isinstance(x, (int, float)) and math.isfinite(x) else "–"


def _seq(s) -> str:
    return ", ".join(s) if s else "(none)"


def _pct(new: float, old: float) -> str:
    if not (math.isfinite(new) and math.isfinite(old) and old):
        return "–"
    return f"{100.0 * (new / old - 1.0):+.1f} %"


def sweeps_of(rows: Sequence[Mapping]) -> list[dict]:
    return [r["alpha_sweep"] for r in rows if r.get("alpha_sweep")]


def alpha_table_markdown(rows: Sequence[Mapping]) -> str:
    """Per case and swept alpha: the in-range sequence (bold where it equals the observed one) and
    St_c,1-2 / St_c,2-3; Roelands at the nominal alpha in the last column."""
    sweeps = sweeps_of(rows)
    lines = ["# The inverse question: in-range sequence and St_c against alpha (model ehd-pv)", ""]
    if not sweeps:
        return "\n".join(lines + ["The alpha sweep was not run (`piezoviscous.alpha_sweep: false`).", ""])
    alphas = [p["alpha_per_GPa"] for p in sweeps[0]["barus"]]
    lines += [
        (
            "Barus at each alpha (0: the isoviscous three-body EHD model), Roelands at the oil's nominal "
            "alpha; each cell: the sequence inside the experimental St range, then St_c,1-2 / St_c,2-3. "
            "**Bold**: equal to the observed sequence. alpha is not measured for these oils (oils.yaml "
            "status 'unverified'): the sweep asks which alpha, if any, the experiments would need."
        ),
        "",
    ]
    head = ["case", "experiment"] + [f"Barus {a:g} /GPa" for a in alphas] + ["Roelands (nominal)"]
    cells = []
    for s in sweeps:

        def cell(p, exp=s["experimental"]):
            if p is None:
                return "–"
            seq = _seq(p["in_range"])
            seq = f"**{seq}**" if list(p["in_range"]) == list(exp) else seq
            flag = f" ({p['flagged']} flagged)" if p["flagged"] else ""
            return f"{seq}; {_g(p['st_c12'])} / {_g(p['st_c23'])}{flag}"

        cells.append([s["case"], _seq(s["experimental"])] + [cell(p) for p in s["barus"]] + [cell(s["roelands"])])
    lines.append(markdown_table(cells, tuple(head)))
    lines += ["", sweep_answer(sweeps), ""]
    return "\n".join(lines)


def shift_paragraph(rows: Sequence[Mapping], two_body: Sequence[Mapping]) -> str:
    """The sign and size of the piezoviscous St_c shift (two-body against kd2006, three-body
    against the isoviscous three-body EHD model, alpha = 0 of the sweep), its grid error where
    studied, the alpha dependence, and the comparison with the paper's remark."""
    parts = []
    for t in two_body:
        pv, kd = t["st_c"].get("ehd-pv", math.nan), t["st_c"].get("kd2006", math.nan)
        ge = ((t.get("grid_error") or {}).get("models") or {}).get("ehd-pv")
        err = f" (grid error {_g(ge['st_c_error'], '.2g')})" if ge else ""
        parts.append(f"two-body {t['case']}: St_c {_g(kd)} (kd2006) -> {_g(pv)}{err} (ehd-pv), {_pct(pv, kd)}")
    for s in sweeps_of(rows):
        by = {p["alpha_per_GPa"]: p for p in s["barus"]}
        row = next(r for r in rows if r["case"] == s["case"])
        nom = row["ehd_pv"]["nominal"]
        iso = by.get(0.0)
        if iso is None:
            continue
        parts.append(
            f"three-body {s['case']}: St_c,1-2 {_g(iso['st_c12'])} (alpha = 0) -> {_g(nom['st_c12'])} "
            f"({_pct(nom['st_c12'], iso['st_c12'])}), St_c,2-3 {_g(iso['st_c23'])} -> "
            f"{_g(nom['st_c23'])} ({_pct(nom['st_c23'], iso['st_c23'])}); St_c,1-2 against alpha "
            f"{is_monotone([p['st_c12'] for p in s['barus']])}"
        )
    if not parts:
        return ""
    rises = falls = 0
    for t in two_body:
        pv, kd = t["st_c"].get("ehd-pv", math.nan), t["st_c"].get("kd2006", math.nan)
        rises += pv > kd
        falls += pv < kd
    for s in sweeps_of(rows):
        iso = next((p for p in s["barus"] if p["alpha_per_GPa"] == 0.0), None)
        nom = next(r for r in rows if r["case"] == s["case"])["ehd_pv"]["nominal"]
        if iso is not None:
            rises += nom["st_c12"] > iso["st_c12"]
            falls += nom["st_c12"] < iso["st_c12"]
    sign = (
        "St_c rises with the pressure-dependent viscosity"
        if rises and not falls
        else "St_c falls with the pressure-dependent viscosity"
        if falls and not rises
        else f"the sign of the St_c shift differs between cases ({rises} rise, {falls} fall)"
    )
    return (
        "**The piezoviscous St_c shift.** " + sign + " at the nominal alpha: " + "; ".join(parts) + ". "
        "Mechanism (the model's film history, `results/piezoviscous/film_history.png`): the film centre "
        "freezes under the rising pressure into a dimple that holds liquid while the rim thins; late in "
        "the approach the frozen dimple drains and dissipates much of the elastic energy stored in the "
        "solids, energy a viscous film would have returned, so a larger St is needed to rebound. The "
        "paper remarks only that Barnocky & Davis (1989) found the effect of a pressure-dependent "
        "viscosity weak for their parameter space; a shift of the size above, compared with the grid "
        "errors, is not weak in this model at this alpha, and its sign pushes the three-body model "
        "away from the experiments' lower St_c. alpha itself is unverified (oils.yaml)."
    )


def claim13_details(rows: Sequence[Mapping], two_body: Sequence[Mapping]) -> str:
    """What claim 13 carries beyond its numbers: the St_c shift and the alpha sweep's answer."""
    text = []
    shift = shift_paragraph(rows, two_body)
    if shift:
        text.append(shift)
    sweeps = sweeps_of(rows)
    if sweeps:
        text.append(
            "**The inverse question for alpha.** " + sweep_answer(sweeps) + " Table: "
            "`results/piezoviscous/alpha_sweep.md`; figure: `results/piezoviscous/alpha_sweep.png`. "
            "alpha's status stays 'unverified'."
        )
    order = order_finding(rows)
    if order:
        text.append(order)
    return "\n\n".join(text)


def alpha_sweep_variables(rows: Sequence[Mapping]) -> tuple[dict, dict]:
    """(data variables, coordinates), each a name -> (dims, values), of the alpha sweep for the
    study's dataset (empty without one): per case and swept alpha (Barus) St_c,1-2, St_c,2-3, the
    in-range sequence, flagged lanes; Roelands at the nominal alpha per case. Their attributes are
    the ``piezoviscous`` table's (:mod:`cradle.io.variables`)."""
    have = [r for r in rows if r.get("alpha_sweep")]
    if not have:
        return {}, {}
    alphas = [p["alpha_per_GPa"] for p in have[0]["alpha_sweep"]["barus"]]
    nan = math.nan

    def grid(key, cast=float):
        out = []
        for r in rows:
            pts = {p["alpha_per_GPa"]: p for p in (r.get("alpha_sweep") or {}).get("barus", [])}
            out.append([cast(pts[a][key]) if a in pts else (nan if cast is float else "") for a in alphas])
        return np.array(out, object if cast is not float else float)

    def roel(key):
        return [float(((r.get("alpha_sweep") or {}).get("roelands") or {}).get(key, nan)) for r in rows]

    dims = ("case", "alpha_sweep")
    data = {
        "sweep_st_c12": (dims, grid("st_c12")),
        "sweep_st_c23": (dims, grid("st_c23")),
        "sweep_sequence_in_range": (dims, grid("in_range", _seq)),
        "sweep_flagged": (dims, grid("flagged")),
        "roelands_st_c12": ("case", roel("st_c12")),
        "roelands_st_c23": ("case", roel("st_c23")),
    }
    coords = {"alpha_sweep": ("alpha_sweep", np.array(alphas) * 1e-9)}
    return data, coords


__all__ = ["alpha_sweep_variables", "alpha_table_markdown", "claim13_details", "shift_paragraph", "sweeps_of"]

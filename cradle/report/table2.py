"""Table 2 of Donahue et al. (2010) from a three-body study dataset.

One row per (case, model, p_gt[, x_f23]). Outcome sequences are read off the
study's velocity grid (comma-separated, increasing speed): ``predicted_full``
over the whole grid, ``predicted_in_range`` over the grid points inside the
experimental velocity range. The critical Stokes numbers are not grid values:
they come from :func:`cradle.analysis.transitions.critical_stokes` (bracketing on a log St
grid over the study's St range, then bisection to ``rtol``) with the closed
form, the reference solver. An outcome window narrower than one grid cell can
be missed by the sequences; the ``notes`` column says when the bisected
St_c does not sit in the grid's own bracket.

``flagged`` counts the row's flagged lanes (collision cap, solver status, non-
finite e_w); the Markdown table marks such rows.

The CSV holds every column (:data:`COLUMNS`); the Markdown table is the paper's Table 2
(:data:`MARKDOWN_COLUMNS`): case, viscosity, material, the two films, the experimental sequence,
the paper's prediction, the predicted sequences in range and over the full range, both St_c, the
match columns and a ``flags`` column (flagged lanes and the row's notes). The model, p_gt and
x_f23 columns are added after ``case`` only where they differ between rows.
"""

from __future__ import annotations

import csv
import io
import math
from typing import Any

import numpy as np
import xarray as xr

from cradle.analysis.transitions import (
    ST_SEARCH_LIMITS,
    critical_stokes,
    grid_sequence,
    pair_agglomerated,
    searched_note,
)
from cradle.io.datasets import cases_of, from_si, study_spec_of
from cradle.report.tables import csv_text, markdown_table
from cradle.solvers.series import velocity_for_stokes

COLUMNS = (
    "case",
    "viscosity_cP",
    "material",
    "x0_12_um",
    "x0_23_um",
    "x_excess_23_um",
    "v_min",
    "v_max",
    "experimental",
    "paper_predicted",
    "predicted_in_range",
    "predicted_full",
    "st_c12",
    "st_c23",
    "v_c12",
    "v_c23",
    "matches_paper",
    "matches_experiment_in_range",
    "matches_experiment_order",
    "model",
    "p_gt",
    "x_f23_um",
    "solver",
    "flagged",
    "notes",
)


#: The Markdown Table 2: the paper's columns; everything else stays in the CSV and the dataset.
MARKDOWN_COLUMNS = (
    "case",
    "viscosity_cP",
    "material",
    "x0_12_um",
    "x0_23_um",
    "experimental",
    "paper_predicted",
    "predicted_in_range",
    "predicted_full",
    "st_c12",
    "st_c23",
    "matches_paper",
    "matches_experiment_in_range",
    "matches_experiment_order",
    "flags",
)
#: Row keys the Markdown table shows (after ``case``) only when they differ between its rows.
VARYING_COLUMNS = ("model", "p_gt", "x_f23_um")


def _grid_bracket(stokes: np.ndarray, outcome: np.ndarray, pair: str):
    """St bracket [last agglomerated, first separated] of a pair on the grid, or None.

    The lower end is NaN when the pair is already separated at the grid's first point:
    the grid does not bracket St_c from below.
    """
    sep = np.flatnonzero(~pair_agglomerated(outcome, pair))
    if sep.size == 0:
        return None
    k = sep[0]
    return (stokes[k - 1] if k > 0 else math.nan, stokes[k])


def _critical_notes(crit: dict, st: np.ndarray, outcome: np.ndarray) -> list[str]:
    """What the table says about each St_c: undecided, off the study's grid, or off the grid's bracket."""
    notes = []
    for pair in ("12", "23"):
        name = f"st_c{pair}"
        s = crit[name]
        if math.isnan(s):
            notes.append(f"{searched_note(crit, pair)}: undecided")
            continue
        br = _grid_bracket(st, outcome, pair)
        if s < st[0] * (1 - 1e-9):
            notes.append(f"{name} below the study's St grid (first point {st[0]:.6g}), found by extending the search")
        elif s > st[-1] * (1 + 1e-9):
            notes.append(f"{name} above the study's St grid (last point {st[-1]:.6g}), found by extending the search")
        elif br is None:
            notes.append(f"{name} found by bisection but no grid point separates")
        elif not ((math.isnan(br[0]) or br[0] * (1 - 1e-9) <= s) and s <= br[1] * (1 + 1e-9)):
            notes.append(f"{name} outside the grid bracket [{br[0]:.6g}, {br[1]:.6g}]")
    return notes


def _match(sequence: list[str], reference, decided: bool):
    """True/False when the sequence can be compared; None (undecided) when it holds capped
    or otherwise undecided lanes, or when there is no reference sequence."""
    if not decided or not reference:
        return None
    return list(sequence) == list(reference)


def table_rows(
    ds: xr.Dataset, n_grid: int = 400, rtol: float = 1e-10, st_limits: tuple[float, float] = ST_SEARCH_LIMITS
) -> list[dict[str, Any]]:
    """Table 2 rows from a merged three-body study dataset.

    A row whose lanes include capped ones (the outcome is the state at the collision cap,
    not the end of the series) is undecided (None) in both match columns; St_c is computed
    with the study's collision cap.
    """
    if ds.attrs.get("collision_kind") != "three_body":
        raise ValueError("Table 2 needs a three-body study dataset")
    names = ds["outcome"].attrs["flag_meanings"].split()
    cases = cases_of(ds)
    max_collisions = int(study_spec_of(ds).get("max_collisions", 500))
    velocity = ds["velocity"].values
    has_x = "x_f23" in ds.dims
    rows = []
    for case_name in ds["case"].values:
        case = cases[str(case_name)]
        cds = ds.sel(case=case_name)
        st = cds["stokes"].values
        vlo, vhi = case.velocity_range
        in_range = (velocity >= vlo) & (velocity <= vhi) if not math.isnan(vlo) else np.zeros_like(velocity, bool)
        for model in ds["model"].values:
            for p in ds["p_gt"].values:
                for xf in ds["x_f23"].values if has_x else [None]:
                    sel = dict(model=model, p_gt=p) | ({"x_f23": xf} if has_x else {})
                    lane = cds.sel(sel)
                    outcome = lane["outcome"].values
                    full = grid_sequence(names[int(c)] for c in outcome)
                    part = grid_sequence(names[int(c)] for c in outcome[in_range])
                    crit = critical_stokes(
                        case,
                        str(model),
                        p_gt=float(p),
                        x_f23=None if xf is None else float(xf),
                        st_range=(float(st[0]), float(st[-1])),
                        n_grid=n_grid,
                        rtol=rtol,
                        st_limits=st_limits,
                        max_collisions=max_collisions,
                    )
                    notes = _critical_notes(crit, st, outcome)
                    n_capped = int(lane["capped"].sum())
                    n_marginal = int(lane["marginal"].sum()) if "marginal" in lane else 0
                    n_broken = int((lane["invariant"] != 0).sum()) if "invariant" in lane else 0
                    decided = n_capped == 0 and n_marginal == 0 and n_broken == 0
                    notes += check_notes(lane, velocity)
                    if not decided:
                        notes.insert(
                            0,
                            "match columns undecided: the sequence holds "
                            + " and ".join(
                                w
                                for w in (
                                    f"{n_capped} capped" if n_capped else "",
                                    f"{n_marginal} marginal" if n_marginal else "",
                                    f"{n_broken} invariant-breaking" if n_broken else "",
                                )
                                if w
                            )
                            + " lanes",
                        )
                    n_flag = int(lane["flagged"].sum())
                    if n_flag:
                        notes.insert(0, f"{n_flag} flagged lanes")
                    v_c = velocity_for_stokes(case, [crit["st_c12"], crit["st_c23"]])
                    rows.append(
                        {
                            "case": str(case_name),
                            "viscosity_cP": from_si(case.oil.viscosity, 1e-3),
                            "material": case.material.name,
                            "x0_12_um": from_si(case.x0_12, 1e-6),
                            "x0_23_um": from_si(case.x0_23, 1e-6),
                            "x_excess_23_um": from_si(case.x_excess_23, 1e-6),
                            "v_min": vlo,
                            "v_max": vhi,
                            "experimental": ",".join(case.experimental_outcomes),
                            "paper_predicted": ",".join(case.paper_predicted_outcomes),
                            "predicted_in_range": ",".join(part),
                            "predicted_full": ",".join(full),
                            "st_c12": crit["st_c12"],
                            "st_c23": crit["st_c23"],
                            "v_c12": float(v_c[0]),
                            "v_c23": float(v_c[1]),
                            "matches_paper": _match(full, case.paper_predicted_outcomes, decided),
                            # inside the experimental velocity range, against what was observed there
                            # (undecided when no grid speed lies in the range)
                            "matches_experiment_in_range": _match(part, case.experimental_outcomes, decided)
                            if part
                            else None,
                            # the full-range order of outcomes, against the observed order
                            "matches_experiment_order": _match(full, case.experimental_outcomes, decided),
                            "model": str(model),
                            "p_gt": float(p),
                            "x_f23_um": math.nan if xf is None else from_si(float(xf), 1e-6),
                            "solver": str(lane["solver"].values),
                            "flagged": n_flag,
                            "notes": "; ".join(notes),
                        }
                    )
    return rows


def to_csv(rows: list[dict[str, Any]], columns: tuple[str, ...] = COLUMNS) -> str:
    """CSV with full float precision (repr); booleans as true/false; undecided as ``undecided``."""
    return csv_text([[_csv_cell(r[c]) for c in columns] for r in rows], columns)


_FLOAT_COLUMNS = {
    "viscosity_cP",
    "x0_12_um",
    "x0_23_um",
    "x_excess_23_um",
    "v_min",
    "v_max",
    "st_c12",
    "st_c23",
    "v_c12",
    "v_c23",
    "p_gt",
    "x_f23_um",
}
_BOOL_COLUMNS = {"matches_paper", "matches_experiment_in_range", "matches_experiment_order"}

#: How an undecided match is written (CSV and Markdown alike).
UNDECIDED = "undecided"


def rows_from_csv(text: str) -> list[dict[str, Any]]:
    """Rows back from :func:`to_csv` (floats exact: they were written with repr)."""
    rows = []
    for r in csv.DictReader(io.StringIO(text)):
        out: dict[str, Any] = {}
        for k, v in r.items():
            if k in _FLOAT_COLUMNS:
                out[k] = float(v) if v != "" else math.nan
            elif k in _BOOL_COLUMNS:
                out[k] = None if v == UNDECIDED else v == "true"
            elif k == "flagged":
                out[k] = int(v)
            else:
                out[k] = v
        rows.append(out)
    return rows


#: Columns the extended Table 2 adds: the uncertainty study's robustness cell, the simultaneous
#: three-body model's sequence and critical Stokes numbers, and model ehd-pv's group (in-range and
#: full sequences, St_c at nominal alpha, St_c over the oil's alpha range, flagged lanes).
EHD_PV_COLUMNS = (
    "ehd_pv_in_range",
    "ehd_pv_full",
    "ehd_pv_st_c12",
    "ehd_pv_st_c23",
    "ehd_pv_st_c12_alpha_band",
    "ehd_pv_st_c23_alpha_band",
    "ehd_pv_flagged",
)
EXTENDED_COLUMNS = (
    COLUMNS + ("robustness", "simultaneous_full", "simultaneous_st_c12", "simultaneous_st_c23") + EHD_PV_COLUMNS
)


def extend_rows(
    rows,
    robustness: dict[str, str] | None = None,
    simultaneous: list[dict] | None = None,
    ehd_pv: list[dict] | None = None,
):
    """Table 2 rows with the robustness cell per case, the simultaneous model's and model ehd-pv's columns.

    ``robustness``: case -> cell (``cradle.report.uncertainty.table2_robustness``); ``simultaneous``: rows of
    ``cradle.report.simultaneous.table_csv`` (keys case, simultaneous_full, simultaneous_st_c12/23);
    ``ehd_pv``: rows of ``cradle.report.piezoviscous.table_csv`` (keys case and EHD_PV_COLUMNS). A case
    missing from any gets an empty cell (NaN for numbers; undecided for the ehd-pv sequences), never an
    invented value.
    """
    sim = {str(r["case"]): r for r in (simultaneous or [])}
    pv = {str(r["case"]): r for r in (ehd_pv or [])}
    out = []
    for r in rows:
        e = dict(r)
        e["robustness"] = (robustness or {}).get(r["case"], "")
        s = sim.get(r["case"])
        e["simultaneous_full"] = str(s["simultaneous_full"]) if s else ""
        for pair in ("12", "23"):
            v = s.get(f"simultaneous_st_c{pair}", "") if s else ""
            e[f"simultaneous_st_c{pair}"] = float(v) if v not in ("", None) else math.nan
        p = pv.get(r["case"])
        for col in EHD_PV_COLUMNS:
            v = p.get(col, "") if p else ""
            if col in ("ehd_pv_st_c12", "ehd_pv_st_c23"):
                e[col] = float(v) if v not in ("", None) else math.nan
            elif col in ("ehd_pv_in_range", "ehd_pv_full"):
                e[col] = str(v) if p else UNDECIDED
            else:
                e[col] = str(v)
        out.append(e)
    return out


def _csv_cell(v) -> str:
    if v is None:
        return UNDECIDED
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(v)
    return str(v)


def _md_cell(col: str, v) -> str:
    if v is None:
        return UNDECIDED
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if math.isnan(v):
            return "–"
        if col in ("st_c12", "st_c23", "simultaneous_st_c12", "simultaneous_st_c23", "ehd_pv_st_c12", "ehd_pv_st_c23"):
            return f"{v:.6g}"
        if col in ("v_c12", "v_c23"):
            return f"{v:.4g}"
        return f"{v:.6g}"
    if col == "flagged":
        return "⚠ " + str(v) if v else "0"
    return str(v)


def _flags_cell(row: dict[str, Any]) -> str:
    """The flagged lanes and the notes of a row (⚠ when a lane is flagged); "none" without either."""
    notes = str(row.get("notes") or "")
    if row.get("flagged"):
        return "⚠ " + (notes or f"{row['flagged']} flagged lanes")
    return notes or "none"


def _varies(rows: list[dict[str, Any]], col: str) -> bool:
    values = {repr(r.get(col)) for r in rows}
    return len(values) > 1


def to_markdown(rows: list[dict[str, Any]], title: str = "", columns: tuple[str, ...] = MARKDOWN_COLUMNS) -> str:
    """A Markdown table of ``columns`` (the paper's Table 2 by default); rows with flagged lanes are
    marked with ⚠ (the ``flagged`` or ``flags`` column)."""
    varying = [c for c in VARYING_COLUMNS if c not in columns and _varies(rows, c)]
    cols = list(columns[:1]) + varying + list(columns[1:])
    cols = [c for c in cols if not (c == "x_f23_um" and all(math.isnan(r[c]) for r in rows))]
    out = []
    if title:
        out += [title, ""]
    out.append(
        markdown_table([[_flags_cell(r) if c == "flags" else _md_cell(c, r[c]) for c in cols] for r in rows], cols)
    )
    flagged = sum(1 for r in rows if r["flagged"])
    out += [
        "",
        f"Rows with flagged lanes: {flagged} of {len(rows)}."
        + (
            f" See the {'flags' if 'flags' in cols else 'notes'} column and the dataset's `flagged` variable."
            if flagged
            else ""
        ),
    ]
    if tuple(columns) == MARKDOWN_COLUMNS:
        out += [
            "",
            "Films x0_12_um and x0_23_um in um, viscosity in cP. The CSV beside this table holds every "
            "column (the excess film, the velocity range, v_c, model, p_gt, solver, flagged lane counts, ...), "
            "the dataset every lane.",
        ]
    return "\n".join(out) + "\n"


def title_for(ds: xr.Dataset) -> str:
    spec = study_spec_of(ds)
    v = ds["velocity"].values
    return (
        f"Table 2 (study `{spec['study']}`): models {', '.join(spec['models'])}, solvers "
        f"{', '.join(spec['solvers'])}, p_gt = {', '.join(f'{p:g}' for p in ds['p_gt'].values)} Pa, "
        f"{v.size} striker speeds {v[0]:g}-{v[-1]:g} m/s; St_c by bisection (closed form, rtol 1e-10); "
        "v in m/s, gaps in um."
    )


def check_notes(lane, velocity) -> list[str]:
    """Notes of one Table 2 row on its lanes outside the models' validity and those breaking an invariant
    (``outside_validity`` and ``invariant`` bit fields of the dataset; nothing if the dataset has none)."""
    notes = []
    for name, what in (("outside_validity", "outside validity"), ("invariant", "breaking an invariant")):
        if name not in lane:
            continue
        values = lane[name].values.astype(int)
        bad = values != 0
        if bad.any():
            meanings = [
                m
                for mask, m in zip(lane[name].attrs["flag_masks"], lane[name].attrs["flag_meanings"].split())
                if np.any(values & int(mask))
            ]
            notes.append(
                f"{int(bad.sum())} lanes {what} ({', '.join(meanings)}; v0 {velocity[bad].min():.3g}-"
                f"{velocity[bad].max():.3g} m/s)"
            )
    return notes

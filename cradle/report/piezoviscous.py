"""Model ehd-pv on the Table 2 cases as tables (Table 2 column group, Markdown beside the other
models), a dataset, and the claim-13 verdict."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence

import numpy as np
import xarray as xr

from cradle import __version__
from cradle.analysis.piezoviscous import ALPHA_POINTS
from cradle.config.piezoviscous import PiezoviscousStudySettings
from cradle.io.analysis_datasets import annotate
from cradle.io.datasets import add_grid_error
from cradle.io.variables import three_body_curve_attrs, three_body_outcome_attrs
from cradle.physics.constants import CF_CONVENTIONS
from cradle.report.claims import HOLDS, NOT, PARTLY, UNDECIDED, Claim
from cradle.report.piezoviscous_alpha import alpha_sweep_variables
from cradle.report.table2 import EHD_PV_COLUMNS
from cradle.report.tables import csv_text, markdown_table

CLAIM13 = (
    "the coupled piezoviscous model predicts the experiments' sequence FA, RNC, FS inside the "
    "experimental ranges, and St_c falls with viscosity through elastohydrodynamics"
)


def _seq(s) -> str:
    return ", ".join(s) if s else "(none)"


def _g(x, fmt=".4g") -> str:
    return format(x, fmt) if isinstance(x, (int, float)) and math.isfinite(x) else "–"


def _band(row: Mapping, pair: str) -> str:
    pv = row["ehd_pv"]
    if "low" not in pv or "high" not in pv:
        return ""
    return f"{_g(pv['low'][f'st_c{pair}'])} – {_g(pv['high'][f'st_c{pair}'])}"


def _grid_error(row: Mapping, pair: str) -> str:
    """ "St_c +- its grid error estimate" of the default grid (with "not asymptotic" where the
    Richardson check failed), or "" where the case had no grid study."""
    ge = row.get("grid_error")
    if not ge:
        return ""
    err = ge[f"st_c{pair}_error"]
    tag = "" if ge[f"st_c{pair}_asymptotic"] else " (not asymptotic)"
    return f"± {_g(err, '.2g')}{tag}"


def outcome_changes(row: Mapping) -> list[float]:
    """The St (experimental range) whose ehd-pv outcome changes on grid refinement (none: [])."""
    return list((row.get("grid_error") or {}).get("outcome_changes", []))


#: marker of a value whose outcome changes on grid refinement (tables and figures)
GRID_MARK = "†"


def alpha_provenance(rows: Sequence[Mapping]) -> str:
    """One sentence on where the rows' alpha comes from (oils.yaml status), e.g. for captions."""
    status = sorted({r.get("alpha_status", "unverified") for r in rows})
    if status == ["measured"]:
        return "alpha measured on these oils (oils.yaml gives the citation)."
    if "unverified" in status:
        return (
            "alpha is NOT a measured value: an assumed order of magnitude (oils.yaml status "
            "'unverified'; no measured value for these or comparable PDMS oils was found), its band an "
            "assumed range."
        )
    return "alpha from a range reported for the fluid class, not measured on these oils (oils.yaml)."


def table_rows(rows: Sequence[Mapping]) -> list[dict]:
    """Per case the ehd-pv column group (keys ``case`` and :data:`EHD_PV_COLUMNS`)."""
    out = []
    for r in rows:
        nom = r["ehd_pv"]["nominal"]
        out.append(
            {
                "case": r["case"],
                "ehd_pv_in_range": _seq(nom["in_range"]),
                "ehd_pv_full": _seq(nom["full"]),
                "ehd_pv_st_c12": nom["st_c12"],
                "ehd_pv_st_c23": nom["st_c23"],
                "ehd_pv_st_c12_alpha_band": _band(r, "12"),
                "ehd_pv_st_c23_alpha_band": _band(r, "23"),
                "ehd_pv_flagged": int(r["flagged"]),
            }
        )
    return out


def _csv_cell(v) -> str:
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ""
    return str(v)


def table_csv(rows: Sequence[Mapping]) -> str:
    """The Table 2 column group as CSV: numbers in full precision (repr), non-finite ones empty."""
    columns = ("case",) + EHD_PV_COLUMNS
    return csv_text([[_csv_cell(t[c]) for c in columns] for t in table_rows(rows)], columns)


def table_markdown(rows: Sequence[Mapping], simultaneous: Mapping[str, Mapping] | None = None) -> str:
    """Per case: experiment, series (current), simultaneous (when given) and ehd-pv, sequences and St_c."""
    simultaneous = simultaneous or {}
    r0 = rows[0] if rows else {}
    lines = ["# Table 2 with model ehd-pv (piezoviscous elastohydrodynamics, both films resolved)", ""]
    if rows:
        lines += [
            (
                f"Viscosity law {r0['law']}; alpha per oil from oils.yaml (nominal; band: the ends of its range). "
                f"Sequences traced along St over {r0['st_range'][0]:g}-{r0['st_range'][1]:g} ({r0['n_grid']}-point "
                f"log grid at nominal alpha, {r0['alpha_band_n_grid']} at the band ends; bisection to rtol "
                f"{r0['rtol']:g}); series (model current, closed form, p_gt 5.5e8 Pa) on a 400-point grid. "
                "'in range': over the case's experimental St range. St_c: first St at which the pair is no longer "
                "agglomerated ('–': not within the traced range). " + alpha_provenance(rows)
            ),
            "",
        ]
    head = (
        "case",
        "viscosity cP",
        "exp. St range",
        "experiment",
        "series (in range)",
        "series St_c 1-2 / 2-3",
        "simultaneous (in range)",
        "simult. St_c 1-2 / 2-3",
        "ehd-pv (in range)",
        "ehd-pv (full)",
        "ehd-pv St_c 1-2 / 2-3",
        "alpha band St_c 1-2",
        "alpha band St_c 2-3",
        "flagged",
    )
    cells = []
    for r in rows:
        s = simultaneous.get(r["case"], {})
        nom = r["ehd_pv"]["nominal"]
        cells.append(
            [
                r["label"],
                f"{r['viscosity_cP']:g}",
                f"{r['st_exp_min']:.3g}-{r['st_exp_max']:.3g}",
                _seq(r["experimental"]),
                _seq(r["series"]["in_range"]),
                f"{_g(r['series']['st_c12'])} / {_g(r['series']['st_c23'])}",
                str(s.get("simultaneous_in_range", "–")) or "–",
                f"{_g(_float(s.get('simultaneous_st_c12')))} / {_g(_float(s.get('simultaneous_st_c23')))}",
                _seq(nom["in_range"]) + (f" {GRID_MARK}" if outcome_changes(r) else ""),
                _seq(nom["full"]),
                f"{_g(nom['st_c12'])} {_grid_error(r, '12')} / {_g(nom['st_c23'])} {_grid_error(r, '23')}".replace(
                    "  ", " "
                ),
                _band(r, "12") or "–",
                _band(r, "23") or "–",
                str(r["flagged"]),
            ]
        )
    lines.append(markdown_table(cells, head))
    studied = [r for r in rows if r.get("grid_error")]
    if studied:
        g = studied[0]["grid_error"]["grids"]
        lines += [
            "",
            (
                f"Grid error (cases {', '.join(r['case'] for r in studied)}): St_c bisected to "
                f"{studied[0]['grid_error']['rtol']:g} on {g[0]} / {g[1]} / {g[2]} radial cells per film; "
                f"± the estimated error of the {g[1]}-cell value (Richardson where the sequence is "
                "asymptotic, else the largest difference between grids: an estimate, not a bound). "
                f"{GRID_MARK}: an outcome inside the experimental range changes on refinement."
            ),
        ]
        for r in studied:
            ge = r["grid_error"]
            lines.append("")
            lines.append(
                f"- {r['case']}: St_c,1-2 per grid {', '.join(_g(x) for x in ge['st_c12'])}; St_c,2-3 "
                f"{', '.join(_g(x) for x in ge['st_c23'])}; observed order {_g(ge['st_c12_order'], '.3g')} / "
                f"{_g(ge['st_c23_order'], '.3g')}; outcomes at St "
                f"{', '.join(_g(x, '.3g') for x in ge['stokes'])}: "
                + "; ".join(f"{n} cells {' '.join(o)}" for n, o in zip(g, ge["outcomes"]))
                + (
                    f" (changes at St {', '.join(_g(x, '.3g') for x in ge['outcome_changes'])})"
                    if ge["outcome_changes"]
                    else " (unchanged)"
                )
            )
    return "\n".join(lines) + "\n"


def _float(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _viscosity_pairs(rows: Sequence[Mapping]):
    """(high-viscosity row, low-viscosity row) of cases equal but for the oil (hmu_X against lmu_X)."""
    by = {r["case"]: r for r in rows}
    for name, r in by.items():
        if name.startswith("hmu_") and "lmu_" + name[4:] in by:
            yield r, by["lmu_" + name[4:]]


def claim_13(rows: Sequence[Mapping]) -> Claim:
    """Claim 13 from the ehd-pv rows (nominal alpha): (a) the in-range sequence equals the
    experiment's in every case; (b) St_c,1-2 and St_c,2-3 are lower at the higher viscosity for
    every pair of cases that differ only in the oil. Holds when both hold throughout."""
    numbers, seq_ok = [], 0
    for r in rows:
        got, exp = tuple(r["ehd_pv"]["nominal"]["in_range"]), tuple(r["experimental"])
        seq_ok += got == exp
        changes = outcome_changes(r)
        numbers.append(
            f"{r['case']}: ehd-pv in range {_seq(got)}, experiment {_seq(exp)} "
            f"({'same' if got == exp else 'differs'})"
            + (
                f" {GRID_MARK} outcome changes on grid refinement at St {', '.join(_g(x, '.3g') for x in changes)}"
                if changes
                else ""
            )
        )
    trend_ok = trend_n = 0
    for hi, lo in _viscosity_pairs(rows):
        for pair in ("12", "23"):
            a, b = hi["ehd_pv"]["nominal"][f"st_c{pair}"], lo["ehd_pv"]["nominal"][f"st_c{pair}"]
            good = math.isfinite(a) and math.isfinite(b) and a < b
            trend_ok += good
            trend_n += 1
            numbers.append(
                f"St_c,{pair[0]}-{pair[1]}: {hi['case']} ({hi['viscosity_cP']:g} cP) = {_g(a)} "
                f"{'<' if good else 'not <'} {lo['case']} ({lo['viscosity_cP']:g} cP) = {_g(b)}"
            )
    if not rows:
        verdict = UNDECIDED
    elif seq_ok == len(rows) and trend_n and trend_ok == trend_n:
        verdict = HOLDS
    elif seq_ok == 0 and trend_ok == 0:
        verdict = NOT
    else:
        verdict = PARTLY
    unstable = [r["case"] for r in rows if outcome_changes(r)]
    studied = [r["case"] for r in rows if r.get("grid_error")]
    grid = (
        (
            f"Grid refinement of {len(studied)} cases ({', '.join(studied)}): "
            + (
                f"outcomes in range change on refinement in {', '.join(unstable)} ({GRID_MARK}), so their "
                "sequences are not grid-converged. "
                if unstable
                else "no in-range outcome changes. "
            )
        )
        if studied
        else ""
    )
    explanation = (
        f"In-range sequence equal to the experiment's in {seq_ok} of {len(rows)} cases; St_c lower at "
        f"the higher viscosity in {trend_ok} of {trend_n} comparisons (nominal alpha). " + grid + alpha_provenance(rows)
    )
    return Claim(13, CLAIM13, verdict, numbers, "results/piezoviscous.nc, results/piezoviscous/*.png", explanation)


def claim_absent() -> Claim:
    return Claim(
        13,
        CLAIM13,
        UNDECIDED,
        [],
        "results/piezoviscous.nc",
        "The piezoviscous results are absent: run `snakemake -c2 piezoviscous`.",
    )


def to_dataset(
    rows: Sequence[Mapping],
    two_body: Sequence[Mapping],
    three_body: Sequence[Mapping],
    settings: PiezoviscousStudySettings,
) -> xr.Dataset:
    """The piezoviscous study as one CF dataset: per case and alpha point the traced St_c and
    sequences; two-body e_w and St_c per model; three-body e_w curves. Every variable's
    attributes come from the ``piezoviscous`` table of :mod:`cradle.io.variables`."""
    cases = [r["case"] for r in rows]
    pts = list(ALPHA_POINTS)

    def per_alpha(key):
        return np.array([[r["ehd_pv"].get(p, {}).get(key, math.nan) for p in pts] for r in rows], float)

    def seq_alpha(key):
        return np.array([[_seq(r["ehd_pv"][p][key]) if p in r["ehd_pv"] else "" for p in pts] for r in rows], object)

    data = {
        "st_c12": (("case", "alpha_point"), per_alpha("st_c12")),
        "st_c23": (("case", "alpha_point"), per_alpha("st_c23")),
        "sequence_full": (("case", "alpha_point"), seq_alpha("full")),
        "sequence_in_range": (("case", "alpha_point"), seq_alpha("in_range")),
        "alpha": (("case", "alpha_point"), np.array([[r["alpha_per_Pa"][p] for p in pts] for r in rows])),
        "series_st_c12": ("case", [r["series"]["st_c12"] for r in rows]),
        "series_st_c23": ("case", [r["series"]["st_c23"] for r in rows]),
        "series_sequence_in_range": ("case", np.array([_seq(r["series"]["in_range"]) for r in rows], object)),
        "experimental_sequence": ("case", np.array([_seq(r["experimental"]) for r in rows], object)),
        "st_exp_min": ("case", [r["st_exp_min"] for r in rows]),
        "st_exp_max": ("case", [r["st_exp_max"] for r in rows]),
        "n_collisions": ("case", [r["n_collisions"] for r in rows]),
        "cpu_per_collision": ("case", [r["cpu_per_collision_s"] for r in rows]),
        "flagged": ("case", [r["flagged"] for r in rows]),
        "grid_outcome_changes": ("case", np.array([len(outcome_changes(r)) for r in rows], np.int32)),
        "st_c12_grid_error": (
            "case",
            [float((r.get("grid_error") or {}).get("st_c12_error", math.nan)) for r in rows],
        ),
        "st_c23_grid_error": (
            "case",
            [float((r.get("grid_error") or {}).get("st_c23_error", math.nan)) for r in rows],
        ),
        "alpha_status": ("case", np.array([r.get("alpha_status", "unverified") for r in rows], object)),
    }
    coords = {
        "case": ("case", cases),
        "alpha_point": ("alpha_point", pts),
        "viscosity": ("case", [1e-3 * r["viscosity_cP"] for r in rows]),
    }
    # attributes built per model: the three-body curves and outcomes
    per_model: dict[str, dict] = {}
    if two_body:
        models = list(two_body[0]["models"])
        data["two_body_e_w"] = (
            ("two_body_case", "two_body_model", "two_body_stokes"),
            np.array([[t["e_w"][m] for m in models] for t in two_body]),
        )
        data["two_body_st_c"] = (
            ("two_body_case", "two_body_model"),
            np.array([[t["st_c"][m] for m in models] for t in two_body]),
        )
        data["two_body_st_c_failed"] = (
            ("two_body_case", "two_body_model"),
            np.array([[t.get("st_c_failed", {}).get(m, 0) for m in models] for t in two_body], np.int32),
        )
        data["two_body_ehd_pv_st_c"] = (
            ("two_body_case", "alpha_point"),
            np.array([[t["ehd_pv_st_c_band"].get(p, math.nan) for p in pts] for t in two_body]),
        )
        coords.update(
            two_body_case=("two_body_case", [t["case"] for t in two_body]),
            two_body_model=("two_body_model", models),
            two_body_stokes=("two_body_stokes", two_body[0]["stokes"]),
        )
    if three_body:
        for model in ("ehd-pv", "current"):
            tag = model.replace("-", "_")
            for k in ("e_w12", "e_w23"):
                name = f"three_body_{k}_{tag}"
                data[name] = (("three_body_case", "three_body_stokes"), np.array([t[model][k] for t in three_body]))
                per_model[name] = three_body_curve_attrs(k, model)
            name = f"three_body_outcome_{tag}"
            data[name] = (
                ("three_body_case", "three_body_stokes"),
                np.array([t[model]["outcome"] for t in three_body], object),
            )
            per_model[name] = three_body_outcome_attrs(model)
        coords.update(
            three_body_case=("three_body_case", [t["case"] for t in three_body]),
            three_body_stokes=("three_body_stokes", three_body[0]["stokes"]),
        )
    attrs = {
        "Conventions": CF_CONVENTIONS,
        "title": "model ehd-pv on the Table 2 cases",
        "source": f"cradle {__version__}",
        "history": "cradle.analysis.piezoviscous",
        "law": settings.law,
        "st_min": float(settings.st_range[0]),
        "st_max": float(settings.st_range[1]),
        "n_grid": int(settings.n_grid),
        "alpha_band_n_grid": int(settings.alpha_band_n_grid),
        "rtol": float(settings.rtol),
    }
    sweep_data, sweep_coords = alpha_sweep_variables(rows)
    data.update(sweep_data)
    coords.update(sweep_coords)
    studied = [r["grid_error"] for r in rows if r.get("grid_error")]
    if studied:
        attrs["grid_error_three_body"] = json.dumps(studied, sort_keys=True)
    ds = annotate(xr.Dataset(data, coords=coords, attrs=attrs), "piezoviscous", **per_model)
    two = [t["grid_error"] for t in two_body if t.get("grid_error")]
    return add_grid_error(ds, two) if two else ds

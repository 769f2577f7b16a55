"""The uncertainty study in words: the Table 2 robustness column and claim 11 from its x_0,2-3 bounds."""

from __future__ import annotations

from typing import Any

import numpy as np

from cradle.analysis.uncertainty import case_bands, mask_names
from cradle.errors import CradleInputError
from cradle.physics.constants import P_GT_DEFAULT
from cradle.physics.parameters import OUTCOME_NAMES
from cradle.report.claims import Claim, claim_11
from cradle.report.tables import markdown_table


def box_sequences(ds, case: str) -> dict[str, int]:
    """Outcome sequence -> number of evaluated box points giving it (most frequent first)."""
    d = ds.sel(case=case)
    counts: dict[str, int] = {}
    for seq, kind in zip(d.point_sequence.values, d.point_kind.values):
        if int(kind) >= 0:
            counts[str(seq)] = counts.get(str(seq), 0) + 1
    return dict(sorted(counts.items(), key=lambda kv: -kv[1]))


def robust_and_ambiguous(ds, case: str) -> dict[str, list]:
    """Robust segments [(outcome, St lo, St hi)] and merged ambiguous ranges [(St lo, St hi, outcomes)]."""
    robust, ambiguous = [], []
    for lo, hi, mk in case_bands(ds, case):
        names = mask_names(mk)
        if "+" not in names:
            robust.append((names, lo, hi))
        elif ambiguous and ambiguous[-1][1] == lo:
            prev = ambiguous[-1]
            union = [n for n in OUTCOME_NAMES if n in prev[2] or n in names.split("+")]
            ambiguous[-1] = (prev[0], hi, union)
        else:
            ambiguous.append((lo, hi, names.split("+")))
    return {"robust": robust, "ambiguous": ambiguous}


def robustness_summary(ds, case: str, digits: int = 3) -> str:
    """One Table 2 cell: robust St ranges by outcome, ambiguous ranges with their outcome sets,
    and how many box points keep the nominal sequence."""
    fmt = f"{{:.{digits}g}}"
    ra = robust_and_ambiguous(ds, case)
    rob = ", ".join(f"{n} {fmt.format(lo)}-{fmt.format(hi)}" for n, lo, hi in ra["robust"])
    amb = ", ".join(f"{fmt.format(lo)}-{fmt.format(hi)} {{{'/'.join(s)}}}" for lo, hi, s in ra["ambiguous"])
    d = ds.sel(case=case)
    seqs = box_sequences(ds, case)
    n_same = seqs.get(str(d.nominal_sequence.values), 0)
    return (
        f"robust: {rob or 'none'}; ambiguous: {amb or 'none'}; nominal sequence at "
        f"{n_same}/{sum(seqs.values())} box points"
    )


def table2_robustness(ds) -> dict[str, str]:
    """Case name -> robustness cell for Table 2."""
    return {str(c): robustness_summary(ds, str(c)) for c in ds.case.values}


def table2_robustness_markdown(ds) -> str:
    lines = [
        f"# Table 2 robustness ({ds.attrs.get('study', '')}: model {ds.attrs.get('model')}, closed form, "
        f"nominal p_gt = {float(ds.attrs.get('p_gt_nominal_Pa', P_GT_DEFAULT)):.3g} Pa)",
        "",
        "St ranges (nominal 1-2 Stokes number) over the input box: robust = one outcome everywhere in the box; "
        "ambiguous = the outcomes in braces can all occur. Inputs: " + str(ds.attrs.get("sampling", "")) + ".",
        "",
    ]
    head = (
        "case",
        "experimental",
        "paper predicted",
        "nominal (this model)",
        "robustness over the box",
        "sequences in the box (points)",
    )
    cells = []
    for c in ds.case.values:
        d = ds.sel(case=c)
        cells.append(
            [
                d.case_label.values,
                d.experimental_sequence.values,
                d.paper_predicted_sequence.values,
                d.nominal_sequence.values,
                robustness_summary(ds, str(c)),
                "; ".join(f"{q} ({n})" for q, n in box_sequences(ds, str(c)).items()),
            ]
        )
    lines.append(markdown_table(cells, head))
    return "\n".join(lines) + "\n"


def claim_11_summary(ds) -> dict[str, Any]:
    """Claim 11 (section 2.2): predicted outcomes do not change qualitatively with x_0,2-3 at x_b
    (lower bound) or at its value + 10 um (upper bound), other inputs nominal.

    'Qualitatively' is read as: the same ordered outcome sequence over the study's St range.
    Returns ``{'verdict': 'holds'|'partly'|'does not hold', 'cases': {...}, 'numbers': {...}, 'text': ...}``.
    """
    if "x0_23_bound_sequence" not in ds:
        raise CradleInputError("uncertainty.inputs.x0_23_um", "the study gives x_0,2-3 no range; claim 11 needs it")
    cases = {}
    for c in ds.case.values:
        d = ds.sel(case=c)
        nom = str(d.nominal_sequence.values)
        lo, hi = (str(s) for s in d.x0_23_bound_sequence.values)
        cases[str(c)] = {
            "x0_23_um": [float(d.x0_23_lower) * 1e6, float(d.x0_23_nominal) * 1e6, float(d.x0_23_upper) * 1e6],
            "sequence": {"lower": lo, "nominal": nom, "upper": hi},
            "transitions": {
                "lower": str(d.x0_23_bound_transitions.values[0]),
                "nominal": str(d.nominal_transitions.values),
                "upper": str(d.x0_23_bound_transitions.values[1]),
            },
            "unchanged": lo == nom == hi,
        }
    n_ok = sum(v["unchanged"] for v in cases.values())
    verdict = claim_11(_bound_sequences(cases)).verdict
    changed = [
        f"{c} ({v['sequence']['lower']} | {v['sequence']['nominal']} | {v['sequence']['upper']})"
        for c, v in cases.items()
        if not v["unchanged"]
    ]
    st = tuple(float(x) for x in np.atleast_1d(ds.attrs.get("st_range", [np.nan, np.nan])))
    text = (
        f"Claim 11 {verdict}: the outcome sequence over St {st[0]:g}-{st[-1]:g} is unchanged at both "
        f"x_0,2-3 bounds in {n_ok} of {len(cases)} cases (p_gt = "
        f"{float(ds.attrs.get('p_gt_nominal_Pa', P_GT_DEFAULT)):.3g} Pa, model {ds.attrs.get('model')})"
        + (f"; changed (lower | nominal | upper): {'; '.join(changed)}" if changed else "")
        + "."
    )
    return {"verdict": verdict, "cases": cases, "numbers": {"unchanged": n_ok, "cases": len(cases)}, "text": text}


def _bound_sequences(cases: dict) -> dict:
    """The per-case bound sequences of :func:`claim_11_summary` in the form :func:`claim_11` judges."""
    return {
        c: {
            "nominal": tuple(v["sequence"]["nominal"].split()),
            "x_b": tuple(v["sequence"]["lower"].split()),
            "+10um": tuple(v["sequence"]["upper"].split()),
        }
        for c, v in cases.items()
    }


def claim_11_from_uncertainty(ds) -> Claim:
    """Claim 11 decided from an uncertainty study (results/uncertainty/<study>.nc): the x_0,2-3
    bound sequences of that study (other inputs nominal), judged by :func:`cradle.report.claims.claim_11`."""
    r = claim_11_summary(ds)
    claim = claim_11(_bound_sequences(r["cases"]))
    claim.figure = "computed (cradle.analysis.uncertainty study, results/uncertainty/<study>.nc)"
    claim.explanation = r["text"]
    return claim

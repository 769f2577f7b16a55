"""Calibration: which glass-transition pressures and 2-3 films make the model match the experiments.

For each three-body case, over a plane of the two uncertain inputs of the paper (p_gt, reported
as 4e8-7e8 Pa in section 3.4, and x_0,2-3, uncertain by about 10 um in section 2.2), the model's
outcome sequence *inside the experimental velocity range* of Table 2 is compared with the
observed one (``experimental_outcomes`` in ``config/cases.yaml``). The matching region, its
projection onto p_gt (the p_gt interval of the case) and the p_gt values that fit every case
at once are the result.

Plane (defaults; every bound is a setting): p_gt log-spaced over 1e8-1e9 Pa, plus the reported
range's ends and the paper's 5.5e8 Pa as exact rows; x_0,2-3 on one absolute axis for all
cases, in steps of 1 um from x_b to the largest nominal + 10 um, plus every case's bounds
and nominal value as exact rows. A case's box is x_0,2-3 in [x_b (1 + 1e-6), nominal + 10 um]
(the bound x_b is approached, not reached: a film must be thicker than the roughness); points
outside a case's box are marked, never evaluated. x_excess,2-3 stays as Table 2 gives it (a
case defined by a bridge height recomputes it from eq 8 at each x_0,2-3), as in the
uncertainty study, whose case perturbation and evaluator this module reuses.

Method: for every box point the outcome partition along St (the nominal case's 1-2 Stokes
number, St = v0 / K) over exactly [St(v_min), St(v_max)] is found by the uncertainty study's
k-section (:func:`cradle.analysis.uncertainty.outcome_partitions`): a log grid of ``n_stokes`` speeds,
then every bracket whose ends differ is k-sectioned to ``rtol``, which also finds windows
inside such brackets. A window whose two neighbours agree and that fits inside one grid cell
is not seen; the St grid ratio is stored with the result. p_gt is passed per lane to the
vectorised closed-form series, so the whole p_gt axis costs one model call per x_0,2-3 value
and k-section round. The p_gt interval is read off the grid: an edge lies between the last
matching row and its neighbour (the resolution is stored).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from cradle.analysis.transitions import critical_stokes, grid_sequence
from cradle.analysis.uncertainty import InputRange, ModelEvaluator, outcome_partitions, perturbed_case
from cradle.cf import cf_attrs
from cradle.physics.constants import P_GT_DEFAULT, P_GT_RANGE, X0_23_MEASUREMENT_ERROR
from cradle.physics.models import Model
from cradle.physics.parameters import ThreeBodyCase
from cradle.progress import track
from cradle.solvers.collide import collide

#: Separator of outcomes in a sequence label ("FA-RNC-FS"): CF flag meanings are space-separated words.
SEQ_SEP = "-"
#: Flag value of a point outside a case's box.
OUTSIDE_BOX = -1


@dataclass(frozen=True)
class CalibrationSettings:
    """A validated calibration study (SI units); built from config by
    :func:`cradle.config.calibration.settings_from_config`."""

    model: Model
    cases: tuple[ThreeBodyCase, ...]
    x0_23_ranges: Mapping[str, InputRange]  # case name -> its x_0,2-3 range (lower bound x_b approached)
    p_gt_range: InputRange  # the p_gt plane's bounds, Pa (absolute), log spacing
    p_gt_count: int = 81  # log-spaced rows (the reported range ends and P_GT_DEFAULT are added)
    x0_23_plus: float = X0_23_MEASUREMENT_ERROR  # m above each case's nominal x_0,2-3
    x0_23_step: float = 1e-6  # m
    n_stokes: int = 16
    rtol: float = 1e-3
    k_section: int = 16
    reported_p_gt: tuple[float, float] = P_GT_RANGE
    description: str = ""

    @property
    def p_gt_lower(self) -> float:
        return self.p_gt_range.lower

    @property
    def p_gt_upper(self) -> float:
        return self.p_gt_range.upper

    def spec(self) -> dict[str, Any]:
        return {
            "model": self.model.name,
            "cases": [c.name for c in self.cases],
            "p_gt_Pa": {"lower": self.p_gt_lower, "upper": self.p_gt_upper, "count": self.p_gt_count},
            "x0_23_um": {"lower": "roughness", "plus": self.x0_23_plus * 1e6, "step": self.x0_23_step * 1e6},
            "n_stokes": self.n_stokes,
            "rtol": self.rtol,
            "k_section": self.k_section,
            "reported_p_gt_Pa": list(self.reported_p_gt),
        }


# --------------------------------------------------------------------------- axes and boxes


def _round_um(x):
    """Round SI lengths to 1e-6 um so that equal values from different sums compare equal."""
    return np.round(np.asarray(x, dtype=float) * 1e12) / 1e12


def p_gt_axis(settings: CalibrationSettings) -> np.ndarray:
    """Log rows over [lower, upper] plus the reported range's ends and P_GT_DEFAULT when inside."""
    rows = np.geomspace(settings.p_gt_lower, settings.p_gt_upper, settings.p_gt_count)
    extra = [p for p in (*settings.reported_p_gt, P_GT_DEFAULT) if settings.p_gt_lower <= p <= settings.p_gt_upper]
    return np.unique(np.concatenate([rows, extra]))


def x0_23_axis(settings: CalibrationSettings) -> np.ndarray:
    """One absolute axis for all cases: step multiples inside the union of the boxes, plus every
    case's lower bound, nominal value and upper bound."""
    ranges = settings.x0_23_ranges
    lo = min(r.lower for r in ranges.values())
    hi = max(r.upper for r in ranges.values())
    step = settings.x0_23_step
    k = np.arange(math.ceil(lo / step - 1e-9), math.floor(hi / step + 1e-9) + 1)
    vals = [k * step] + [[r.lower, r.nominal, r.upper] for r in ranges.values()]
    vals = _round_um(np.concatenate([np.ravel(v) for v in vals]))
    return np.unique(vals[(vals >= lo * (1 - 1e-12)) & (vals <= hi * (1 + 1e-12))])


# --------------------------------------------------------------------------- one case


@dataclass
class CaseRegion:
    """The outcome sequence inside the experimental range at every box point of one case."""

    case: ThreeBodyCase
    in_box: np.ndarray  # (n_x,) bool
    sequences: np.ndarray  # (n_x, n_p) object: tuple of outcome names, () outside the box
    n_transitions: np.ndarray  # (n_x, n_p) int, -1 outside the box
    stokes_velocity: float
    st_range: tuple[float, float]
    lanes: int = 0
    calls: int = 0
    capped: int = 0
    max_bracket: float = 0.0
    seconds: float = 0.0

    @property
    def matches(self) -> np.ndarray:
        target = tuple(self.case.experimental_outcomes)
        return np.vectorize(lambda s: s == target, otypes=[bool])(self.sequences) & self.in_box[:, None]


def case_region(case: ThreeBodyCase, settings: CalibrationSettings, x0_23: np.ndarray, p_gt: np.ndarray) -> CaseRegion:
    """Evaluate one case on the (x_0,2-3, p_gt) plane (see the module doc for the method)."""
    t0 = time.perf_counter()
    x_range = settings.x0_23_ranges[case.name]
    p_nom = settings.p_gt_range.nominal
    evaluator = ModelEvaluator(case, settings.model, (x_range, settings.p_gt_range), p_nom)
    x0_23 = np.asarray(x0_23, dtype=float)
    p_gt = np.asarray(p_gt, dtype=float)
    in_box = (x0_23 >= x_range.lower * (1 - 1e-12)) & (x0_23 <= x_range.upper * (1 + 1e-12))
    xs = x0_23[in_box]
    X, P = np.meshgrid(xs, p_gt, indexing="ij")
    theta = np.stack([X.ravel(), P.ravel()], axis=1)
    K = evaluator.stokes_velocity
    v_lo, v_hi = case.velocity_range
    st_lo, st_hi = v_lo / K, v_hi / K
    st_grid = np.geomspace(st_lo, st_hi, settings.n_stokes)
    parts = outcome_partitions(evaluator, theta, st_grid, rtol=settings.rtol, k=settings.k_section)
    seqs = np.empty((x0_23.size, p_gt.size), dtype=object)
    seqs.fill(())
    ntr = np.full((x0_23.size, p_gt.size), -1, np.int16)
    counts = np.bincount(parts.sample, minlength=parts.m)
    rows = np.flatnonzero(in_box)
    for i in range(parts.m):
        r, c = divmod(i, p_gt.size)
        seqs[rows[r], c] = parts.sequence(i)
        ntr[rows[r], c] = counts[i]
    return CaseRegion(
        case=case,
        in_box=in_box,
        sequences=seqs,
        n_transitions=ntr,
        stokes_velocity=K,
        st_range=(st_lo, st_hi),
        lanes=evaluator.lanes,
        calls=evaluator.calls,
        capped=evaluator.capped,
        max_bracket=parts.max_width,
        seconds=time.perf_counter() - t0,
    )


def p_gt_intervals(p_gt: np.ndarray, rows: np.ndarray) -> list[tuple[float, float]]:
    """Maximal runs of True in ``rows`` along the p_gt axis as (first, last) grid values."""
    out = []
    rows = np.asarray(rows, bool)
    k = 0
    while k < rows.size:
        if rows[k]:
            j = k
            while j + 1 < rows.size and rows[j + 1]:
                j += 1
            out.append((float(p_gt[k]), float(p_gt[j])))
            k = j + 1
        else:
            k += 1
    return out


def format_pressure(x: float) -> str:
    """A pressure in Pa, three digits, compact exponent (4e8, 1.58e8)."""
    if not np.isfinite(x):
        return "none"
    return f"{x:.3g}".replace("e+0", "e").replace("e+", "e")


def intervals_text(iv: Sequence[tuple[float, float]], axis: np.ndarray) -> str:
    """Runs of p_gt rows as text; an end at the plane's edge is marked <= / >= (it may go on)."""
    if not iv:
        return "none"
    out = []
    for a, b in iv:
        lo = ("<=" if a == axis[0] else "") + format_pressure(a)
        hi = (">=" if b == axis[-1] else "") + format_pressure(b)
        out.append(lo if a == b else f"{lo} to {hi}")
    return "; ".join(out)


# --------------------------------------------------------------------------- the study


@dataclass(frozen=True)
class CalibrationResult:
    """What :func:`calibration_study` found: each variable as (dims, values), the coordinates,
    the sequence labels the ``sequence_in_range`` codes index and the dataset's attributes.
    :func:`cradle.io.calibration.calibration_dataset` makes it a CF Dataset."""

    variables: dict[str, tuple[tuple[str, ...], Any]]
    coords: dict[str, tuple[str, Any]]
    sequence_labels: tuple[str, ...]
    attrs: dict[str, Any]


def calibration_study(settings: CalibrationSettings) -> CalibrationResult:
    """Every case's matching region on the (p_gt, x_0,2-3) plane
    (:func:`cradle.io.calibration.calibration_dataset`: as a CF Dataset)."""
    t0 = time.perf_counter()
    ranges = settings.x0_23_ranges
    p_gt = p_gt_axis(settings)
    x0 = x0_23_axis(settings)
    regions = [case_region(c, settings, x0, p_gt) for c in track(settings.cases, "calibration", "cases")]
    # sequence labels seen anywhere: CF flag meanings
    labels = sorted(
        {SEQ_SEP.join(s) for r in regions for s in r.sequences[r.in_box].ravel()},
        key=lambda s: (len(s.split(SEQ_SEP)), s),
    )
    code_of = {lab: i for i, lab in enumerate(labels)}
    n_c, n_x, n_p = len(regions), x0.size, p_gt.size
    seq_code = np.full((n_c, n_x, n_p), OUTSIDE_BOX, np.int16)
    matches = np.zeros((n_c, n_x, n_p), np.int8)
    ntr = np.full((n_c, n_x, n_p), -1, np.int16)
    in_box = np.zeros((n_c, n_x), np.int8)
    for ci, r in enumerate(regions):
        in_box[ci] = r.in_box
        for xi in np.flatnonzero(r.in_box):
            seq_code[ci, xi] = [code_of[SEQ_SEP.join(s)] for s in r.sequences[xi]]
        matches[ci] = r.matches
        ntr[ci] = r.n_transitions
    lo_rep, hi_rep = settings.reported_p_gt
    in_reported = (p_gt >= lo_rep * (1 - 1e-12)) & (p_gt <= hi_rep * (1 + 1e-12))
    per_case: dict[str, list] = {
        k: []
        for k in (
            "lower",
            "upper",
            "intervals",
            "lower_nom",
            "upper_nom",
            "intervals_nom",
            "reported",
            "nominal_inputs",
            "st_c12",
            "st_c23",
            "sequences_seen",
        )
    }
    any_row = np.zeros((n_c, n_p), bool)
    nom_row = np.zeros((n_c, n_p), bool)
    for ci, r in enumerate(regions):
        m = matches[ci].astype(bool)
        any_row[ci] = m.any(axis=0)
        xn = int(np.flatnonzero(np.isclose(x0, _round_um(r.case.x0_23), rtol=0, atol=1e-12))[0])
        nom_row[ci] = m[xn]
        for key, row in (("", any_row[ci]), ("_nom", nom_row[ci])):
            iv = p_gt_intervals(p_gt, row)
            per_case["intervals" + key].append(intervals_text(iv, p_gt))
            per_case["lower" + key].append(iv[0][0] if iv else math.nan)
            per_case["upper" + key].append(iv[-1][1] if iv else math.nan)
        per_case["reported"].append(bool(m[:, in_reported].any()))
        pn = int(np.argmin(np.abs(np.log(p_gt / P_GT_DEFAULT))))
        per_case["nominal_inputs"].append(bool(m[xn, pn]))
        # why a case cannot match: its critical St at the lowest p_gt (most rebound) and nominal x_0,2-3
        crit = critical_stokes(
            r.case, settings.model, p_gt=settings.p_gt_lower, st_range=(0.05, 200.0), n_grid=60, rtol=1e-3
        )
        per_case["st_c12"].append(crit["st_c12"])
        per_case["st_c23"].append(crit["st_c23"])
        seen: dict[str, int] = {}
        for s in r.sequences[r.in_box].ravel():
            lab = ", ".join(s)
            seen[lab] = seen.get(lab, 0) + 1
        per_case["sequences_seen"].append(
            "; ".join(f"{k} ({v})" for k, v in sorted(seen.items(), key=lambda kv: -kv[1]))
        )
    all_rows = any_row.all(axis=0)
    all_nom = nom_row.all(axis=0)
    matching_cases = [r.case.name for ci, r in enumerate(regions) if any_row[ci].any()]
    iv_all = p_gt_intervals(p_gt, all_rows)
    iv_all_nom = p_gt_intervals(p_gt, all_nom)
    iv_matching = (
        p_gt_intervals(p_gt, any_row[[ci for ci in range(n_c) if any_row[ci].any()]].all(axis=0))
        if matching_cases
        else []
    )
    case_dim = ("case",)
    variables = {
        "sequence_in_range": (("case", "x0_23", "p_gt"), seq_code),
        "matches": (("case", "x0_23", "p_gt"), matches),
        "n_transitions_in_range": (("case", "x0_23", "p_gt"), ntr),
        "in_box": (("case", "x0_23"), in_box),
        "case_label": (case_dim, np.array([r.case.label or r.case.name for r in regions], object)),
        "experimental_sequence": (
            case_dim,
            np.array([", ".join(r.case.experimental_outcomes) for r in regions], object),
        ),
        "viscosity": (case_dim, np.array([r.case.oil.viscosity for r in regions])),
        "material": (case_dim, np.array([r.case.material.name for r in regions], object)),
        "velocity_min": (case_dim, np.array([r.case.velocity_range[0] for r in regions])),
        "velocity_max": (case_dim, np.array([r.case.velocity_range[1] for r in regions])),
        "stokes_min": (case_dim, np.array([r.st_range[0] for r in regions])),
        "stokes_max": (case_dim, np.array([r.st_range[1] for r in regions])),
        "stokes_velocity": (case_dim, np.array([r.stokes_velocity for r in regions])),
        "x0_23_nominal": (case_dim, np.array([r.case.x0_23 for r in regions])),
        "x0_23_lower": (case_dim, np.array([ranges[r.case.name].lower for r in regions])),
        "x0_23_upper": (case_dim, np.array([ranges[r.case.name].upper for r in regions])),
        "x_excess_23": (case_dim, np.array([r.case.x_excess_23 for r in regions])),
        "matched_points": (case_dim, np.array([int(matches[ci].sum()) for ci in range(n_c)], np.int64)),
        "box_points": (case_dim, np.array([int(in_box[ci].sum()) * n_p for ci in range(n_c)], np.int64)),
        "p_gt_match_lower": (case_dim, np.array(per_case["lower"])),
        "p_gt_match_upper": (case_dim, np.array(per_case["upper"])),
        "p_gt_match_intervals": (case_dim, np.array(per_case["intervals"], object)),
        "p_gt_match_lower_nominal_x0_23": (case_dim, np.array(per_case["lower_nom"])),
        "p_gt_match_upper_nominal_x0_23": (case_dim, np.array(per_case["upper_nom"])),
        "p_gt_match_intervals_nominal_x0_23": (case_dim, np.array(per_case["intervals_nom"], object)),
        "matches_in_reported_range": (case_dim, np.array(per_case["reported"], np.int8)),
        "matches_at_nominal_inputs": (case_dim, np.array(per_case["nominal_inputs"], np.int8)),
        "st_c12_at_p_gt_lower": (case_dim, np.array(per_case["st_c12"])),
        "st_c23_at_p_gt_lower": (case_dim, np.array(per_case["st_c23"])),
        "sequences_seen": (case_dim, np.array(per_case["sequences_seen"], object)),
        "model_lanes": (case_dim, np.array([r.lanes for r in regions], np.int64)),
        "model_calls": (case_dim, np.array([r.calls for r in regions], np.int64)),
        "capped_lanes": (case_dim, np.array([r.capped for r in regions], np.int64)),
        "max_bracket_width": (case_dim, np.array([r.max_bracket for r in regions])),
        "compute_time": (case_dim, np.array([r.seconds for r in regions])),
        "all_cases_match": (("p_gt",), all_rows.astype(np.int8)),
        "all_cases_match_nominal_x0_23": (("p_gt",), all_nom.astype(np.int8)),
    }
    coords = {
        "case": ("case", np.array([r.case.name for r in regions], object)),
        "p_gt": ("p_gt", p_gt),
        "x0_23": ("x0_23", x0),
    }
    ratio = float(np.max(p_gt[1:] / p_gt[:-1])) if p_gt.size > 1 else math.nan
    st_ratio = max(float((r.st_range[1] / r.st_range[0]) ** (1.0 / (settings.n_stokes - 1))) for r in regions)
    answer = "yes" if iv_all else "no"
    attrs = {
        **cf_attrs(
            "cradle calibration: the (p_gt, x_0,2-3) region where the model's in-range outcome sequence "
            "matches the experiments",
            "cradle.analysis.calibration.calibration_study",
        ),
        "references": "Donahue, Hrenya, Davis, Nakagawa, Zelinskaya & Joseph (2010), Stokes' cradle: normal "
        "three-body collisions between wetted particles, J. Fluid Mech.; Table 2, sections 2.2 and 3.4",
        "comment": "matches = 1 where the model's outcome sequence over the experimental striker speeds "
        "(Table 2) equals the observed one; the St partition is exact to rtol (k-section) except for a "
        "window inside one grid cell whose neighbours agree",
        "description": settings.description,
        "model": settings.model.name,
        "solver": "closed_form",
        "calibration_settings": json.dumps(settings.spec(), sort_keys=True),
        "reported_p_gt_lower_Pa": float(lo_rep),
        "reported_p_gt_upper_Pa": float(hi_rep),
        "p_gt_row_ratio": ratio,
        "stokes_grid_ratio": st_ratio,
        "n_stokes": settings.n_stokes,
        "rtol": settings.rtol,
        "k_section": settings.k_section,
        "one_p_gt_for_all_cases": answer,
        "p_gt_for_all_cases": intervals_text(iv_all, p_gt),
        "p_gt_for_all_cases_nominal_x0_23": intervals_text(iv_all_nom, p_gt),
        "cases_with_a_match": " ".join(matching_cases),
        "p_gt_common_to_matching_cases": intervals_text(iv_matching, p_gt),
        "total_compute_time_s": time.perf_counter() - t0,
    }
    return CalibrationResult(variables=variables, coords=coords, sequence_labels=tuple(labels), attrs=attrs)


# --------------------------------------------------------------------------- direct evaluation


def direct_sequence(
    case: ThreeBodyCase, model: Model | str, p_gt: float, x0_23: float, n_speeds: int = 4000
) -> tuple[str, ...]:
    """The in-range outcome sequence at one point from a dense speed grid (no k-section): a check
    of the partition method, through :func:`cradle.solvers.collide.collide`."""
    pc = perturbed_case(case, {"x0_23_um": float(x0_23)})
    v = np.geomspace(*case.velocity_range, n_speeds)
    return grid_sequence(collide(pc, model, v, p_gt=p_gt).outcome_names)


__all__ = [
    "OUTSIDE_BOX",
    "SEQ_SEP",
    "CalibrationSettings",
    "CaseRegion",
    "calibration_study",
    "case_region",
    "direct_sequence",
    "format_pressure",
    "intervals_text",
    "p_gt_axis",
    "p_gt_intervals",
    "x0_23_axis",
]

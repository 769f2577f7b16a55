"""CF metadata of every variable the package writes (``units``, ``long_name``,
``standard_name``, flag attributes): one table per kind of dataset, which every Dataset builder
of :mod:`cradle.io` takes its attributes from, so one quantity is described one way.

``units = "1"``: dimensionless, a flag or a label (CF); SI units otherwise.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cradle.analysis.calibration import OUTSIDE_BOX
from cradle.analysis.uncertainty import OUTCOME_FLAG_MASKS, POINT_KINDS
from cradle.analysis.workprecision import RUN_STATUS_NAMES
from cradle.cf import BOOL_FLAGS, flag_attrs, mask_attrs
from cradle.io.variables_chains import (  # noqa: F401 (the chain tables, re-exported)
    ABSENT,
    CHAIN_CRADLE_VARIABLES,
    CHAIN_PAIR_VARIABLES,
    CHAIN_STRIKER_VARIABLES,
    CHAIN_STUDY_COORDINATES,
    CHAIN_STUDY_FIELDS,
    CHAIN_STUDY_VARIABLES,
    SEARCHED,
    partition_attrs,
)
from cradle.physics.parameters import OUTCOME_NAMES, TWO_BODY_OUTCOMES
from cradle.physics.validity import VALIDITY_FLAGS
from cradle.solvers.base import CRITERION_NAMES, STATUS_NAMES
from cradle.solvers.invariants import INVARIANT_FLAGS, ROUNDOFF

#: a flag is a dimensionless code: what a flag variable written without units gets (cradle.io.provenance)
FLAG_UNITS = {"units": "1"}


#: name -> (dtype, attrs) of the per-lane checks every study dataset carries (cradle.solvers.invariants,
#: cradle.physics.validity).
CHECK_VARIABLES: dict[str, tuple[Any, dict]] = {
    "invariant": (
        np.int8,
        {
            "units": "1",
            "long_name": "invariants the lane's result breaks (e_w outside "
            "[0, e_d] beyond roundoff, outcome inconsistent with e_w, non-finite values, kinetic "
            "energy rising); 0: none",
            **mask_attrs(INVARIANT_FLAGS),
        },
    ),
    "roundoff_clipped": (
        np.int8,
        {
            "units": "1",
            "long_name": f"an e_w within {ROUNDOFF:g} (relative) outside "
            "its bound was clipped onto it (roundoff, counted, not flagged)",
            **BOOL_FLAGS,
        },
    ),
    "outside_validity": (
        np.int8,
        {
            "units": "1",
            "long_name": "checks of the models' assumptions the lane fails "
            "(Re << 1, Ca >> 1, gap << radius: section 3.1; St resolved by the "
            "arithmetic); 0: inside",
            **mask_attrs(VALIDITY_FLAGS),
        },
    ),
    "reynolds": (
        np.float64,
        {
            "units": "1",
            "long_name": "largest Reynolds number rho |v| x0 / mu of the lane's "
            "pairs at their first approach speed (section 3.1, x = x0)",
        },
    ),
    "capillary": (
        np.float64,
        {
            "units": "1",
            "long_name": "smallest capillary number 3 mu a~ v / (sigma x0) of "
            "the lane's pairs at their first approach speed (section 3.1, x = x0)",
        },
    ),
    "gap_ratio": (
        np.float64,
        {"units": "1", "long_name": "largest initial gap over reduced radius x0 / a~ of the lane's pairs"},
    ),
}


#: name -> (dtype, attrs) of the per-lane variables of three-body datasets.
THREE_BODY_VARIABLES: dict[str, tuple[Any, dict]] = {
    "e_w12": (np.float64, {"units": "1", "long_name": "wet restitution coefficient of pair 1-2 (eq 9)"}),
    "e_w23": (np.float64, {"units": "1", "long_name": "wet restitution coefficient of pair 2-3 (eq 10)"}),
    "outcome": (
        np.int8,
        {
            "units": "1",
            "long_name": "three-body outcome (FA: full agglomeration, NC: "
            "Newton's cradle, RNC: reverse Newton's cradle, FS: full separation)",
            **flag_attrs(OUTCOME_NAMES),
        },
    ),
    "n_collisions": (
        np.int32,
        {"units": "1", "long_name": "pair collisions in the series (agglomeration-cascade shortcut excluded)"},
    ),
    "capped": (
        np.int8,
        {
            "units": "1",
            "long_name": "lane stopped at the collision cap max_collisions (outcome is the state at the cap)",
            **BOOL_FLAGS,
        },
    ),
    "shortcut": (
        np.int8,
        {"units": "1", "long_name": "lane ended through the exact agglomeration-cascade shortcut", **BOOL_FLAGS},
    ),
    "first_criterion_12": (
        np.int8,
        {
            "units": "1",
            "long_name": "rebound criterion of the first 1-2 collision (none: agglomerated without rebound)",
            **flag_attrs(CRITERION_NAMES),
        },
    ),
    "first_criterion_23": (
        np.int8,
        {
            "units": "1",
            "long_name": "rebound criterion of the first 2-3 collision (none: agglomerated without rebound)",
            **flag_attrs(CRITERION_NAMES),
        },
    ),
    "solver_status": (
        np.int8,
        {
            "units": "1",
            "long_name": "worst solver status over the lane's pair collisions",
            "standard_name": "status_flag",
            **flag_attrs(STATUS_NAMES),
        },
    ),
    "nfev": (
        np.int64,
        {"units": "1", "long_name": "function evaluations (ode) or Newton iterations (closed form) over the lane"},
    ),
    "marginal": (
        np.int8,
        {
            "units": "1",
            "long_name": "a time integrator decided one of the lane's "
            "collisions within its error of the agglomerate/separate boundary (the "
            "outcome may be misclassified; always 0 for the closed form)",
            **BOOL_FLAGS,
        },
    ),
    "n_rebounds_12": (np.int32, {"units": "1", "long_name": "1-2 collisions that reached a rebound criterion"}),
    "n_rebounds_23": (np.int32, {"units": "1", "long_name": "2-3 collisions that reached a rebound criterion"}),
    **CHECK_VARIABLES,
}
THREE_BODY_FIELDS = tuple(THREE_BODY_VARIABLES)

#: name -> (dtype, attrs) of the per-lane variables of two-body datasets.
TWO_BODY_VARIABLES: dict[str, tuple[Any, dict]] = {
    "e_w": (np.float64, {"units": "1", "long_name": "wet restitution coefficient (separating over approach speed)"}),
    "separating_speed": (np.float64, {"units": "m s-1", "long_name": "relative speed at x_f (0 when agglomerated)"}),
    "outcome": (np.int8, {"units": "1", "long_name": "two-body outcome", **flag_attrs(TWO_BODY_OUTCOMES)}),
    "criterion": (
        np.int8,
        {"units": "1", "long_name": "rebound criterion that started the rebound", **flag_attrs(CRITERION_NAMES)},
    ),
    "immediate": (np.int8, {"units": "1", "long_name": "rebound criterion already held at x0", **BOOL_FLAGS}),
    "rebound_gap": (np.float64, {"units": "m", "long_name": "gap at which rebound began (NaN: no rebound)"}),
    "solver_status": (
        np.int8,
        {"units": "1", "long_name": "solver status", "standard_name": "status_flag", **flag_attrs(STATUS_NAMES)},
    ),
    "nfev": (np.int64, {"units": "1", "long_name": "function evaluations (ode) or Newton iterations (closed form)"}),
    "marginal": (
        np.int8,
        {
            "units": "1",
            "long_name": "a time integrator decided the collision within "
            "its error of the agglomerate/separate boundary (the outcome may be "
            "misclassified; always 0 for the closed form)",
            **BOOL_FLAGS,
        },
    ),
    **CHECK_VARIABLES,
}
TWO_BODY_FIELDS = tuple(TWO_BODY_VARIABLES)

FLAGGED_ATTRS = {
    "units": "1",
    "long_name": "lane flagged: collision cap hit, solver status not ok, a marginal time-integrator "
    "decision, non-finite e_w, a broken invariant, or outside the models' validity",
    "standard_name": "quality_flag",
    "flag_values": np.array([0, 1], np.int8),
    "flag_meanings": "ok flagged",
}

#: attributes of the coordinates of study datasets (the case parameters travel along ``case``)
COORDINATES = {
    "case": {"units": "1", "long_name": "collision case"},
    "case_label": {"units": "1", "long_name": "case label (Table 2 name)"},
    "model": {"units": "1", "long_name": "collision model"},
    "model_description": {"units": "1", "long_name": "what the model assumes"},
    "solver": {"units": "1", "long_name": "two-body solver the model ran with"},
    "p_gt": {"units": "Pa", "long_name": "glass-transition pressure of the oil (absolute)"},
    "x_f23": {"units": "m", "long_name": "final gap x_f,2-3 = x_max,2-3 of the 2-3 film (swept)"},
    "velocity": {"units": "m s-1", "long_name": "striker impact speed v0"},
    "material": {"units": "1", "long_name": "particle material"},
    "oil": {"units": "1", "long_name": "oil"},
    "viscosity": {"units": "Pa s", "long_name": "oil viscosity"},
    "radius": {"units": "m", "long_name": "particle radius"},
    "dry_restitution": {"units": "1", "long_name": "dry restitution coefficient e_d"},
    "x0_12": {"units": "m", "long_name": "initial gap (oil layer thickness) of pair 1-2, x_0,1-2"},
    "x0_23": {"units": "m", "long_name": "initial gap (oil layer thickness) of pair 2-3, x_0,2-3"},
    "x_excess_23": {"units": "m", "long_name": "final 2-3 thickness with the bridge liquid, x_excess,2-3"},
    "x0": {"units": "m", "long_name": "initial gap (oil layer thickness) of the pair"},
    "experimental_v_min": {"units": "m s-1", "long_name": "lowest striker speed of the experiments"},
    "experimental_v_max": {"units": "m s-1", "long_name": "highest striker speed of the experiments"},
    "experimental_outcomes": {
        "units": "1",
        "long_name": "observed outcomes in order of increasing speed (Table 2), comma separated",
    },
    "paper_predicted_outcomes": {
        "units": "1",
        "long_name": "outcomes predicted by the paper's model in order of increasing speed (Table 2), comma separated",
    },
}


def stokes_attrs(kind: str) -> dict:
    """The ``stokes`` variable of a study dataset of ``kind`` (three_body: of the 1-2 pair)."""
    return {
        "units": "1",
        "long_name": "Stokes number St = m~ v0 / (6 pi mu a~^2) of the "
        + ("1-2 pair" if kind == "three_body" else "pair")
        + " at the striker speed (eq 1)",
    }


# ------------------------------------------------------------------ uncertainty study datasets
#: outcome sets as CF flag masks (one bit per outcome)
OUTCOME_SET_FLAGS = {"flag_masks": np.array(OUTCOME_FLAG_MASKS, np.int8), "flag_meanings": " ".join(OUTCOME_NAMES)}

#: name -> attributes of the variables and coordinates of an uncertainty study's dataset
UNCERTAINTY_VARIABLES: dict[str, dict[str, Any]] = {
    "outcome_set": {
        "long_name": "set of outcomes the model gives somewhere in the input box",
        "units": "1",
        **OUTCOME_SET_FLAGS,
    },
    "robust": {
        "long_name": "one outcome over the whole input box",
        "units": "1",
        **flag_attrs(("ambiguous", "robust")),
    },
    "nominal_outcome": {"long_name": "outcome at the nominal inputs", "units": "1", **flag_attrs(OUTCOME_NAMES)},
    "velocity": {"long_name": "striker impact speed v0 = St K_nominal", "units": "m s-1"},
    "segment_st_lower": {"long_name": "lower St of a segment of constant outcome set", "units": "1"},
    "segment_st_upper": {"long_name": "upper St of a segment of constant outcome set", "units": "1"},
    "segment_outcome_set": {
        "long_name": "outcome set of the segment (0: no segment, padding)",
        "units": "1",
        **OUTCOME_SET_FLAGS,
    },
    "experimental_st_lower": {"long_name": "St at the lowest experimental impact speed (Table 2)", "units": "1"},
    "experimental_st_upper": {"long_name": "St at the highest experimental impact speed (Table 2)", "units": "1"},
    "stokes_velocity": {"long_name": "K = 6 pi mu a~^2 / m~ of the nominal 1-2 pair (St = v0 / K)", "units": "m s-1"},
    "compute_time": {"long_name": "wall time of the case's robust-band search", "units": "s"},
    "model_calls": {"long_name": "series-model calls (one per group of box points per round)", "units": "1"},
    "model_lanes": {"long_name": "series-model lanes evaluated", "units": "1"},
    "capped_lanes": {"long_name": "lanes that hit the collision cap (outcome = state at the cap)", "units": "1"},
    "check_added_fraction": {
        "long_name": "fraction of the St axis (log measure) where the Halton check points added an outcome to the grid+refinement band",
        "units": "1",
    },
    "n_points": {"long_name": "box points evaluated (nominal, bounds, grid, refinement, check)", "units": "1"},
    "experimental_sequence": {"long_name": "observed outcome sequence (Table 2)"},
    "paper_predicted_sequence": {"long_name": "outcome sequence predicted in the paper (Table 2)"},
    "nominal_sequence": {"long_name": "outcome sequence over st_range at the nominal inputs"},
    "nominal_transitions": {"long_name": "outcome transitions at the nominal inputs, 'before>after@St'"},
    "case_label": {"long_name": "case label (Table 2)"},
    "point_kind": {
        "long_name": "why the box point was evaluated",
        "units": "1",
        **flag_attrs(("padding", *POINT_KINDS), first=-1),
    },
    "point_sequence": {"long_name": "outcome sequence over st_range at each evaluated box point"},
    "case": {"long_name": "case name (config/cases.yaml)"},
    "stokes": {"long_name": "Stokes number of the nominal 1-2 pair, St = v0/K_nominal (eq 1)", "units": "1"},
    "segment": {"long_name": "segment index", "units": "1"},
    "bound": {"long_name": "which bound of the input range"},
    "point": {"long_name": "box point index", "units": "1"},
}

#: per uncertain input (``{long}``: what it is, ``{units}`` its units): the suffix of the variable
#: name -> its long_name, and whether it carries the input's units
INPUT_VARIABLES: dict[str, tuple[str, bool]] = {
    "lower": ("lower bound of {long}", True),
    "upper": ("upper bound of {long}", True),
    "nominal": ("nominal {long}", True),
    "bound_sequence": ("outcome sequence with {long} at a bound, other inputs nominal", False),
    "bound_transitions": ("transitions 'before>after@St' with {long} at a bound, other inputs nominal", False),
    "point": ("{long} at each evaluated box point", True),
}


def uncertainty_attrs(name: str) -> dict:
    """A fresh copy of the attributes of an uncertainty dataset's variable ``name``."""
    return dict(UNCERTAINTY_VARIABLES[name])


def input_attrs(kind: str, long: str, units: str) -> dict:
    """Attributes of an uncertain input's variable of ``kind`` (a key of :data:`INPUT_VARIABLES`)."""
    text, with_units = INPUT_VARIABLES[kind]
    return {"long_name": text.format(long=long), **({"units": units} if with_units else {})}


#: name -> attributes of the calibration dataset's variables and coordinates
#: (cradle.analysis.calibration; ``sequence_in_range`` gets its flags from :func:`calibration_attrs`).
CALIBRATION_VARIABLES: dict[str, dict[str, Any]] = {
    "sequence_in_range": {
        "long_name": "the model's outcome sequence inside the experimental velocity range (increasing speed)",
        "units": "1",
    },
    "matches": {
        "long_name": "sequence inside the experimental velocity range equals the observed sequence "
        "(0 outside the case's box)",
        "units": "1",
        **BOOL_FLAGS,
    },
    "n_transitions_in_range": {
        "long_name": "outcome changes inside the experimental velocity range (-1: outside the box)",
        "units": "1",
    },
    "in_box": {
        "long_name": "x_0,2-3 lies in the case's range [x_b (1 + 1e-6), nominal + plus]",
        "units": "1",
        **BOOL_FLAGS,
    },
    "case_label": {"long_name": "case label (Table 2)"},
    "experimental_sequence": {"long_name": "observed outcome sequence (Table 2)"},
    "viscosity": {"long_name": "oil viscosity mu", "units": "Pa s"},
    "material": {"long_name": "particle material"},
    "velocity_min": {"long_name": "lowest experimental striker speed (Table 2)", "units": "m s-1"},
    "velocity_max": {"long_name": "highest experimental striker speed (Table 2)", "units": "m s-1"},
    "stokes_min": {"long_name": "St of the 1-2 pair at the lowest experimental speed (eq 1)", "units": "1"},
    "stokes_max": {"long_name": "St of the 1-2 pair at the highest experimental speed (eq 1)", "units": "1"},
    "stokes_velocity": {"long_name": "K = 6 pi mu a~^2 / m~ of the 1-2 pair (St = v0 / K)", "units": "m s-1"},
    "x0_23_nominal": {"long_name": "measured initial 2-3 film thickness x_0,2-3 (Table 2)", "units": "m"},
    "x0_23_lower": {"long_name": "lower end of the case's x_0,2-3 range (roughness x_b approached)", "units": "m"},
    "x0_23_upper": {"long_name": "upper end of the case's x_0,2-3 range (nominal + plus)", "units": "m"},
    "x_excess_23": {"long_name": "final 2-3 film thickness x_excess,2-3 (Table 2; fixed)", "units": "m"},
    "matched_points": {"long_name": "plane points whose in-range sequence matches", "units": "1"},
    "box_points": {"long_name": "plane points inside the case's box", "units": "1"},
    "p_gt_match_lower": {
        "long_name": "lowest p_gt row at which some x_0,2-3 of the box matches (NaN: none)",
        "units": "Pa",
    },
    "p_gt_match_upper": {
        "long_name": "highest p_gt row at which some x_0,2-3 of the box matches (NaN: none)",
        "units": "Pa",
    },
    "p_gt_match_intervals": {
        "long_name": "p_gt rows (Pa) at which some x_0,2-3 of the box matches, as runs 'first-last'"
    },
    "p_gt_match_lower_nominal_x0_23": {
        "long_name": "lowest matching p_gt row at the measured x_0,2-3 (NaN: none)",
        "units": "Pa",
    },
    "p_gt_match_upper_nominal_x0_23": {
        "long_name": "highest matching p_gt row at the measured x_0,2-3 (NaN: none)",
        "units": "Pa",
    },
    "p_gt_match_intervals_nominal_x0_23": {
        "long_name": "matching p_gt rows (Pa) at the measured x_0,2-3, as runs 'first-last'"
    },
    "matches_in_reported_range": {
        "long_name": "some point with p_gt in the reported range (section 3.4) matches",
        "units": "1",
        **BOOL_FLAGS,
    },
    "matches_at_nominal_inputs": {
        "long_name": "the point p_gt = 5.5e8 Pa, measured x_0,2-3 matches",
        "units": "1",
        **BOOL_FLAGS,
    },
    "st_c12_at_p_gt_lower": {
        "long_name": "St_c,1-2 at the lowest p_gt of the plane and the measured x_0,2-3 (NaN: none up to St 200)",
        "units": "1",
    },
    "st_c23_at_p_gt_lower": {
        "long_name": "St_c,2-3 at the lowest p_gt of the plane and the measured x_0,2-3",
        "units": "1",
    },
    "sequences_seen": {"long_name": "in-range sequences over the box with their numbers of points"},
    "model_lanes": {"long_name": "series-model lanes evaluated", "units": "1"},
    "model_calls": {"long_name": "series-model calls", "units": "1"},
    "capped_lanes": {"long_name": "lanes that hit the collision cap (outcome = state at the cap)", "units": "1"},
    "max_bracket_width": {
        "long_name": "largest relative St bracket left by the k-section (> rtol only if its rounds ran out)",
        "units": "1",
    },
    "compute_time": {"long_name": "wall time of the case", "units": "s"},
    "all_cases_match": {
        "long_name": "at this p_gt every case has some matching x_0,2-3 in its box",
        "units": "1",
        **BOOL_FLAGS,
    },
    "all_cases_match_nominal_x0_23": {
        "long_name": "at this p_gt every case matches at its measured x_0,2-3",
        "units": "1",
        **BOOL_FLAGS,
    },
    "case": {"long_name": "three-body case (Table 2)", "units": "1"},
    "p_gt": {"long_name": "glass-transition pressure p_gt (absolute)", "units": "Pa"},
    "x0_23": {"long_name": "initial 2-3 film thickness x_0,2-3", "units": "m"},
}


def calibration_attrs(name: str, sequence_labels: tuple[str, ...] = ()) -> dict[str, Any]:
    """A fresh copy of the attributes of calibration variable ``name``; ``sequence_in_range``
    is a flag whose meanings are the sequence labels the study saw."""
    attrs = dict(CALIBRATION_VARIABLES[name])
    if name == "sequence_in_range":
        attrs["flag_values"] = np.array([OUTSIDE_BOX] + list(range(len(sequence_labels))), np.int16)
        attrs["flag_meanings"] = " ".join(["outside_box", *sequence_labels])
    return attrs


# ------------------------------------------------------------------ regime maps and boundaries
OUTCOME_FLAGS = flag_attrs(OUTCOME_NAMES)
_OUTCOME_OR_NONE = dict(OUTCOME_FLAGS, _FillValue=np.int8(-1))
_TRANSITION = {"units": "1", "long_name": "index of the change along St"}

#: name -> attributes of a regime map's variables (cradle.analysis.regime: the map and the traced rows)
REGIME_MAP_VARIABLES: dict[str, dict[str, Any]] = {
    "outcome": dict(OUTCOME_FLAGS, long_name="three-body outcome"),
    "e_w12": {"units": "1", "long_name": "wet restitution of pair 1-2 (eq 9)"},
    "e_w23": {"units": "1", "long_name": "wet restitution of pair 2-3 (eq 10)"},
    "n_collisions": {"units": "1", "long_name": "pair collisions in the series"},
    "capped": {**flag_attrs(("ended", "capped")), "long_name": "lane reached max_collisions"},
    "solver_status": dict(flag_attrs(STATUS_NAMES), long_name="worst solver status"),
    "stokes": {"units": "1", "long_name": "Stokes number of pair 1-2 (eq 1)"},
    "p_gt": {"units": "Pa", "long_name": "glass-transition pressure (absolute)"},
    "st_c12": {"units": "1", "long_name": "critical St of pair 1-2 (traced, rtol 1e-8)"},
    "st_c23": {"units": "1", "long_name": "critical St of pair 2-3 (traced, rtol 1e-8)"},
    "p_gt_trace": {"units": "Pa", "long_name": "p_gt of the traced rows"},
}

#: name -> attributes of a traced regime-boundaries dataset (one row per swept x_f23 or p_gt)
BOUNDARY_VARIABLES: dict[str, dict[str, Any]] = {
    "stokes_lower": {"units": "1", "long_name": "Stokes number just below the outcome change (eq 1, 1-2 pair)"},
    "stokes_upper": {"units": "1", "long_name": "Stokes number just above the outcome change (eq 1, 1-2 pair)"},
    "outcome_before": dict(_OUTCOME_OR_NONE, long_name="outcome below the change"),
    "outcome_after": dict(_OUTCOME_OR_NONE, long_name="outcome above the change"),
    "outcome_first": dict(OUTCOME_FLAGS, long_name="outcome at st_min"),
    "n_transitions": {"units": "1", "long_name": "number of outcome changes along the row"},
    "x_f23": {"units": "m", "long_name": "final 2-3 film thickness x_f,2-3 (= x_max,2-3)"},
    "p_gt": {"units": "Pa", "long_name": "glass-transition pressure p_gt (absolute)"},
    "transition": _TRANSITION,
}

#: name -> attributes of the critical-St table of three-body cases
CRITICAL_VARIABLES: dict[str, dict[str, Any]] = {
    "st_c12": {"units": "1", "long_name": "critical Stokes number of pair 1-2"},
    "st_c23": {"units": "1", "long_name": "critical Stokes number of pair 2-3"},
    "v_c12": {"units": "m s-1", "long_name": "striker speed at St_c,1-2"},
    "v_c23": {"units": "m s-1", "long_name": "striker speed at St_c,2-3"},
    "outcome_first": dict(OUTCOME_FLAGS, long_name="outcome at st_min"),
    "n_transitions": {"units": "1", "long_name": "number of outcome changes"},
    "transition_stokes": {"units": "1", "long_name": "Stokes number of each outcome change (traced)"},
    "transition_after": dict(_OUTCOME_OR_NONE, long_name="outcome above the change"),
    "case": {"long_name": "case name (Table 2)"},
    "model": {"long_name": "collision model"},
    "viscosity": {"units": "Pa s", "long_name": "oil viscosity"},
    "material": {"long_name": "particle material"},
    "dry_restitution": {"units": "1", "long_name": "dry restitution coefficient e_d"},
    "x0_12": {"units": "m", "long_name": "initial 1-2 film thickness"},
    "x0_23": {"units": "m", "long_name": "initial 2-3 film thickness"},
    "x_excess_23": {"units": "m", "long_name": "excess-liquid 2-3 film thickness"},
    "transition": _TRANSITION,
}

#: name -> attributes of the critical-St table of two-body cases
TWO_BODY_CRITICAL_VARIABLES: dict[str, dict[str, Any]] = {
    "st_c": {"units": "1", "long_name": "critical Stokes number (first rebound)"},
    "case": {"long_name": "two-body case name"},
    "model": {"long_name": "collision model"},
}

# ------------------------------------------------------------------ work-precision datasets
#: the precision reached by a timing (cradle.analysis.timing), stored beside it
_TIMING_PRECISION: dict[str, Any] = {
    "units": "1",
    "long_name": "relative standard error of the timing's mean (sample standard deviation of its runs / "
    "sqrt(runs) / mean); NaN: one run, undecided",
}
#: name -> attributes of a work-precision study's variables (cradle.analysis.workprecision)
WORK_PRECISION_VARIABLES: dict[str, dict[str, Any]] = {
    "error_e_w": {"units": "1", "long_name": "|e_w(ode) - e_w(closed form)| (three-body: max over both pairs)"},
    "error_rebound_gap": {"units": "1", "long_name": "relative error of the gap at which rebound began"},
    "wall_time": {
        "units": "s",
        "long_name": "mean wall time of the timed runs (repeated until timing_precision is met)",
        "ancillary_variables": "wall_time_relative_error n_timed_runs",
    },
    "wall_time_relative_error": _TIMING_PRECISION,
    "nfev": {"units": "1", "long_name": "right-hand-side evaluations"},
    "status": dict(flag_attrs(RUN_STATUS_NAMES), long_name="run status (failures are not ok)"),
    "marginal": {
        **flag_attrs(("resolved", "marginal")),
        "long_name": "agglomerate/separate decision within the integrator's error of the boundary",
    },
    "n_timed_runs": {
        "units": "1",
        "long_name": "timed runs of wall_time (the first included; until the relative standard error of their "
        "mean is at most timing_precision, within timing_min_runs, repeats and budget_s)",
    },
    "reference_e_w": {"units": "1", "long_name": "closed-form e_w (three-body: e_w,1-2)"},
    "reference_e_w23": {"units": "1", "long_name": "closed-form e_w,2-3 (three-body only)"},
    "reference_code": {
        "units": "1",
        "long_name": "closed form: 1 agglomerated / 0 separated (two-body); outcome code (three-body)",
    },
    "closed_form_time_single": {
        "units": "s",
        "long_name": "closed form, one collision per call (mean of the timed runs)",
        "ancillary_variables": "closed_form_time_single_relative_error",
    },
    "closed_form_time_per_lane": {
        "units": "s",
        "long_name": "closed form, vectorised over 10000 lanes, per lane (mean of the timed runs)",
        "ancillary_variables": "closed_form_time_per_lane_relative_error",
    },
    "closed_form_time_single_relative_error": _TIMING_PRECISION,
    "closed_form_time_per_lane_relative_error": _TIMING_PRECISION,
    "closed_form_iterations": {"units": "1", "long_name": "Newton iterations of the closed form (slowest root)"},
    "problem": {"units": "1", "long_name": "problem index"},
    "method": {
        "long_name": "time integrator (scipy.integrate.solve_ivp method; compiled_dopri5: compiled; cvode_bdf, "
        "cvode_adams: SUNDIALS CVODE by scikit-sundae; numbalsoda_lsoda: numbalsoda)"
    },
    "rtol": {"units": "1", "long_name": "relative tolerance (atol = 1e-6 rtol)"},
    "kind": {"long_name": "two_body_12, two_body_23 or three_body"},
    "case": {"long_name": "Table 2 case"},
    "stokes": {"units": "1", "long_name": "Stokes number of the colliding pair (three-body: of pair 1-2, eq 1)"},
    "stokes_critical": {"units": "1", "long_name": "two-body critical St of the pair (closed form)"},
    "stokes_factor": {"units": "1", "long_name": "St / St_c of the pair"},
}

# ------------------------------------------------------------------ chain datasets: cradle.io.variables_chains


# ------------------------------------------------------------------ piezoviscous study datasets
#: name -> attributes of the piezoviscous study's dataset (cradle.report.piezoviscous; the three-body
#: e_w curves and outcomes per model: :func:`three_body_curve_attrs`, :func:`three_body_outcome_attrs`)
PIEZOVISCOUS_VARIABLES: dict[str, dict[str, Any]] = {
    "st_c12": {"units": "1", "long_name": "ehd-pv St_c,1-2"},
    "st_c23": {"units": "1", "long_name": "ehd-pv St_c,2-3"},
    "sequence_full": {"long_name": "ehd-pv outcome sequence, traced St range"},
    "sequence_in_range": {"long_name": "ehd-pv outcome sequence, experimental St range"},
    "alpha": {"units": "Pa-1", "long_name": "pressure-viscosity coefficient"},
    "series_st_c12": {"units": "1", "long_name": "current model St_c,1-2"},
    "series_st_c23": {"units": "1", "long_name": "current model St_c,2-3"},
    "series_sequence_in_range": {"long_name": "current model sequence, experimental St range"},
    "experimental_sequence": {"long_name": "observed outcome sequence (Table 2)"},
    "st_exp_min": {"units": "1", "long_name": "experimental St, lowest"},
    "st_exp_max": {"units": "1", "long_name": "experimental St, highest"},
    "n_collisions": {"units": "1", "long_name": "ehd-pv collisions run"},
    "cpu_per_collision": {"units": "s", "long_name": "CPU time per ehd-pv three-body collision"},
    "flagged": {"units": "1", "long_name": "flagged ehd-pv lanes"},
    "grid_outcome_changes": {
        "units": "1",
        "long_name": "in-range St points whose ehd-pv outcome changes on grid refinement (0 where "
        "unchanged or not studied; see the grid_error_three_body attribute)",
    },
    "st_c12_grid_error": {"units": "1", "long_name": "grid error estimate of the ehd-pv St_c,1-2 (NaN: not studied)"},
    "st_c23_grid_error": {"units": "1", "long_name": "grid error estimate of the ehd-pv St_c,2-3 (NaN: not studied)"},
    "alpha_status": {"long_name": "origin of alpha in oils.yaml (measured, literature_range, unverified)"},
    "case": {"long_name": "Table 2 case"},
    "alpha_point": {"long_name": "point of the oil's alpha range (low end, nominal, high end)"},
    "viscosity": {"units": "Pa s", "long_name": "oil viscosity at atmospheric pressure"},
    "two_body_e_w": {"units": "1", "long_name": "two-body wet restitution coefficient"},
    "two_body_st_c": {"units": "1", "long_name": "two-body critical Stokes number (first rebound)"},
    "two_body_st_c_failed": {
        "units": "1",
        "long_name": "collisions of the two-body St_c search whose "
        "solver failed (counted agglomerated): the St_c is flagged where > 0",
    },
    "two_body_ehd_pv_st_c": {"units": "1", "long_name": "ehd-pv two-body St_c at the alpha points"},
    "two_body_case": {"long_name": "two-body case"},
    "two_body_model": {"long_name": "two-body model"},
    "two_body_stokes": {"units": "1", "long_name": "Stokes number of the two-body e_w curves"},
    "three_body_case": {"long_name": "three-body case of the e_w curves"},
    "three_body_stokes": {"units": "1", "long_name": "Stokes number (1-2 pair) of the e_w curves"},
    # the alpha sweep (cradle.report.piezoviscous_alpha.alpha_sweep_variables)
    "sweep_st_c12": {"units": "1", "long_name": "ehd-pv St_c,1-2, Barus, swept alpha"},
    "sweep_st_c23": {"units": "1", "long_name": "ehd-pv St_c,2-3, Barus, swept alpha"},
    "sweep_sequence_in_range": {"long_name": "ehd-pv sequence in the experimental St range, swept alpha"},
    "sweep_flagged": {"units": "1", "long_name": "flagged lanes of the sweep point"},
    "roelands_st_c12": {"units": "1", "long_name": "ehd-pv St_c,1-2, Roelands, nominal alpha"},
    "roelands_st_c23": {"units": "1", "long_name": "ehd-pv St_c,2-3, Roelands, nominal alpha"},
    "alpha_sweep": {"units": "Pa-1", "long_name": "swept pressure-viscosity coefficient (unverified)"},
}


def three_body_curve_attrs(quantity: str, model: str) -> dict[str, Any]:
    """The three-body e_w curve ``quantity`` (``e_w12``, ``e_w23``) of ``model`` in the piezoviscous dataset."""
    return {"units": "1", "long_name": f"three-body {quantity}, model {model}"}


def three_body_outcome_attrs(model: str) -> dict[str, Any]:
    """The three-body outcome along the e_w curves of ``model`` in the piezoviscous dataset."""
    return {"long_name": f"three-body outcome, model {model}"}


#: kind of dataset -> its table (the ``kind`` of a :class:`cradle.cf.DatasetParts`)
DATASET_VARIABLES: dict[str, dict[str, dict[str, Any]]] = {
    "regime_map": REGIME_MAP_VARIABLES,
    "boundaries": BOUNDARY_VARIABLES,
    "critical": CRITICAL_VARIABLES,
    "two_body_critical": TWO_BODY_CRITICAL_VARIABLES,
    "work_precision": WORK_PRECISION_VARIABLES,
    "chain_cradle": CHAIN_CRADLE_VARIABLES,
    "chain_pairs": CHAIN_PAIR_VARIABLES,
    "chain_striker": CHAIN_STRIKER_VARIABLES,
    "piezoviscous": PIEZOVISCOUS_VARIABLES,
}


def variable_attrs(kind: str, name: str) -> dict[str, Any]:
    """A fresh copy of the attributes of variable or coordinate ``name`` of a dataset of ``kind``."""
    return dict(DATASET_VARIABLES[kind][name])

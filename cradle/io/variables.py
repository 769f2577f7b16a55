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
from cradle.cf import flag_attrs
from cradle.physics.parameters import OUTCOME_NAMES, TWO_BODY_OUTCOMES
from cradle.physics.validity import VALIDITY_FLAGS
from cradle.solvers.base import CRITERION_NAMES, STATUS_NAMES
from cradle.solvers.invariants import INVARIANT_FLAGS, ROUNDOFF

BOOL_FLAGS = flag_attrs(("false", "true"))


def _mask_attrs(names) -> dict:
    """CF ``flag_masks`` (one bit per name) of a bit-field variable."""
    return {
        "flag_masks": np.array([1 << i for i in range(len(names))], np.int8),
        "flag_meanings": " ".join(names),
        "valid_range": np.array([0, (1 << len(names)) - 1], np.int8),
    }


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
            **_mask_attrs(INVARIANT_FLAGS),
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
            **_mask_attrs(VALIDITY_FLAGS),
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

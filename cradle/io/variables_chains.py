"""CF metadata of the chain datasets (``units``, ``long_name``, flag attributes): the chain
studies of the ``chains:`` section and the chain studies of ``studies:``
(:mod:`cradle.io.chain_study`). Part of the one metadata table of :mod:`cradle.io.variables`,
which re-exports every name here.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cradle.cf import BOOL_FLAGS, flag_attrs, mask_attrs
from cradle.physics.validity import VALIDITY_FLAGS
from cradle.solvers.base import CRITERION_NAMES, STATUS_NAMES

# ------------------------------------------------------------------ chain datasets
#: how a contact's St_c search ended (``st_c_searched`` of the chain datasets)
SEARCHED = ("bracketed", "below", "above", "absent")
_CHAIN_STOKES = {
    "units": "1",
    "long_name": "Stokes number of the chain's first contact at the striker speed, m~ v0 / (6 pi mu a~^2)",
}
_CHAIN_SEQUENCE = {"long_name": "partitions along St in order of increasing St (traced)"}
#: the critical St of each contact, in every chain dataset
_CHAIN_CRITICAL: dict[str, dict[str, Any]] = {
    "st_c": {
        "units": "1",
        "long_name": "critical Stokes number of the contact (its own St at the "
        "first striker speed at which it is no longer agglomerated); NaN: undecided or absent",
    },
    "st_c_chain": {"units": "1", "long_name": "the same speed as the chain's St (first contact)"},
    "velocity_c": {"units": "m s-1", "long_name": "striker speed at the contact's critical St"},
    "st_c_searched": {
        "units": "1",
        "long_name": "whether St_c was bracketed, lies below or "
        "above the searched St range, or the chain has no such contact",
        **flag_attrs(SEARCHED),
    },
    "st_c_outside_validity": {
        "units": "1",
        "long_name": "checks of the models' assumptions the chain's lane at the contact's critical speed "
        "fails (any contact; docs/chains.md); 0: inside, St_c undecided or absent",
        **mask_attrs(VALIDITY_FLAGS),
    },
}

#: name -> attributes of a cradle-chain study (chains of n spheres; ``partition``: :func:`partition_attrs`)
CHAIN_CRADLE_VARIABLES: dict[str, dict[str, Any]] = {
    **_CHAIN_CRITICAL,
    "agglomerated": {
        "units": "1",
        "long_name": "contact agglomerated at the end of the series (-1: the chain has no such contact)",
        **flag_attrs(("separated", "agglomerated")),
    },
    "e_w": {
        "units": "1",
        "long_name": "wet restitution of the contact, (v_{i+1} - v_i) / v0; 0 when agglomerated, NaN beyond the chain",
    },
    "last_ball_leaves": {
        "units": "1",
        "long_name": "the last contact is separated (the last ball leaves)",
        **flag_attrs(("no", "yes")),
    },
    "valid": {
        "units": "1",
        "long_name": "finite, energy not risen, momentum conserved, not capped",
        **flag_attrs(("invalid", "valid")),
    },
    "outside_validity": {
        "units": "1",
        "long_name": "checks of the models' assumptions the contact fails at its approach speeds "
        "(section 3.1, docs/chains.md); 0: inside, dry, never approached or beyond the chain",
        **mask_attrs(VALIDITY_FLAGS),
    },
    "sequence": _CHAIN_SEQUENCE,
    "sequence_changes": {"long_name": "St of the chain's first contact at each change of the partition"},
    "stokes": _CHAIN_STOKES,
    "n_bodies": {"units": "1", "long_name": "number of spheres"},
    "contact": {"units": "1", "long_name": "contact index i (between bodies i and i+1)"},
    "radius": {"units": "m", "long_name": "sphere radius"},
    "density": {"units": "kg m-3", "long_name": "sphere density"},
    "material": {"long_name": "sphere material"},
    "contact_label": {"long_name": "contact between bodies i and i+1 (the striker is body 1)"},
    "x0": {"units": "m", "long_name": "initial film thickness x0"},
    "x_excess": {"units": "m", "long_name": "final film thickness with the bridge (eq 8); NaN: no bridge"},
    "contact_dry_restitution": {"units": "1", "long_name": "dry restitution coefficient e_d of the contact"},
    "viscosity": {"units": "Pa s", "long_name": "oil viscosity"},
}

#: name -> attributes of a study of single contacts (sphere-sphere and sphere-wall pairs)
CHAIN_PAIR_VARIABLES: dict[str, dict[str, Any]] = {
    **_CHAIN_CRITICAL,
    "e_w": {"units": "1", "long_name": "wet restitution coefficient"},
    "agglomerated": {"units": "1", "long_name": "agglomerated", **flag_attrs(("separated", "agglomerated"))},
    "outside_validity": {
        "units": "1",
        "long_name": "checks of the models' assumptions the contact fails at its approach speed (section 3.1); 0: inside",
        **mask_attrs(VALIDITY_FLAGS),
    },
    "case": {"long_name": "case"},
    "case_label": {"long_name": "case label"},
    "stokes": {"units": "1", "long_name": "Stokes number of the contact, m~ v0 / (6 pi mu a~^2)"},
    "wall": {"units": "1", "long_name": "the second body is a wall", **flag_attrs(("sphere", "wall"))},
    "radius": {"units": "m", "long_name": "striker radius"},
    "reduced_radius": {"units": "m", "long_name": "reduced radius a~"},
    "reduced_mass": {"units": "kg", "long_name": "reduced mass m~"},
    "x0": {"units": "m", "long_name": "film thickness x0"},
    "viscosity": {"units": "Pa s", "long_name": "oil viscosity"},
    "contact_dry_restitution": {"units": "1", "long_name": "dry restitution coefficient e_d"},
}

#: name -> attributes of a striker-size study (three spheres, the striker's radius swept)
CHAIN_STRIKER_VARIABLES: dict[str, dict[str, Any]] = {
    **_CHAIN_CRITICAL,
    "sequence": _CHAIN_SEQUENCE,
    "stokes": _CHAIN_STOKES,
    "radius_ratio": {"units": "1", "long_name": "striker radius / target radius"},
    "contact": {"units": "1", "long_name": "contact index"},
    "contact_label": {"long_name": "contact"},
    "striker_mass": {"units": "kg", "long_name": "striker mass"},
    "reduced_mass_12": {"units": "kg", "long_name": "reduced mass of contact 1-2"},
    "reduced_radius_12": {"units": "m", "long_name": "reduced radius of contact 1-2"},
    "target_radius": {"units": "m", "long_name": "target radius"},
}


#: absent bodies and contacts (a chain study's cases of different lengths share one ``contact`` and
#: one ``body`` dimension): -1 in integer flags, NaN in numbers, "" in labels
ABSENT = -1
_ABSENT_TEXT = "; -1: the case's chain has no such contact"

#: name -> (dtype, attrs, trailing dimension) of the per-lane variables of a chain study's dataset
#: (dims case, model, p_gt, velocity, then ``contact`` or ``body`` where named; cradle.io.chain_study)
CHAIN_STUDY_VARIABLES: dict[str, tuple[Any, dict, str | None]] = {
    "e_w": (
        np.float64,
        {
            "units": "1",
            "long_name": "wet restitution of the contact, (v_{i+1} - v_i) / v0; 0 when agglomerated; "
            "NaN: the case's chain has no such contact",
        },
        "contact",
    ),
    "agglomerated": (
        np.int8,
        {
            "units": "1",
            "long_name": "contact agglomerated at the end of the series",
            **flag_attrs(("absent", "separated", "agglomerated"), first=ABSENT),
        },
        "contact",
    ),
    "first_criterion": (
        np.int8,
        {
            "units": "1",
            "long_name": "rebound criterion of the contact's first collision (none: agglomerated without rebound)",
            **flag_attrs(("absent", *CRITERION_NAMES), first=ABSENT),
        },
        "contact",
    ),
    "n_rebounds": (
        np.int32,
        {"units": "1", "long_name": "collisions of the contact that reached a rebound criterion" + _ABSENT_TEXT},
        "contact",
    ),
    "final_velocity": (
        np.float64,
        {"units": "m s-1", "long_name": "final velocity of the body (NaN: the case's chain has no such body)"},
        "body",
    ),
    "partition": (
        object,
        {"units": "1", "long_name": "partition of the chain into clusters (12|3: bodies 1 and 2 agglomerated)"},
        None,
    ),
    "n_collisions": (np.int64, {"units": "1", "long_name": "pair collisions in the series"}, None),
    "capped": (
        np.int8,
        {
            "units": "1",
            "long_name": "lane stopped at a collision cap (the partition is the state at the cap; the log says why)",
            **BOOL_FLAGS,
        },
        None,
    ),
    "shortcut": (
        np.int8,
        {"units": "1", "long_name": "lane ended through the exact agglomeration-cascade shortcut", **BOOL_FLAGS},
        None,
    ),
    "solver_status": (
        np.int8,
        {
            "units": "1",
            "long_name": "worst solver status over the lane's pair collisions",
            "standard_name": "status_flag",
            **flag_attrs(STATUS_NAMES),
        },
        None,
    ),
    "nfev": (
        np.int64,
        {"units": "1", "long_name": "function evaluations or Newton iterations over the lane"},
        None,
    ),
    "energy_ratio": (np.float64, {"units": "1", "long_name": "final over initial kinetic energy"}, None),
    "valid": (
        np.int8,
        {
            "units": "1",
            "long_name": "finite, kinetic energy not risen, momentum conserved (but against a wall), "
            "not capped, solver status ok",
            **flag_attrs(("invalid", "valid")),
        },
        None,
    ),
    # the validity checks of each contact (cradle.physics.validity.chain_validity, docs/chains.md)
    "outside_validity": (
        np.int8,
        {
            "units": "1",
            "long_name": "checks of the models' assumptions the contact fails at its approach speeds "
            "(Re << 1 at the largest, Ca >> 1 and St resolved by the arithmetic at the first, "
            "gap << radius: section 3.1); 0: inside, dry, never approached or absent",
            **mask_attrs(VALIDITY_FLAGS),
        },
        "contact",
    ),
    "reynolds": (
        np.float64,
        {
            "units": "1",
            "long_name": "Reynolds number rho |v| x0 / mu of the contact at its largest approach speed "
            "(NaN: dry, never approached or absent)",
        },
        "contact",
    ),
    "capillary": (
        np.float64,
        {
            "units": "1",
            "long_name": "capillary number 3 mu a~ v / (sigma x0) of the contact at its first approach speed "
            "(NaN: dry, never approached or absent)",
        },
        "contact",
    ),
    "gap_ratio": (
        np.float64,
        {
            "units": "1",
            "long_name": "initial gap over reduced radius x0 / a~ of the contact (NaN: dry, never approached or absent)",
        },
        "contact",
    ),
    "approach_speed_first": (
        np.float64,
        {
            "units": "m s-1",
            "long_name": "relative approach speed of the contact's first collision, v_i - v_{i+1} "
            "(a bound for the simultaneous model; NaN: never approached or absent)",
        },
        "contact",
    ),
    "approach_speed_max": (
        np.float64,
        {
            "units": "m s-1",
            "long_name": "largest relative approach speed of the contact's collisions (an upper bound after "
            "the cascade shortcut and for the simultaneous model; NaN: never approached or absent)",
        },
        "contact",
    ),
}
CHAIN_STUDY_FIELDS = tuple(CHAIN_STUDY_VARIABLES)

#: name -> attributes of the other variables and the coordinates of a chain study's dataset
CHAIN_STUDY_COORDINATES: dict[str, dict[str, Any]] = {
    "stokes": {
        "units": "1",
        "long_name": "Stokes number of the contact at the striker speed, m~ v0 / (6 pi mu a~^2) "
        "(inf: a dry contact; NaN: the case's chain has no such contact)",
    },
    "contact": {"units": "1", "long_name": "contact index i (between bodies i and i+1; the striker is body 1)"},
    "body": {"units": "1", "long_name": "body index (the striker is body 1)"},
    "n_bodies": {"units": "1", "long_name": "bodies in the case's chain (a wall included)"},
    "contact_label": {"units": "1", "long_name": "contact between bodies i and i+1 (W: the wall); empty: absent"},
    "body_label": {"units": "1", "long_name": "body label in the partition (W: the wall); empty: absent"},
    "body_material": {"units": "1", "long_name": "material of the body; empty: absent"},
    "body_radius": {"units": "m", "long_name": "radius of the body (inf: a wall; NaN: absent)"},
    "body_density": {"units": "kg m-3", "long_name": "density of the body's material (NaN: absent)"},
    "body_mass": {"units": "kg", "long_name": "mass of the body (inf: a wall; NaN: absent)"},
    "body_wall": {
        "units": "1",
        "long_name": "the body is a wall (infinite radius and mass, immobile)",
        **flag_attrs(("absent", "sphere", "wall"), first=ABSENT),
    },
    "oil": {"units": "1", "long_name": "oil of the contact's film; empty: dry or absent"},
    "viscosity": {"units": "Pa s", "long_name": "oil viscosity of the contact (NaN: dry or absent)"},
    "x0": {"units": "m", "long_name": "initial film thickness x0 of the contact (NaN: dry or absent)"},
    "x_excess": {
        "units": "m",
        "long_name": "final film thickness with the bridge, x_excess (NaN: no bridge, dry or absent)",
    },
    "contact_dry_restitution": {
        "units": "1",
        "long_name": "dry restitution coefficient e_d of the contact (NaN: absent)",
    },
    "reduced_mass": {"units": "kg", "long_name": "reduced mass m~ of the contact (NaN: absent)"},
    "reduced_radius": {"units": "m", "long_name": "reduced radius a~ of the contact (NaN: absent)"},
}


def partition_attrs(labels, n_contacts: int) -> dict[str, Any]:
    """The ``partition`` variable of a cradle-chain study: one flag bit per contact (labels ``"1-2"``, ...)."""
    return {
        "units": "1",
        "long_name": "partition of the chain into clusters: bit c (value 2^c) set where contact "
        "c+1-(c+2) is agglomerated",
        "flag_masks": (1 << np.arange(n_contacts)).astype(np.int16),
        "flag_meanings": " ".join(f"contact_{labels[c]}_agglomerated".replace("-", "_") for c in range(n_contacts)),
    }

"""The uncertainty study as a CF-labelled Dataset (outcome sets as CF flag masks)."""

from __future__ import annotations

import numpy as np

from cradle.analysis.uncertainty import INPUTS, UncertaintyStudy, run_cases
from cradle.cf import cf_attrs
from cradle.io.variables import input_attrs, uncertainty_attrs


def _pad(arrs, fill, dtype):
    n = max([len(a) for a in arrs] + [1])
    out = np.full((len(arrs), n), fill, dtype=dtype)
    for i, a in enumerate(arrs):
        out[i, : len(a)] = a
    return out


def build_dataset(study: UncertaintyStudy, results):
    """The study as a CF-style xarray Dataset (outcome sets as CF flag masks)."""
    import xarray as xr  # noqa: PLC0415

    case_names = [c.name for c, _, _ in results]
    st_out = np.geomspace(study.st_range[0], study.st_range[1], study.n_output)
    masks = np.stack([r.band.mask_at(st_out) for _, r, _ in results]).astype(np.int8)
    nominal = np.stack([r.parts.codes_at(st_out)[0] for _, r, _ in results]).astype(np.int8)
    robust = np.array([[bin(int(v)).count("1") == 1 for v in row] for row in masks], np.int8)
    K = np.array([ev.stokes_velocity for _, _, ev in results])
    seg_lo = _pad([r.band.edges[:-1] for _, r, _ in results], np.nan, float)
    seg_hi = _pad([r.band.edges[1:] for _, r, _ in results], np.nan, float)
    seg_mask = _pad([r.band.masks for _, r, _ in results], 0, np.int8)
    data = {
        "outcome_set": (("case", "stokes"), masks, uncertainty_attrs("outcome_set")),
        "robust": (("case", "stokes"), robust, uncertainty_attrs("robust")),
        "nominal_outcome": (("case", "stokes"), nominal, uncertainty_attrs("nominal_outcome")),
        "velocity": (("case", "stokes"), st_out[None, :] * K[:, None], uncertainty_attrs("velocity")),
        "segment_st_lower": (("case", "segment"), seg_lo, uncertainty_attrs("segment_st_lower")),
        "segment_st_upper": (("case", "segment"), seg_hi, uncertainty_attrs("segment_st_upper")),
        "segment_outcome_set": (("case", "segment"), seg_mask, uncertainty_attrs("segment_outcome_set")),
        "experimental_st_lower": (
            ("case",),
            np.array([r.velocity_range[0] for r, _, _ in results]) / K,
            uncertainty_attrs("experimental_st_lower"),
        ),
        "experimental_st_upper": (
            ("case",),
            np.array([r.velocity_range[1] for r, _, _ in results]) / K,
            uncertainty_attrs("experimental_st_upper"),
        ),
        "stokes_velocity": (("case",), K, uncertainty_attrs("stokes_velocity")),
        "compute_time": (("case",), np.array([r.seconds for _, r, _ in results]), uncertainty_attrs("compute_time")),
        "model_calls": (
            ("case",),
            np.array([r.calls for _, r, _ in results], np.int64),
            uncertainty_attrs("model_calls"),
        ),
        "model_lanes": (
            ("case",),
            np.array([r.evaluations for _, r, _ in results], np.int64),
            uncertainty_attrs("model_lanes"),
        ),
        "capped_lanes": (
            ("case",),
            np.array([ev.capped for _, _, ev in results], np.int64),
            uncertainty_attrs("capped_lanes"),
        ),
        "check_added_fraction": (
            ("case",),
            np.array([r.check_added_fraction for _, r, _ in results]),
            uncertainty_attrs("check_added_fraction"),
        ),
        "n_points": (("case",), np.array([r.parts.m for _, r, _ in results], np.int64), uncertainty_attrs("n_points")),
        "experimental_sequence": (
            ("case",),
            np.array([" ".join(c.experimental_outcomes) for c, _, _ in results], object),
            uncertainty_attrs("experimental_sequence"),
        ),
        "paper_predicted_sequence": (
            ("case",),
            np.array([" ".join(c.paper_predicted_outcomes) for c, _, _ in results], object),
            uncertainty_attrs("paper_predicted_sequence"),
        ),
        "nominal_sequence": (
            ("case",),
            np.array([" ".join(r.parts.sequence(0)) for _, r, _ in results], object),
            uncertainty_attrs("nominal_sequence"),
        ),
        "nominal_transitions": (
            ("case",),
            np.array([r.parts.transitions_text(0) for _, r, _ in results], object),
            uncertainty_attrs("nominal_transitions"),
        ),
        "case_label": (
            ("case",),
            np.array([c.label or c.name for c, _, _ in results], object),
            uncertainty_attrs("case_label"),
        ),
    }
    # per-input bounds and one-at-a-time sequences; samples
    all_keys = [k for k in INPUTS if any(k in [r.key for r in study.ranges[c]] for c in case_names)]
    bounds = np.array(["lower", "upper"], object)
    for key in all_keys:
        name, factor, units, long = INPUTS[key]
        lo = np.full(len(results), np.nan)
        hi = np.full(len(results), np.nan)
        nom = np.full(len(results), np.nan)
        seq = np.full((len(results), 2), "", object)
        trn = np.full((len(results), 2), "", object)
        samp = []
        for ci, (c, r, _) in enumerate(results):
            rs = study.ranges[c.name]
            keys = [x.key for x in rs]
            if key in keys:
                j = keys.index(key)
                lo[ci], hi[ci], nom[ci] = rs[j].lower, rs[j].upper, rs[j].nominal
                for b in range(2):
                    pt = 1 + 2 * j + b
                    seq[ci, b] = " ".join(r.parts.sequence(pt))
                    trn[ci, b] = r.parts.transitions_text(pt)
                samp.append(r.parts.theta[:, j])
            else:
                samp.append(np.full(r.parts.m, np.nan))
        data[f"{name}_lower"] = (("case",), lo, input_attrs("lower", long, units))
        data[f"{name}_upper"] = (("case",), hi, input_attrs("upper", long, units))
        data[f"{name}_nominal"] = (("case",), nom, input_attrs("nominal", long, units))
        data[f"{name}_bound_sequence"] = (("case", "bound"), seq, input_attrs("bound_sequence", long, units))
        data[f"{name}_bound_transitions"] = (("case", "bound"), trn, input_attrs("bound_transitions", long, units))
        data[f"point_{name}"] = (("case", "point"), _pad(samp, np.nan, float), input_attrs("point", long, units))
    data["point_kind"] = (
        ("case", "point"),
        _pad([r.kind for _, r, _ in results], -1, np.int8),
        uncertainty_attrs("point_kind"),
    )
    data["point_sequence"] = (
        ("case", "point"),
        _pad(
            [np.array([" ".join(r.parts.sequence(i)) for i in range(r.parts.m)], object) for _, r, _ in results],
            "",
            object,
        ),
        uncertainty_attrs("point_sequence"),
    )
    ds = xr.Dataset(
        {k: xr.Variable(dims, np.asarray(v), attrs) for k, (dims, v, attrs) in data.items()},
        coords={
            "case": ("case", np.array(case_names, object), uncertainty_attrs("case")),
            "stokes": ("stokes", st_out, uncertainty_attrs("stokes")),
            "segment": ("segment", np.arange(seg_mask.shape[1]), uncertainty_attrs("segment")),
            "bound": ("bound", bounds, uncertainty_attrs("bound")),
            "point": ("point", np.arange(data["point_kind"][1].shape[1]), uncertainty_attrs("point")),
        },
    )
    per_case = {
        c.name: ", ".join(
            f"{r.key} in [{r.lower / INPUTS[r.key][1]:.6g}, {r.upper / INPUTS[r.key][1]:.6g}]"
            f" ({r.samples} {r.spacing} samples)"
            for r in study.ranges[c.name]
        )
        for c, _, _ in results
    }
    spacing_txt = "; ".join(f"{n}: {t}" for n, t in per_case.items())
    ds.attrs.update(
        {
            **cf_attrs(
                f"Uncertainty of the regime map, study {study.name}",
                "cradle.io.uncertainty.uncertainty_dataset",
                study.name,
            ),
            "study": study.name,
            "model": study.model.name,
            "solver": "closed_form",
            "p_gt_nominal_Pa": study.p_gt_nominal,
            "st_range": np.array(study.st_range),
            "n_stokes": study.n_stokes,
            "rtol": study.rtol,
            "k_section": study.k_section,
            "refine_levels": study.refine_levels,
            "n_check": study.n_check,
            "sampling": spacing_txt,
            "method": "tensor grid incl. corners and edges + nominal + one-at-a-time bounds; exact outcome "
            "partition in St per point (log grid + k-section); band = union; compass-search "
            "refinement of every band edge; Halton check points (see cradle.analysis.uncertainty docstring)",
            "notes": " | ".join(n for _, r, _ in results for n in r.notes) or "none",
            "total_compute_time_s": float(sum(r.seconds for _, r, _ in results)),
        }
    )
    return ds


def uncertainty_dataset(study, progress=None):
    """Run an uncertainty study (:func:`cradle.analysis.uncertainty.run_cases`) as a Dataset."""
    return build_dataset(study, run_cases(study, progress=progress))

"""The uncertainty study as a CF-labelled Dataset (outcome sets as CF flag masks)."""

from __future__ import annotations

import numpy as np

from cradle.analysis.uncertainty import INPUTS, OUTCOME_FLAG_MASKS, POINT_KINDS, UncertaintyStudy, run_cases
from cradle.cf import cf_attrs, flag_attrs
from cradle.physics.parameters import OUTCOME_NAMES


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
    mask_attrs = {
        "flag_masks": np.array(OUTCOME_FLAG_MASKS, np.int8),
        "flag_meanings": " ".join(OUTCOME_NAMES),
    }
    masks = np.stack([r.band.mask_at(st_out) for _, r, _ in results]).astype(np.int8)
    nominal = np.stack([r.parts.codes_at(st_out)[0] for _, r, _ in results]).astype(np.int8)
    robust = np.array([[bin(int(v)).count("1") == 1 for v in row] for row in masks], np.int8)
    K = np.array([ev.stokes_velocity for _, _, ev in results])
    seg_lo = _pad([r.band.edges[:-1] for _, r, _ in results], np.nan, float)
    seg_hi = _pad([r.band.edges[1:] for _, r, _ in results], np.nan, float)
    seg_mask = _pad([r.band.masks for _, r, _ in results], 0, np.int8)
    data = {
        "outcome_set": (("case", "stokes"), masks, {
            "long_name": "set of outcomes the model gives somewhere in the input box", "units": "1",
            **mask_attrs}),
        "robust": (("case", "stokes"), robust, {
            "long_name": "one outcome over the whole input box", "units": "1",
            **flag_attrs(("ambiguous", "robust"))}),
        "nominal_outcome": (("case", "stokes"), nominal, {
            "long_name": "outcome at the nominal inputs", "units": "1",
            **flag_attrs(OUTCOME_NAMES)}),
        "velocity": (("case", "stokes"), st_out[None, :] * K[:, None], {
            "long_name": "striker impact speed v0 = St K_nominal", "units": "m s-1"}),
        "segment_st_lower": (("case", "segment"), seg_lo, {
            "long_name": "lower St of a segment of constant outcome set", "units": "1"}),
        "segment_st_upper": (("case", "segment"), seg_hi, {
            "long_name": "upper St of a segment of constant outcome set", "units": "1"}),
        "segment_outcome_set": (("case", "segment"), seg_mask, {
            "long_name": "outcome set of the segment (0: no segment, padding)", "units": "1", **mask_attrs}),
        "experimental_st_lower": (("case",), np.array([r.velocity_range[0] for r, _, _ in results]) / K, {
            "long_name": "St at the lowest experimental impact speed (Table 2)", "units": "1"}),
        "experimental_st_upper": (("case",), np.array([r.velocity_range[1] for r, _, _ in results]) / K, {
            "long_name": "St at the highest experimental impact speed (Table 2)", "units": "1"}),
        "stokes_velocity": (("case",), K, {
            "long_name": "K = 6 pi mu a~^2 / m~ of the nominal 1-2 pair (St = v0 / K)", "units": "m s-1"}),
        "compute_time": (("case",), np.array([r.seconds for _, r, _ in results]), {
            "long_name": "wall time of the case's robust-band search", "units": "s"}),
        "model_calls": (("case",), np.array([r.calls for _, r, _ in results], np.int64), {
            "long_name": "series-model calls (one per group of box points per round)", "units": "1"}),
        "model_lanes": (("case",), np.array([r.evaluations for _, r, _ in results], np.int64), {
            "long_name": "series-model lanes evaluated", "units": "1"}),
        "capped_lanes": (("case",), np.array([ev.capped for _, _, ev in results], np.int64), {
            "long_name": "lanes that hit the collision cap (outcome = state at the cap)", "units": "1"}),
        "check_added_fraction": (("case",), np.array([r.check_added_fraction for _, r, _ in results]), {
            "long_name": "fraction of the St axis (log measure) where the Halton check points added "
            "an outcome to the grid+refinement band", "units": "1"}),
        "n_points": (("case",), np.array([r.parts.m for _, r, _ in results], np.int64), {
            "long_name": "box points evaluated (nominal, bounds, grid, refinement, check)", "units": "1"}),
        "experimental_sequence": (("case",), np.array([" ".join(c.experimental_outcomes) for c, _, _ in results], object), {
            "long_name": "observed outcome sequence (Table 2)"}),
        "paper_predicted_sequence": (("case",), np.array([" ".join(c.paper_predicted_outcomes) for c, _, _ in results], object), {
            "long_name": "outcome sequence predicted in the paper (Table 2)"}),
        "nominal_sequence": (("case",), np.array([" ".join(r.parts.sequence(0)) for _, r, _ in results], object), {
            "long_name": "outcome sequence over st_range at the nominal inputs"}),
        "nominal_transitions": (("case",), np.array([r.parts.transitions_text(0) for _, r, _ in results], object), {
            "long_name": "outcome transitions at the nominal inputs, 'before>after@St'"}),
        "case_label": (("case",), np.array([c.label or c.name for c, _, _ in results], object), {
            "long_name": "case label (Table 2)"}),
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
        data[f"{name}_lower"] = (("case",), lo, {"long_name": f"lower bound of {long}", "units": units})
        data[f"{name}_upper"] = (("case",), hi, {"long_name": f"upper bound of {long}", "units": units})
        data[f"{name}_nominal"] = (("case",), nom, {"long_name": f"nominal {long}", "units": units})
        data[f"{name}_bound_sequence"] = (("case", "bound"), seq, {
            "long_name": f"outcome sequence with {long} at a bound, other inputs nominal"})
        data[f"{name}_bound_transitions"] = (("case", "bound"), trn, {
            "long_name": f"transitions 'before>after@St' with {long} at a bound, other inputs nominal"})
        data[f"point_{name}"] = (("case", "point"), _pad(samp, np.nan, float), {
            "long_name": f"{long} at each evaluated box point", "units": units})
    data["point_kind"] = (("case", "point"), _pad([r.kind for _, r, _ in results], -1, np.int8), {
        "long_name": "why the box point was evaluated", "units": "1",
        **flag_attrs(("padding", *POINT_KINDS), first=-1)})
    data["point_sequence"] = (("case", "point"), _pad(
        [np.array([" ".join(r.parts.sequence(i)) for i in range(r.parts.m)], object) for _, r, _ in results], "", object), {
        "long_name": "outcome sequence over st_range at each evaluated box point"})
    ds = xr.Dataset(
        {k: xr.Variable(dims, np.asarray(v), attrs) for k, (dims, v, attrs) in data.items()},
        coords={
            "case": ("case", np.array(case_names, object), {"long_name": "case name (config/cases.yaml)"}),
            "stokes": ("stokes", st_out, {"long_name": "Stokes number of the nominal 1-2 pair, St = v0/K_nominal (eq 1)", "units": "1"}),
            "segment": ("segment", np.arange(seg_mask.shape[1]), {"long_name": "segment index", "units": "1"}),
            "bound": ("bound", bounds, {"long_name": "which bound of the input range"}),
            "point": ("point", np.arange(data["point_kind"][1].shape[1]), {"long_name": "box point index", "units": "1"}),
        },
    )
    per_case = {c.name: ", ".join(f"{r.key} in [{r.lower / INPUTS[r.key][1]:.6g}, {r.upper / INPUTS[r.key][1]:.6g}]"
                                  f" ({r.samples} {r.spacing} samples)" for r in study.ranges[c.name])
                for c, _, _ in results}
    spacing_txt = "; ".join(f"{n}: {t}" for n, t in per_case.items())
    ds.attrs.update({
        **cf_attrs(f"Uncertainty of the regime map, study {study.name}", "cradle.io.uncertainty.uncertainty_dataset",
                   study.name),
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
    })
    return ds


def uncertainty_dataset(study, progress=None):
    """Run an uncertainty study (:func:`cradle.analysis.uncertainty.run_cases`) as a Dataset."""
    return build_dataset(study, run_cases(study, progress=progress))

"""Chains in words and tables: a case's summary, result rows, the chain study's tables."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from cradle.analysis.chains import outside_stokes
from cradle.io.chains import SEARCHED
from cradle.physics.chain import ChainCase
from cradle.physics.validity import ValidityThresholds, describe
from cradle.report.tables import markdown_table
from cradle.solvers.base import CRITERION_NAMES, STATUS_NAMES
from cradle.solvers.chain_series import ChainResult


def chain_summary(case: ChainCase) -> str:
    """One line: the bodies and each contact's film and e_d."""
    bodies = ",".join("wall" if b.wall else f"{b.radius * 1e3:g}mm" for b in case.bodies)
    parts = []
    for lab, con in zip(case.contact_labels, case.contacts):
        if con.dry:
            parts.append(f"{lab} dry e_d={con.dry_restitution:g}")
        else:
            bridge = f"/{con.x_excess * 1e6:.6g}" if con.bridge else ""
            parts.append(f"{lab} {con.x0 * 1e6:g}{bridge} {con.oil.viscosity * 1e3:g}cP e_d={con.dry_restitution:g}")
    return f"{len(case.bodies)} ({bodies})  " + "; ".join(parts)


def chain_rows(case: ChainCase, res: ChainResult, p_gt) -> list[dict]:
    """One JSON-ready row per striker speed (the output of ``cradle collide`` on a chain)."""
    rows = []
    names = res.outcome_names
    parts = res.partitions
    for i in range(res.velocity.size):
        rows.append(
            dict(
                case=case.name,
                model=res.model,
                solver=res.solver,
                velocity=float(res.velocity[i]),
                p_gt=float(p_gt) if not hasattr(p_gt, "__len__") else float(p_gt[i]),
                contact=list(res.contact_labels),
                stokes=[_num(s) for s in res.stokes[i]],
                e_w=[float(e) for e in res.e_w[i]],
                agglomerated=[bool(a) for a in res.agglomerated[i]],
                partition=parts[i],
                outcome=names[i],
                final_velocities=[float(v) for v in res.final_velocities[i]],
                first_criterion=[CRITERION_NAMES[c] for c in res.first_criterion[i]],
                n_collisions=int(res.n_collisions[i]),
                capped=bool(res.capped[i]),
                shortcut=bool(res.shortcut[i]),
                energy_ratio=float(res.energy_ratio[i]),
                valid=bool(res.valid[i]),
                status=STATUS_NAMES[res.solver_status[i]],
                **_validity_row(res.diagnostics, i),
            )
        )
    return rows


def _validity_row(diagnostics: dict, i: int) -> dict:
    """Lane i's validity checks per contact (cradle.solvers.collide.chain_case_validity): the
    checks each contact fails ("" none), its Re and Ca (None: dry or never approached)."""
    if "outside_validity" not in diagnostics:
        return {}
    return dict(
        outside_validity=[describe(b) for b in diagnostics["outside_validity"][i]],
        reynolds=[_num(x) for x in diagnostics["reynolds"][i]],
        capillary=[_num(x) for x in diagnostics["capillary"][i]],
        approach_speed_first=[_num(x) for x in diagnostics["approach_speed_first"][i]],
        approach_speed_max=[_num(x) for x in diagnostics["approach_speed_max"][i]],
    )


def _num(x) -> float | None:
    x = float(x)
    return None if not math.isfinite(x) else x


def _st(x: float, searched: int | None = None) -> str:
    if math.isfinite(x):
        return f"{x:.4g}"
    return "undecided" + (f" ({SEARCHED[searched]} the searched range)" if searched is not None else "")


def last_ball_verdict(ds: xr.Dataset, i: int) -> tuple[bool | None, float]:
    """Whether, on the chain of row ``i``, the last ball leaves at every St of the grid at and above
    its contact's St_c (None: St_c undecided), and that St_c as the chain's St."""
    n = int(ds["n_bodies"].values[i])
    st_c = float(ds["st_c_chain"].values[i, n - 2])
    if not math.isfinite(st_c):
        return None, st_c
    st = ds["stokes"].values
    leaves = ds["last_ball_leaves"].values[i].astype(bool)
    above = st >= st_c * (1 + 1e-9)
    return bool(np.all(leaves[above]) and not np.any(leaves[st < st_c * (1 - 1e-9)])), st_c


class _Marks:
    """Footnote marks of the St_c outside the models' validity: one mark per distinct set of failed
    checks (the bits of ``st_c_outside_validity``, named by :func:`cradle.physics.validity.describe`)."""

    SYMBOLS = ("†", "‡", "§", "¶", "‖")

    def __init__(self, thresholds: ValidityThresholds | None = None) -> None:
        self.used: dict[int, str] = {}
        # the thresholds the flags were judged against (from the dataset); None: not stored
        self.thresholds = thresholds

    def __call__(self, bits) -> str:
        bits = int(bits)
        if not bits:
            return ""
        if bits not in self.used:
            k = len(self.used)
            self.used[bits] = self.SYMBOLS[k % len(self.SYMBOLS)] * (1 + k // len(self.SYMBOLS))
        return " " + self.used[bits]

    def footnotes(self) -> str:
        """The footnotes of the marks used, each its own paragraph after the table ("" if none)."""
        notes = [
            f"{mark} Outside the models' validity: the chain's lane at this critical speed fails the "
            f"{describe(bits, self.thresholds)} check{'s' if ',' in describe(bits) else ''} (section 3.1, "
            "thresholds of the config's `validity:`); the transition lies beyond the models' assumptions."
            for bits, mark in self.used.items()
        ]
        return "".join("\n\n" + n for n in notes)


def _st_marked(x: float, searched: int | None, bits, marks: _Marks) -> str:
    return _st(x, searched) + (marks(bits) if math.isfinite(x) else "")


def _st_c_bits(ds: xr.Dataset) -> np.ndarray:
    """``st_c_outside_validity`` (0 where the dataset has none: nothing is known to be outside)."""
    if "st_c_outside_validity" in ds:
        return ds["st_c_outside_validity"].values.astype(int)
    return np.zeros(ds["st_c"].shape, int)


def _runs_text(runs: list[tuple[float, float, int]], st_max: float) -> str:
    if not runs:
        return "none"
    return "; ".join(
        (f"St >= {lo:.4g}" if hi >= st_max else f"St {lo:.4g} – {hi:.4g}") + f" ({describe(b)})" for lo, hi, b in runs
    )


def cradle_table_markdown(ds: xr.Dataset) -> str:
    """Per chain length: St_c of the striker's contact, the interior contacts and the last contact
    (each its own St; marked where the lane at that St_c is outside the models' validity, with a
    footnote naming the failed checks), the partition sequence along St, whether the last ball
    always leaves, and the St of the grid whose lanes are outside validity."""
    rows = []
    marks = _Marks(ValidityThresholds.from_attrs(ds.attrs))
    st_grid = ds["stokes"].values
    sr = (float(st_grid[0]), float(st_grid[-1]))
    bits = _st_c_bits(ds)
    lanes = ds["outside_validity"].values if "outside_validity" in ds else None
    for i, n in enumerate(ds["n_bodies"].values):
        st = ds["st_c"].values[i]
        fl = ds["st_c_searched"].values[i]
        inner, inner_bits = st[1 : n - 2], bits[i, 1 : n - 2]
        flagged = inner_bits[inner_bits != 0]
        inner_txt = (
            "–"
            if inner.size == 0
            else (
                f"{np.nanmin(inner):.4g} – {np.nanmax(inner):.4g}"
                + ("".join(marks(b) for b in sorted(set(flagged.tolist()))))
                + (f" ({flagged.size} of {inner.size})" if 0 < flagged.size < inner.size else "")
                if np.all(np.isfinite(inner))
                else "undecided"
            )
        )
        verdict, _ = last_ball_verdict(ds, i)
        row = [
            str(n),
            _st_marked(st[0], fl[0], bits[i, 0], marks),
            inner_txt,
            _st_marked(st[n - 2], fl[n - 2], bits[i, n - 2], marks),
            str(ds["sequence"].values[i]),
            "undecided" if verdict is None else ("yes" if verdict else "no"),
        ]
        if lanes is not None:
            row.append(_runs_text(outside_stokes(st_grid, lanes[i, :, : n - 1]), sr[1]))
        rows.append(row)
    cols = [
        "N",
        "St_c,1-2",
        "St_c interior contacts (min – max)",
        "St_c last contact",
        "partitions along St",
        f"last ball leaves at every St >= its St_c (St {sr[0]:g} – {sr[1]:g})",
    ] + (["lanes outside the models' validity (St of contact 1-2, failed checks)"] if lanes is not None else [])
    return markdown_table(rows, cols) + marks.footnotes()


def wall_table_markdown(ds: xr.Dataset) -> str:
    """Per single-contact case: m~, a~, St_c (marked where outside the models' validity) and its
    speed, and the St of the grid whose lanes are outside validity."""
    marks = _Marks(ValidityThresholds.from_attrs(ds.attrs))
    bits = _st_c_bits(ds)
    st_grid = ds["stokes"].values
    lanes = ds["outside_validity"].values if "outside_validity" in ds else None
    rows = [
        [
            str(ds["case"].values[i]),
            "wall" if ds["wall"].values[i] else "like sphere",
            f"{ds['reduced_mass'].values[i]:.4g}",
            f"{ds['reduced_radius'].values[i] * 1e3:.4g}",
            _st_marked(float(ds["st_c"].values[i]), int(ds["st_c_searched"].values[i]), bits[i], marks),
            _st(float(ds["velocity_c"].values[i])),
        ]
        + ([_runs_text(outside_stokes(st_grid, lanes[i]), float(st_grid[-1]))] if lanes is not None else [])
        for i in range(ds.sizes["case"])
    ]
    cols = ["case", "target", "m~ / kg", "a~ / mm", "St_c (own St)", "v0 at St_c / (m/s)"]
    if lanes is not None:
        cols.append("lanes outside the models' validity (own St, failed checks)")
    return markdown_table(rows, cols) + marks.footnotes()


def striker_table_markdown(ds: xr.Dataset) -> str:
    rows = []
    marks = _Marks(ValidityThresholds.from_attrs(ds.attrs))
    bits = _st_c_bits(ds)
    for i, r in enumerate(ds["radius_ratio"].values):
        st, fl = ds["st_c"].values[i], ds["st_c_searched"].values[i]
        rows.append(
            [
                f"{r:g}",
                _st_marked(st[0], fl[0], bits[i, 0], marks),
                _st_marked(st[1], fl[1], bits[i, 1], marks),
                _st_marked(float(ds["st_c_chain"].values[i, 1]), None, bits[i, 1], marks),
                str(ds["sequence"].values[i]),
            ]
        )
    return (
        markdown_table(
            rows,
            [
                "striker radius / target radius",
                "St_c,1-2",
                "St_c,2-3 (own St)",
                "St_c,2-3 as St of 1-2",
                "partitions along St",
            ],
        )
        + marks.footnotes()
    )


def _labels(xs) -> str:
    return ", ".join(str(x) for x in xs)


def validity_clause(what: str, key: str, labels, st_c, bits) -> str:
    """Where ``what`` (a set of St_c, one per label ``key`` = ``labels``) lies against the models'
    validity, from the bits of ``st_c_outside_validity`` (undecided St_c are left out)."""
    known = [(lab, int(b)) for lab, x, b in zip(labels, st_c, bits) if math.isfinite(float(x))]
    if not known:
        return f"{what}: undecided"
    outside: dict[int, list] = {}
    for lab, b in known:
        if b:
            outside.setdefault(b, []).append(lab)
    inside = [lab for lab, b in known if not b]
    if not outside:
        return f"{what} lie inside the models' validity at every {key}"
    out = "; ".join(f"{key} = {_labels(labs)} ({describe(b)})" for b, labs in outside.items())
    if not inside:
        return f"{what} lie outside the models' validity at every {key} ({', '.join(describe(b) for b in outside)})"
    return f"{what} lie inside the models' validity for {key} = {_labels(inside)} and outside for {out}"


def _finite_max(x: np.ndarray) -> float:
    """The largest finite value (NaN if there is none: every one undecided)."""
    x = x[np.isfinite(x)]
    return float(x.max()) if x.size else math.nan


def _flagged_labels(labels, st_c, bits) -> list:
    return [lab for lab, x, b in zip(labels, st_c, bits) if math.isfinite(float(x)) and int(b)]


def _lanes_leave_at(ds: xr.Dataset) -> float:
    """The lowest St of the grid at which any lane of the dataset is outside validity (inf: none)."""
    if "outside_validity" not in ds:
        return math.inf
    bits = ds["outside_validity"].values
    lane = np.any(bits.reshape(bits.shape[0], bits.shape[1], -1) > 0, axis=-1)
    st = ds["stokes"].values
    hit = np.flatnonzero(lane.any(axis=0))
    return float(st[hit[0]]) if hit.size else math.inf


def _chain_validity_text(ds: xr.Dataset, ns: list[int], order_ns: list[int] | None = None) -> str:
    """The chain paragraph's sentence on validity: which St_c lie inside, which outside, and which
    of the paragraph's conclusions therefore rest on values beyond the models' assumptions."""
    if "st_c_outside_validity" not in ds:
        return " Not decided: the dataset carries no validity flags of its St_c."
    bits = ds["st_c_outside_validity"].values
    st = ds["st_c"].values
    first = validity_clause("the striker's St_c", "N", ns, st[:, 0], bits[:, 0])
    last_st = [st[i, n - 2] for i, n in enumerate(ns)]
    last_bits = [bits[i, n - 2] for i, n in enumerate(ns)]
    last = validity_clause("the last contact's St_c", "N", ns, last_st, last_bits)
    parts = [first, last]
    inner_ns = [n for n in ns if n > 3]
    if inner_ns:
        inner_st = [_finite_max(st[i, 1 : n - 2]) for i, n in enumerate(ns) if n > 3]
        inner_bits = [int(np.bitwise_or.reduce(bits[i, 1 : n - 2])) for i, n in enumerate(ns) if n > 3]
        parts.append(validity_clause("the interior contacts' St_c", "N", inner_ns, inner_st, inner_bits))
    rest = []
    bad_last = _flagged_labels(ns, last_st, last_bits)
    if bad_last:
        rest.append(f"the last ball's leaving rests on St_c outside validity for N = {_labels(bad_last)}")
    if inner_ns and _flagged_labels(inner_ns, inner_st, inner_bits):
        leave = _lanes_leave_at(ds)
        rest.append(
            "where the models have the interior contacts separate they no longer apply, so the interior "
            "agglomerate is decided only "
            + (
                f"below St {leave:.4g} (contact 1-2), where the first lane leaves validity"
                if math.isfinite(leave)
                else ""
            )
        )
    if order_ns:
        bad = [n for n in order_ns if n in _flagged_labels(ns, st[:, 0], bits[:, 0])]
        if bad:
            rest.append(
                f"the last ball leaving before the striker rests on the striker's St_c outside validity for N = {_labels(bad)}"
            )
    return (
        " Against the models' validity (the lane at each St_c, section 3.1, the config's thresholds): "
        + "; ".join(parts)
        + "."
        + (" Hence " + "; ".join(rest) + "." if rest else " All of these conclusions rest on St_c inside validity.")
    )


def _nc_window_validity(striker: xr.Dataset, nc: list[str]) -> str:
    """Whether the NC windows (12|3, closed at St_c,1-2) end at St_c inside the models' validity."""
    if not nc:
        return ""
    r = [f"{x:g}" for x in striker["radius_ratio"].values]
    bad = [x for x, b in zip(r, _st_c_bits(striker)[:, 0]) if b and x in nc]
    if not bad:
        return "; every NC window closes at a St_c,1-2 inside validity"
    return f"; the NC window closes at a St_c,1-2 outside validity for radius ratios {_labels(bad)}"


def _second_model_text(sim: xr.Dataset) -> str:
    """The chains of like spheres under a second model (the simultaneous one), decided from its dataset."""
    ns = [int(n) for n in sim["n_bodies"].values]
    verdicts = [last_ball_verdict(sim, i)[0] for i in range(len(ns))]
    st_last = [float(sim["st_c"].values[i, n - 2]) for i, n in enumerate(ns)]
    st_first = [float(sim["st_c"].values[i, 0]) for i in range(len(ns))]
    if all(v is True for v in verdicts):
        leaves = "the last ball leaves on every chain above its St_c"
    elif any(v is False for v in verdicts):
        leaves = f"the last ball does not always leave above its St_c (N = {', '.join(str(n) for n, v in zip(ns, verdicts) if v is False)})"
    else:
        leaves = "whether the last ball always leaves is undecided on some chains"
    # compared at the striker speed (the chain's St axis), not each in its own St
    v_last = [float(sim["st_c_chain"].values[i, n - 2]) for i, n in enumerate(ns)]
    v_first = [float(sim["st_c_chain"].values[i, 0]) for i in range(len(ns))]
    first_later = [
        n for n, a, b in zip(ns, v_first, v_last) if n > 2 and math.isfinite(a) and math.isfinite(b) and b < a
    ]
    order = (
        f"; the last ball leaves at a lower striker speed than the striker for N = {', '.join(map(str, first_later))}"
        if first_later
        else ""
    )
    rejoin = [n for n, q in zip(ns, sim["sequence"].values) if len(set(str(q).split(", "))) < len(str(q).split(", "))]
    back = (
        f"; for N = {', '.join(map(str, rejoin))} a partition returns at higher St (the sequence is not monotone)"
        if rejoin
        else ""
    )
    return (
        f"**The same chains under the {sim.attrs.get('model')} model** (every film at once): {leaves}, its St_c "
        f"from {_st(st_last[0])} (N = {ns[0]}) to {_st(st_last[-1])} (N = {ns[-1]}); the striker's St_c from "
        f"{_st(st_first[0])} to {_st(st_first[-1])}{order}{back}." + _chain_validity_text(sim, ns, first_later)
    )


def beyond_the_paper(
    chain_ds: xr.Dataset | None,
    wall: xr.Dataset | None,
    striker: xr.Dataset | None,
    simultaneous: xr.Dataset | None = None,
) -> str:
    """The "beyond the paper" paragraph on chains, decided from the datasets (each may be absent;
    ``simultaneous``: the chains of like spheres under a second model)."""
    out = []
    if chain_ds is not None:
        ns = [int(n) for n in chain_ds["n_bodies"].values]
        verdicts = [last_ball_verdict(chain_ds, i)[0] for i in range(len(ns))]
        decided = [v for v in verdicts if v is not None]
        st_last = [float(chain_ds["st_c"].values[i, n - 2]) for i, n in enumerate(ns)]
        st_first = [float(chain_ds["st_c"].values[i, 0]) for i in range(len(ns))]
        inner = np.concatenate([chain_ds["st_c"].values[i, 1 : n - 2] for i, n in enumerate(ns)]) if max(ns) > 3 else []
        if not decided:
            text = "whether the last ball always leaves is undecided (no last-contact St_c was bracketed)"
        elif all(decided):
            text = (
                "on every chain the last ball leaves at every St of the grid above its contact's St_c and at "
                "none below it"
            )
        else:
            bad = [n for n, v in zip(ns, verdicts) if v is False]
            text = f"the last ball does not always leave above its St_c (N = {', '.join(map(str, bad))})"
        out.append(
            f"**Chains of N = {ns[0]} … {ns[-1]} like spheres** ({chain_ds.attrs.get('model')} model, "
            f"{chain_ds['material'].item()}, the striker's film at contact 1-2 and the bridged film of the targets "
            f"at every other contact): {text}. The last contact's St_c goes from {_st(st_last[0])} to "
            f"{_st(st_last[-1])} and the striker's from {_st(st_first[0])} to {_st(st_first[-1])} as N grows"
            + (
                f"; the interior bridged contacts separate only at St {np.nanmin(inner):.3g} – {np.nanmax(inner):.3g},"
                " far beyond any experimental speed, so the interior of a long chain stays one agglomerate while "
                "the striker and the last ball leave"
                if len(inner) and np.all(np.isfinite(inner))
                else ""
            )
            + "."
            + _chain_validity_text(chain_ds, ns)
            + " Sequences per N are in the table of the chain study."
        )
    if wall is not None:
        st = {
            ("wall" if wall["wall"].values[i] else "sphere"): float(wall["st_c"].values[i])
            for i in range(wall.sizes["case"])
        }
        if all(math.isfinite(v) for v in st.values()) and len(st) == 2:
            rel = "lower" if st["wall"] < st["sphere"] else "higher"
            out.append(
                f"**A sphere on a wetted wall** has St_c = {st['wall']:.4g} against {st['sphere']:.4g} for "
                f"the same sphere on a like sphere (each in its own St = m~ v0 / (6 pi mu a~^2)): {rel} on the "
                "wall; "
                + validity_clause(
                    "the two St_c",
                    "target",
                    ["wall" if w else "sphere" for w in wall["wall"].values],
                    wall["st_c"].values,
                    _st_c_bits(wall),
                )
                + (
                    ", so the comparison rests on values outside the models' assumptions."
                    if np.any(_st_c_bits(wall))
                    else "."
                )
            )
        else:
            out.append("**A sphere on a wetted wall**: St_c undecided for one of the two geometries.")
    if striker is not None:
        r = striker["radius_ratio"].values
        seqs = [str(s) for s in striker["sequence"].values]
        nc = [f"{x:g}" for x, s in zip(r, seqs) if "12|3" in s]
        s12 = striker["st_c"].values[:, 0]
        peak = (
            f" (largest, {_st(float(np.nanmax(s12)))}, at ratio {r[int(np.nanargmax(s12))]:g})"
            if np.any(np.isfinite(s12))
            else ""
        )
        out.append(
            f"**A striker of {r[0]:g}× – {r[-1]:g}× the targets' radius**: St_c,1-2 from "
            f"{_st(float(s12[0]))} to {_st(float(s12[-1]))}{peak}, "
            f"St_c,2-3 (own St) from {_st(float(striker['st_c'].values[0, 1]))} to "
            f"{_st(float(striker['st_c'].values[-1, 1]))}; "
            + (
                f"the NC window (12|3) opens for radius ratios {', '.join(nc)}."
                if nc
                else "no radius ratio has an NC window (12|3)."
            )
            + " "
            + "; ".join(
                validity_clause(
                    f"St_c,{lab}",
                    "radius ratio",
                    [f"{x:g}" for x in r],
                    striker["st_c"].values[:, c],
                    _st_c_bits(striker)[:, c],
                )
                for c, lab in enumerate(striker["contact_label"].values[:2])
            )
            + _nc_window_validity(striker, nc)
            + "."
        )
    if simultaneous is not None:
        out.append(_second_model_text(simultaneous))
    return "\n\n".join(out) + "\n" if out else "Not decided: this configuration has no `chains:` section.\n"


__all__ = [
    "beyond_the_paper",
    "chain_rows",
    "chain_summary",
    "cradle_table_markdown",
    "last_ball_verdict",
    "striker_table_markdown",
    "wall_table_markdown",
]

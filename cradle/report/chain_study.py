"""The table of a chain study of ``studies:`` (:mod:`cradle.io.chain_study`): one row per case,
model, p_gt and striker speed with the partition, every contact's St and e_w, and whether the
lane is valid, outside the models' validity (which contact, which check) and flagged; as CSV (one column per contact of the longest chain, empty beyond a
case's chain) and Markdown (one section per case, its own contacts)."""

from __future__ import annotations

import csv
import io

import numpy as np
import xarray as xr

from cradle.io.variables import ABSENT
from cradle.physics.validity import describe


def _contacts(ds: xr.Dataset, case: str) -> list[tuple[int, str]]:
    """(index along ``contact``, label) of the contacts ``case``'s chain has."""
    labels = ds["contact_label"].sel(case=case).values
    return [(k, str(lab)) for k, lab in enumerate(labels) if str(lab)]


def chain_table_rows(ds: xr.Dataset) -> list[dict]:
    """Rows of the table, in dataset order; ``e_w``, ``stokes``, ``agglomerated``: per contact
    label; an e_w is None where the contact is absent."""
    rows = []
    for case in (str(c) for c in ds["case"].values):
        contacts = _contacts(ds, case)
        for model in (str(m) for m in ds["model"].values):
            for p in ds["p_gt"].values:
                lane = ds.sel(case=case, model=model, p_gt=p)
                for iv, v in enumerate(ds["velocity"].values):
                    at = lane.isel(velocity=iv)
                    agg = at["agglomerated"].values
                    bits = at["outside_validity"].values if "outside_validity" in at else np.zeros(len(agg), int)
                    rows.append(
                        {
                            "case": case,
                            "model": model,
                            "p_gt_Pa": float(p),
                            "velocity_m_s": float(v),
                            "partition": str(at["partition"].values),
                            "stokes": {lab: float(at["stokes"].values[k]) for k, lab in contacts},
                            "e_w": {lab: float(at["e_w"].values[k]) for k, lab in contacts},
                            "agglomerated": {lab: bool(agg[k] == 1) for k, lab in contacts if agg[k] != ABSENT},
                            "outside_validity": {lab: describe(bits[k]) for k, lab in contacts if bits[k]},
                            "valid": bool(at["valid"].values),
                            "flagged": bool(at["flagged"].values),
                        }
                    )
    return rows


def _number(x: float) -> str:
    return "inf" if np.isinf(x) else f"{x:.6g}"


def _validity_text(row: dict) -> str:
    """The contacts outside the models' validity and the checks they fail ("" if none)."""
    return "; ".join(f"{lab}: {names}" for lab, names in row["outside_validity"].items())


def chain_table_csv(ds: xr.Dataset) -> str:
    """The rows as CSV: columns ``st_<k>`` and ``e_w_<k>`` for contact k = 1 ... of the longest
    chain (the contact's label in ``contact_<k>``), empty beyond a case's chain; ``outside_validity``
    names each contact outside the models' validity and its failed checks."""
    n = ds.sizes["contact"]
    head = ["case", "model", "p_gt_Pa", "velocity_m_s", "partition"]
    for k in range(1, n + 1):
        head += [f"contact_{k}", f"st_{k}", f"e_w_{k}"]
    head += ["outside_validity", "valid", "flagged"]
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(head)
    for r in chain_table_rows(ds):
        row = [r["case"], r["model"], repr(r["p_gt_Pa"]), repr(r["velocity_m_s"]), r["partition"]]
        labels = list(r["e_w"])
        for k in range(n):
            if k < len(labels):
                lab = labels[k]
                row += [lab, _number(r["stokes"][lab]), repr(r["e_w"][lab])]
            else:
                row += ["", "", ""]
        row += [_validity_text(r), int(r["valid"]), int(r["flagged"])]
        writer.writerow(row)
    return out.getvalue()


def chain_table_markdown(ds: xr.Dataset) -> str:
    """The rows as Markdown, one table per case with its own contacts (St of the first contact
    as the row's St; every contact's e_w; the partition)."""
    rows = chain_table_rows(ds)
    lines = [f"# Chain study {ds.attrs.get('study', '')}", ""]
    if ds.attrs.get("study_description"):
        lines += [str(ds.attrs["study_description"]), ""]
    lines += [
        "e_w of contact i-(i+1) = (v_{i+1} - v_i) / v0 (0 when agglomerated); the partition joins "
        "bodies of agglomerated contacts (W: the wall); St of each contact in the CSV.",
        "",
    ]
    for case in (str(c) for c in ds["case"].values):
        labels = [lab for _, lab in _contacts(ds, case)]
        first = labels[0]
        lines += [f"## {case}", "", str(ds["case_label"].sel(case=case).values), ""]
        head = [
            "model",
            "p_gt (Pa)",
            "v0 (m/s)",
            f"St {first}",
            "partition",
            *[f"e_w {lab}" for lab in labels],
            "outside validity",
        ]
        lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for r in (r for r in rows if r["case"] == case):
            flag = " (flagged)" if r["flagged"] else ""
            cells = [
                r["model"],
                f"{r['p_gt_Pa']:.4g}",
                f"{r['velocity_m_s']:.4g}",
                _number(r["stokes"][first]),
                r["partition"].replace("|", "\\|") + flag,  # a bare | would end the cell
                *[f"{r['e_w'][lab]:.4f}" for lab in labels],
                _validity_text(r),
            ]
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    n_flagged = sum(r["flagged"] for r in rows)
    lines.append(
        f"{len(rows)} lanes, {n_flagged} flagged (not valid, a non-finite e_w, or a contact outside the "
        "models' validity, named in the last column; the log says why)."
    )
    return "\n".join(lines) + "\n"


__all__ = ["chain_table_csv", "chain_table_markdown", "chain_table_rows"]

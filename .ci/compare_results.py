"""Compare the outputs of two runs of the workflow (CI: a SLURM run against a local run).

    python .ci/compare_results.py DIR_A DIR_B TARGET [TARGET ...]

Each TARGET is a path relative to both directories. NetCDF files must be identical
(``xarray.testing.assert_identical``: values, dims, coordinates, attributes) except for
provenance that names when and where a file was made, and measured run times, which differ
between any two runs; text files (CSV, Markdown, JSON) must be equal byte for byte.
Exits 1 with the differences listed.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import xarray as xr

# Global attributes that record a run, not a result.
PROVENANCE_ATTRS = {"history", "date_created", "date_modified", "date_issued", "date_metadata_modified"}
SECONDS = {"s", "second", "seconds"}


def _is_timing(name: str, attrs: dict) -> bool:
    """A measured run time: a quantity in seconds named or described as a time."""
    text = f"{name} {attrs.get('long_name', '')}".lower()
    return str(attrs.get("units", "")).strip() in SECONDS and "time" in text


def _strip(ds: xr.Dataset) -> xr.Dataset:
    ds = ds.drop_vars([v for v in ds.data_vars if _is_timing(str(v), ds[v].attrs)])
    ds.attrs = {k: v for k, v in ds.attrs.items() if k not in PROVENANCE_ATTRS and not re.search(r"time_s$", k)}
    return ds


def compare(a: Path, b: Path) -> str | None:
    """None when the two files agree, else a description of the difference."""
    if not a.is_file() or not b.is_file():
        return f"missing: {a if not a.is_file() else b}"
    if a.suffix == ".nc":
        with xr.open_dataset(a) as da, xr.open_dataset(b) as db:
            try:
                xr.testing.assert_identical(_strip(da.load()), _strip(db.load()))
            except AssertionError as exc:
                return str(exc)
        return None
    return None if a.read_bytes() == b.read_bytes() else "contents differ"


def main(argv: list[str]) -> int:
    if len(argv) < 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    root_a, root_b, targets = Path(argv[0]), Path(argv[1]), argv[2:]
    failures = []
    for t in targets:
        diff = compare(root_a / t, root_b / t)
        print(f"{'identical' if diff is None else 'DIFFERENT'}: {t}")
        if diff is not None:
            failures.append(f"{t}: {diff}")
    for f in failures:
        print(f, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

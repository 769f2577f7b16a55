"""Compare two results/ trees: NetCDF files with xarray.testing.assert_identical (provenance
attributes and timings ignored), CSV and Markdown files byte for byte.

    python tools/compare_results.py OLD_RESULTS NEW_RESULTS

Prints one line per file (same / DIFFERENT / missing) and a summary; exit status 1 if any differ.
"""

from __future__ import annotations

import sys
from pathlib import Path

import xarray as xr

#: Attributes that record when, where and with what a file was made, not what it holds.
PROVENANCE = (
    "history",
    "date_created",
    "cradle_version",
    "source",
    "git_commit",
    "git_dirty",
    "versions",
    "spec_digest",
    "data_digest",
    "dependency_versions",
    "total_compute_time_s",
    "compute_time",
    "messages",
    "elapsed_s",
    "workers",
)


def _strip(ds: xr.Dataset) -> xr.Dataset:
    ds = ds.copy()
    for k in list(ds.attrs):
        if k in PROVENANCE or k.startswith("version_"):
            del ds.attrs[k]
    timing = [v for v in ds.data_vars if ("time" in v and ds[v].attrs.get("units") == "s") or "timed" in v]
    # the precision reached by a timing (its CF ancillary variables) is timing too
    timing += [a for v in timing for a in ds[v].attrs.get("ancillary_variables", "").split() if a in ds.data_vars]
    return ds.drop_vars(sorted(set(timing)))


def compare(old: Path, new: Path) -> int:
    n_diff = 0
    files = sorted(p.relative_to(old) for p in old.rglob("*") if p.suffix in (".nc", ".csv", ".md"))
    for rel in files:
        a, b = old / rel, new / rel
        if not b.exists():
            print(f"missing  {rel}")
            n_diff += 1
            continue
        if rel.suffix == ".nc":
            with xr.open_dataset(a) as da, xr.open_dataset(b) as db:
                try:
                    xr.testing.assert_identical(_strip(da.load()), _strip(db.load()))
                    print(f"same     {rel}")
                except AssertionError as exc:
                    print(f"DIFFERENT {rel}: {str(exc).splitlines()[0:6]}")
                    n_diff += 1
        elif a.read_bytes() == b.read_bytes():
            print(f"same     {rel}")
        else:
            print(f"DIFFERENT {rel}")
            n_diff += 1
    print(f"{len(files) - n_diff} of {len(files)} files the same")
    return 1 if n_diff else 0


if __name__ == "__main__":
    sys.exit(compare(Path(sys.argv[1]), Path(sys.argv[2])))

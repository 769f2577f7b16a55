"""Run the IOOS compliance checker on NetCDF files at the CF version each file declares.

    python tools/cf_check.py results/            # every .nc under results/
    python tools/cf_check.py a.nc b.nc --verbose # and print every failed check

Prints one line per file: the declared version, the failed checks by priority
(high, medium, low), the checks that raised inside the checker, and the score.
Exit status 1 if any file has a high-priority failure, a checker exception, or
declares no CF version. Needs the ``compliance-checker`` package (the test extra).
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import netCDF4

PRIORITY = {3: "high", 2: "medium", 1: "low"}


def declared_cf_version(path: str | Path) -> str | None:
    """``"1.10"`` from a file whose ``Conventions`` names ``CF-1.10``; None if it names no CF version."""
    with netCDF4.Dataset(path) as nc:
        conv = str(getattr(nc, "Conventions", ""))
    m = re.search(r"CF-(\d+\.\d+)", conv)
    return m.group(1) if m else None


def _messages(result) -> list[str]:
    out = list(result.msgs or [])
    for child in result.children or []:
        if child.value[0] < child.value[1]:
            out += _messages(child)
    return out


def check(path: str | Path) -> dict:
    """The checker's verdict on one file at its declared CF version.

    Returns ``{"version", "failed": {"high": [...], "medium": [...], "low": [...]},
    "exceptions": {check: message}, "score": (scored, possible)}``; each failed entry is
    ``"<check name>: <messages>"``.
    """
    from compliance_checker.runner import CheckSuite  # noqa: PLC0415 - optional dependency

    version = declared_cf_version(path)
    if version is None:
        return {
            "version": None,
            "failed": {"high": ["Conventions: no CF version declared"], "medium": [], "low": []},
            "exceptions": {},
            "score": (0, 0),
        }
    suite = CheckSuite()
    suite.load_all_available_checkers()
    name = f"cf:{version}"
    ds = suite.load_dataset(str(path))
    try:
        groups, errors = suite.run_all(ds, [name])[name]
    finally:
        ds.close()
    failed: dict[str, list[str]] = {"high": [], "medium": [], "low": []}
    scored = possible = 0
    for res in groups:
        if res.value[1] == 0:
            continue
        scored += res.value[0]
        possible += res.value[1]
        if res.value[0] < res.value[1]:
            failed[PRIORITY.get(res.weight, "low")].append(f"{res.name}: " + " | ".join(_messages(res)))
    return {
        "version": version,
        "failed": failed,
        "exceptions": {k: str(e) for k, (e, _tb) in errors.items()},
        "score": (scored, possible),
    }


def summary_line(path: str | Path, verdict: dict) -> str:
    f = verdict["failed"]
    return (
        f"{path}: CF-{verdict['version']} high {len(f['high'])} medium {len(f['medium'])} low {len(f['low'])} "
        f"exceptions {len(verdict['exceptions'])} score {verdict['score'][0]}/{verdict['score'][1]}"
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paths", nargs="+", help="NetCDF files or directories to search for *.nc")
    ap.add_argument("--verbose", action="store_true", help="print every failed check and exception")
    args = ap.parse_args(argv)
    files = []
    for p in map(Path, args.paths):
        files += sorted(p.rglob("*.nc")) if p.is_dir() else [p]
    bad = 0
    for path in files:
        v = check(path)
        print(summary_line(path, v))
        if args.verbose:
            for prio, msgs in v["failed"].items():
                for m in msgs:
                    print(f"    {prio}: {m}")
            for k, e in v["exceptions"].items():
                print(f"    exception in {k}: {e}")
        bad += bool(v["failed"]["high"] or v["exceptions"] or v["version"] is None)
    print(f"{len(files) - bad} of {len(files)} files without high-priority failures or checker exceptions")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())

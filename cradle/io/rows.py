"""Rows that workflow jobs hand to each other: JSON files of one row each, and CSV tables keyed by case."""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Iterable


def read_json_rows(paths: Iterable[str | os.PathLike]) -> list:
    """One JSON document per file, in the order of ``paths``."""
    out = []
    for p in paths:
        with open(p, encoding="utf-8") as fh:
            out.append(json.load(fh))
    return out


def read_rows_by_case(paths: Iterable[str | os.PathLike]) -> dict[str, dict]:
    """The rows of the first CSV table in ``paths`` (none: empty), keyed by their ``case`` column."""
    for p in paths:
        with open(p, newline="", encoding="utf-8") as fh:
            return {r["case"]: r for r in csv.DictReader(fh)}
    return {}

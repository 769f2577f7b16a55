"""The data library: materials, oils and cases read from YAML into validated parameters.

The default data files ship inside the package (``cradle/data/*.yaml``, read with
:mod:`importlib.resources`); a directory of the same three files, or individual
files, override them, and inline mappings are merged over the file contents.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path
from typing import Any

from cradle.errors import CradleInputError
from cradle.io.yaml_strict import load_yaml_cached
from cradle.physics.chain import ChainCase
from cradle.physics.inputs import known_keys
from cradle.physics.parameters import Case, Material, Oil, ThreeBodyCase, TwoBodyCase, lookup_entry

#: The data files that ship with the package.
DEFAULT_DATA_DIR = Path(str(files("cradle") / "data"))


# --------------------------------------------------------------------------- library


@dataclass(frozen=True)
class Library:
    """All materials, oils and cases known to a study."""

    materials: Mapping[str, Material]
    oils: Mapping[str, Oil]
    cases: Mapping[str, Case | ChainCase]

    def case(self, name: str) -> Case | ChainCase:
        return lookup_entry(self.cases, name, "case", "case")

    @property
    def three_body_cases(self) -> list[str]:
        return [n for n, c in self.cases.items() if c.kind == "three_body"]

    @property
    def two_body_cases(self) -> list[str]:
        return [n for n, c in self.cases.items() if c.kind == "two_body"]

    @property
    def chain_cases(self) -> list[str]:
        return [n for n, c in self.cases.items() if c.kind == "chain"]


def build_library(materials: Mapping[str, Any], oils: Mapping[str, Any], cases: Mapping[str, Any]) -> Library:
    """Build and validate a library from plain mappings (as read from YAML)."""
    mats = {n: Material.from_config(n, d) for n, d in (materials or {}).items()}
    oil_objs = {n: Oil.from_config(n, d) for n, d in (oils or {}).items()}
    cases = cases or {}
    known_keys(cases, ("three_body", "two_body", "chains"), "cases")
    out: dict[str, Case | ChainCase] = {}
    for n, d in (cases.get("three_body") or {}).items():
        out[n] = ThreeBodyCase.from_config(n, d, mats, oil_objs)
    for n, d in (cases.get("two_body") or {}).items():
        if n in out:
            raise CradleInputError(f"cases.two_body.{n}", "duplicates a three-body case name")
        out[n] = TwoBodyCase.from_config(n, d, mats, oil_objs)
    for n, d in (cases.get("chains") or {}).items():
        if n in out:
            raise CradleInputError(f"cases.chains.{n}", "duplicates a two- or three-body case name")
        out[n] = ChainCase.from_config(n, d, mats, oil_objs)
    return Library(materials=mats, oils=oil_objs, cases=out)


def merge_entries(base: Mapping[str, Any], extra: Mapping[str, Any] | None) -> dict:
    merged = dict(base)
    for k, v in (extra or {}).items():
        if isinstance(v, Mapping) and isinstance(merged.get(k), Mapping):
            merged[k] = merge_entries(merged[k], v)
        else:
            merged[k] = v
    return merged


def load_library(
    config_dir: str | Path | None = None,
    *,
    materials_file: str | Path | None = None,
    oils_file: str | Path | None = None,
    cases_file: str | Path | None = None,
    extra_materials: Mapping[str, Any] | None = None,
    extra_oils: Mapping[str, Any] | None = None,
    extra_cases: Mapping[str, Any] | None = None,
) -> Library:
    """Load materials, oils and cases from YAML files (the package's data files by default).

    ``extra_*`` mappings (e.g. inline in a study's ``config.yaml``) are merged
    over the file contents, so a researcher can add a new oil or case without
    editing the shared data files.
    """
    if config_dir is not None and not Path(config_dir).is_dir():
        raise CradleInputError(
            "config_dir", f"{config_dir}: not a directory (it holds materials.yaml, oils.yaml, cases.yaml)"
        )
    cdir = Path(config_dir) if config_dir is not None else DEFAULT_DATA_DIR
    mats = load_yaml_cached(
        Path(materials_file) if materials_file else cdir / "materials.yaml",
        "materials_file" if materials_file else "config_dir",
    )
    oils = load_yaml_cached(
        Path(oils_file) if oils_file else cdir / "oils.yaml", "oils_file" if oils_file else "config_dir"
    )
    cases = load_yaml_cached(
        Path(cases_file) if cases_file else cdir / "cases.yaml", "cases_file" if cases_file else "config_dir"
    )
    return build_library(
        merge_entries(mats, extra_materials), merge_entries(oils, extra_oils), merge_entries(cases, extra_cases)
    )

"""Validation of a whole workflow config, once, into typed sections.

:func:`validate` checks every section of ``config/config.yaml`` (unknown top-level keys
are refused, so a misspelled section fails instead of being ignored), loads the data
library once, and returns a :class:`Config` whose sections the workflow's rules files
read. Every error is a :class:`~cradle.errors.CradleInputError` naming the key path.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cradle.analysis.calibration import CalibrationSettings
from cradle.analysis.uncertainty import UncertaintyStudy
from cradle.analysis.workprecision import WorkPrecisionSpec
from cradle.config.calibration import settings_from_config as calibration_settings_from_config
from cradle.config.chains import ChainSettings
from cradle.config.chains import check_config as check_chains_config
from cradle.config.checks import name as check_name
from cradle.config.figures import FigureSettings, check_figure_config
from cradle.config.piezoviscous import PiezoviscousStudySettings
from cradle.config.piezoviscous import check_config as check_piezoviscous_config
from cradle.config.regime import RegimeMapSettings, regime_studies_from_config
from cradle.config.simultaneous import SimultaneousSettings
from cradle.config.simultaneous import check_config as check_simultaneous_config
from cradle.config.study import LIBRARY_KEYS, MAX_CONFIG_VALUES, Limits, Studies, check_limits, load_studies
from cradle.config.uncertainty import studies_from_config as uncertainty_studies_from_config
from cradle.config.validity import thresholds_from_config
from cradle.config.work_precision import studies_from_config as work_precision_studies_from_config
from cradle.errors import CradleInputError
from cradle.io.library import Library
from cradle.physics.validity import ValidityThresholds

#: Every top-level key a workflow config may hold.
SECTIONS = (
    "studies",
    "figures",
    "uncertainty",
    "simultaneous",
    "work_precision",
    "regime_maps",
    "calibration",
    "limits",
    "piezoviscous",
    "validity",
    "chains",
)
TOP_LEVEL_KEYS = LIBRARY_KEYS + SECTIONS

#: File names (without extension) that the workflow writes directly under results/ for
#: derived products; a study (results/<study>.nc, .csv, .md) may not take one of them.
DERIVED_PRODUCTS = {
    "table2_extended": "the extended Table 2 (results/table2_extended.csv, .md)",
    "table2_robustness": "the robustness column of Table 2 (results/table2_robustness.md)",
    "table2_simultaneous": "the simultaneous-model Table 2 (results/table2_simultaneous.md)",
    "reproduction": "the reproduction report (results/reproduction.md)",
    "calibration": "the calibration report (results/calibration.*)",
    "piezoviscous": "the piezoviscous study (results/piezoviscous.nc, results/piezoviscous/)",
    "chains": "the chain studies (results/chains/)",
    "figures": "the figures folder (results/figures/)",
    "logs": "the job logs (results/logs/)",
    "benchmarks": "the job benchmarks (results/benchmarks/)",
    "regime": "the regime-map datasets (results/regime/)",
}


#: The workflow's rule names: a work-precision study or a regime map becomes a rule of its own
#: name (``snakemake -c2 <name>``), so it may not take one of these (a test keeps the list
#: equal to the rules in workflow/rules/).
RULE_NAMES = (
    "aggregate",
    "all",
    "bench",
    "calibration",
    "calibration_study",
    "chain_report",
    "chain_study",
    "chain_table",
    "chains",
    "compile_kernels",
    "figure",
    "figure_boundaries",
    "figure_critical",
    "grid_error",
    "piezoviscous",
    "piezoviscous_case",
    "piezoviscous_collect",
    "piezoviscous_figures",
    "piezoviscous_three_body_ew",
    "piezoviscous_two_body",
    "regime_map_study",
    "report_tables",
    "reproduction_report",
    "simultaneous",
    "simultaneous_compare",
    "simultaneous_figure",
    "simultaneous_table",
    "simultaneous_work_precision",
    "study",
    "sweep",
    "table2",
    "table2_extended",
    "uncertainty_study",
    "uncertainty_table2_robustness",
    "work_precision_study",
)
#: Figures the workflow writes as results/figures/<name>.png (a named section may not take them).
FIGURE_FILES = ("fig05", "fig06", "fig07", "fig08", "fig09", "fig10", "fig11", "fig12", "calibration", "critical")
#: Sections whose entries name files and, for the first two, rules.
NAMED_TARGET_SECTIONS = ("work_precision", "regime_maps")
NAMED_SECTIONS = NAMED_TARGET_SECTIONS + ("uncertainty",)


def _check_tree(node: Any, path: str, seen: dict) -> int:
    """Every mapping key is text; returns how many values the tree expands to (aliases counted
    each time they are used, shared subtrees measured once)."""
    nid = id(node)
    if nid in seen:
        return seen[nid]
    seen[nid] = 0  # a cycle counts as nothing more
    size = 1
    if isinstance(node, Mapping):
        for k, v in node.items():
            if not isinstance(k, str):
                raise CradleInputError(
                    f"{path}.{k!r}" if path else repr(k), f"a key must be text, got {type(k).__name__} {k!r}"
                )
            size += _check_tree(v, f"{path}.{k}" if path else k, seen)
    elif isinstance(node, (list, tuple)):
        for i, v in enumerate(node):
            size += _check_tree(v, f"{path}[{i}]", seen)
    if size > MAX_CONFIG_VALUES:
        raise CradleInputError(
            path or "config",
            f"expands to more than {MAX_CONFIG_VALUES:,} values (YAML aliases repeated inside each other?)",
        )
    seen[nid] = size
    return size


def _check_names(studies: Studies, config: Mapping[str, Any]) -> None:
    """Study names must not collide with a derived product's file, nor with another section's output."""
    for name in studies:
        if name in DERIVED_PRODUCTS:
            raise CradleInputError(
                f"studies.{name}", f"study name {name!r} collides with {DERIVED_PRODUCTS[name]}; choose another name"
            )
    wp = config.get("work_precision")
    if isinstance(wp, Mapping):
        for name in wp:
            if name in studies:
                raise CradleInputError(
                    f"work_precision.{name}",
                    f"both study {name!r} and work-precision study {name!r} would write results/{name}.nc; rename one",
                )
            if name in DERIVED_PRODUCTS:
                raise CradleInputError(
                    f"work_precision.{name}", f"name {name!r} collides with {DERIVED_PRODUCTS[name]}"
                )
    targets: dict[str, str] = {}
    for section in NAMED_SECTIONS:
        entries = config.get(section)
        if not isinstance(entries, Mapping):
            continue
        for name in entries:
            key = f"{section}.{name}"
            check_name(key, name, "name")
            if section not in NAMED_TARGET_SECTIONS:
                continue
            if name in RULE_NAMES:
                raise CradleInputError(
                    key,
                    f"name {name!r} is a workflow rule's name (the entry becomes a rule "
                    "of its own name); choose another name",
                )
            if name in FIGURE_FILES:
                raise CradleInputError(
                    key,
                    f"name {name!r} would write results/figures/{name}.png, a figure of "
                    "the workflow; choose another name",
                )
            if name in targets:
                raise CradleInputError(
                    key,
                    f"{targets[name]}.{name} has the same name (both would be the rule "
                    f"{name!r} and write results/figures/{name}.png); rename one",
                )
            targets[name] = section


@dataclass(frozen=True)
class Config:
    """A validated workflow config: the library (raw and built) and every section, typed
    (an optional section left out is ``None``, or empty for the named sections)."""

    studies: Studies
    figures: FigureSettings | None = None
    uncertainty: Mapping[str, UncertaintyStudy] = field(default_factory=dict)
    simultaneous: SimultaneousSettings | None = None
    #: name -> (spec, whether it is a default target)
    work_precision: Mapping[str, tuple[WorkPrecisionSpec, bool]] = field(default_factory=dict)
    regime_maps: Mapping[str, RegimeMapSettings] = field(default_factory=dict)
    calibration: CalibrationSettings | None = None
    piezoviscous: PiezoviscousStudySettings | None = None
    chains: ChainSettings | None = None
    limits: Limits = field(default_factory=Limits)
    validity: ValidityThresholds = field(default_factory=ValidityThresholds)

    @property
    def library(self) -> Library:
        return self.studies.library

    @property
    def raw_library(self) -> Mapping[str, Any]:
        return self.studies.raw_library


def validate(config: Mapping[str, Any], base_dir: str | Path = ".") -> Config:
    """Validate every section of a workflow config.

    Parameters
    ----------
    config
        The config mapping, as Snakemake or ``yaml.safe_load`` read it.
    base_dir
        The directory relative paths (``data_dir``, ``*_file``) are taken from.

    Returns
    -------
    Config

    Raises
    ------
    CradleInputError
        The first invalid key, with its full key path, value and what is allowed.
    """
    if not isinstance(config, Mapping):
        raise CradleInputError("config", f"must be a mapping of sections, got {type(config).__name__}")
    _check_tree(config, "", {})
    for key in config:
        if key not in TOP_LEVEL_KEYS:
            raise CradleInputError(
                str(key), f"unknown top-level key (a misspelled section?); allowed: {', '.join(TOP_LEVEL_KEYS)}"
            )
    studies = load_studies(config, base_dir=base_dir)
    _check_names(studies, config)
    library = studies.library
    limits = check_limits(config.get("limits"))
    max_lanes = limits.max_lanes
    return Config(
        studies=studies,
        figures=check_figure_config(config["figures"], studies, library) if "figures" in config else None,
        uncertainty=uncertainty_studies_from_config(config.get("uncertainty"), library, max_lanes),
        simultaneous=(
            check_simultaneous_config(config["simultaneous"], studies, library) if "simultaneous" in config else None
        ),
        work_precision=work_precision_studies_from_config(config.get("work_precision"), library, max_lanes)
        if config.get("work_precision")
        else {},
        regime_maps=regime_studies_from_config(config["regime_maps"], library) if config.get("regime_maps") else {},
        calibration=(
            calibration_settings_from_config(config["calibration"], library, max_lanes=max_lanes)
            if "calibration" in config
            else None
        ),
        piezoviscous=(check_piezoviscous_config(config["piezoviscous"], library) if "piezoviscous" in config else None),
        chains=check_chains_config(config["chains"], library) if "chains" in config else None,
        limits=limits,
        validity=thresholds_from_config(config.get("validity")),
    )

"""The conventions every config section follows (docs/configuration.md): a dimensional key
carries its unit as a suffix, a Stokes window is ``st_range: [lower, upper]``, a former spelling
is refused naming the new one and the section; one module of checks; typed sections that a job
receives as plain JSON and reads back unchanged."""

from __future__ import annotations

import ast
import copy
import json
from dataclasses import fields, is_dataclass
from pathlib import Path

import pytest

from cradle.config import Config, validate
from cradle.config.chains import ChainSettings
from cradle.config.checks import Axis, from_plain, names, plain, st_range
from cradle.config.figures import FigureSettings
from cradle.config.piezoviscous import PiezoviscousStudySettings
from cradle.config.simultaneous import SimultaneousSettings
from cradle.config.study import load_yaml_strict
from cradle.errors import CradleInputError

REPO = Path(__file__).resolve().parents[2]
SHIPPED = load_yaml_strict(REPO / "config" / "config.yaml")


def _refusal(cfg) -> CradleInputError:
    with pytest.raises(CradleInputError) as info:
        validate(cfg, base_dir=REPO)
    return info.value


def _with(path: str, old: str, value) -> dict:
    """The shipped config with key ``old`` set to ``value`` in the mapping at ``path``."""
    cfg = copy.deepcopy(SHIPPED)
    node = cfg
    for part in path.split("."):
        node = node[part]
    node[old] = value
    return cfg


# (mapping path, former key, new key, section)
RENAMED = [
    ("studies.table2", "p_gt", "p_gt_Pa", "studies"),
    ("studies.table2", "velocity", "velocity_m_s", "studies"),
    ("studies.table2", "x_f23", "x_f23_um", "studies"),
    ("figures.fig06", "p_gt", "p_gt_Pa", "figures"),
    ("figures.fig09", "p_gt", "p_gt_Pa", "figures"),
    ("work_precision.work_precision", "p_gt", "p_gt_Pa", "work_precision"),
]


@pytest.mark.parametrize("path,old,new,section", RENAMED, ids=[f"{r[0]}.{r[1]}" for r in RENAMED])
def test_a_former_spelling_is_refused_naming_the_old_key_the_new_key_and_the_section(path, old, new, section):
    exc = _refusal(_with(path, old, 5.5e8))
    assert exc.key == f"{path}.{old}"
    assert repr(new) in str(exc) and f"{section}: section" in str(exc)


# (mapping path, key, a window in a former shape)
OLD_WINDOWS = [
    ("figures", "critical", {"st_min": 0.05, "st_max": 200, "n_grid": 250, "rtol": 1e-10}),
    ("figures.fig06", "stokes", {"min": 0.1, "max": 100, "n_grid": 120, "rtol": 1e-9}),
    ("figures.fig09", "stokes", {"min": 0.1, "max": 100, "n_grid": 150, "rtol": 1e-9}),
    ("regime_maps.regime_map_lmu_cs_tn", "stokes", {"min": 0.1, "max": 100, "count": 1000}),
    ("piezoviscous", "two_body_stokes", {"min": 0.5, "max": 30, "count": 16}),
    ("piezoviscous", "three_body_stokes", {"min": 0.5, "max": 20, "count": 16}),
]


@pytest.mark.parametrize("path,key,window", OLD_WINDOWS, ids=[f"{w[0]}.{w[1]}" for w in OLD_WINDOWS])
def test_a_stokes_window_in_a_former_shape_is_refused_naming_the_new_shape(path, key, window):
    exc = _refusal(_with(path, key, window))
    assert exc.key.startswith(f"{path}.{key}.")
    assert "st_range: [lower, upper]" in str(exc)


def test_a_window_is_two_increasing_positive_numbers():
    assert st_range("w", [0.1, 100]) == (0.1, 100.0)
    for bad, text in (
        ({"min": 0.1, "max": 1}, "st_range: [lower, upper]"),
        ([0.1], "[lower, upper]"),
        ([1.0, 0.5], "upper must exceed lower"),
        ([0.0, 1.0], "must exceed 0"),
        (["low", 1.0], "'low'"),
    ):
        with pytest.raises(CradleInputError, match=r"^w") as info:
            st_range("w", bad)
        assert text in str(info.value)


def test_names_are_distinct_and_known():
    assert names("k", "a") == ("a",)
    with pytest.raises(CradleInputError, match=r"k\[1\]: 'a' is listed twice"):
        names("k", ["a", "a"])
    with pytest.raises(CradleInputError, match=r"k\[0\]: unknown case 'z'; available: a, b"):
        names("k", ["z"], ("a", "b"), "case")
    with pytest.raises(CradleInputError, match=r"^k: must be a non-empty list"):
        names("k", [])


def _keys(node, path=""):
    if isinstance(node, dict):
        for k, v in node.items():
            yield f"{path}.{k}" if path else k, k, v
            yield from _keys(v, f"{path}.{k}" if path else k)


@pytest.mark.parametrize("config", ["config/config.yaml", ".test/config/config.yaml"])
def test_the_shipped_configs_use_no_former_spelling_and_every_window_is_st_range(config):
    cfg = load_yaml_strict(REPO / config)
    former = {old for _, old, _, _ in RENAMED} | {"st_min"}
    for where, key, value in _keys(cfg):
        if where.startswith(("materials", "oils", "cases")):
            continue
        assert key not in former, where
        if isinstance(value, dict) and ("stokes" in key or key == "critical"):
            assert "st_range" in value and not {"min", "max"} & set(value), where


def _typed(value) -> bool:
    """A validated section: a dataclass, or a mapping of names to dataclasses (or (spec, flag))."""
    if value is None or is_dataclass(value):
        return True
    if isinstance(value, dict):
        return all(is_dataclass(v) or (isinstance(v, tuple) and is_dataclass(v[0])) for v in value.values())
    return False


def test_every_section_of_the_validated_config_is_typed():
    cfg = validate(SHIPPED, base_dir=REPO)
    for f in fields(Config):
        assert _typed(getattr(cfg, f.name)), f.name


@pytest.mark.parametrize(
    "section,cls",
    [
        ("figures", FigureSettings),
        ("simultaneous", SimultaneousSettings),
        ("piezoviscous", PiezoviscousStudySettings),
        ("chains", ChainSettings),
    ],
)
def test_a_job_reads_back_exactly_the_validated_section_from_its_json_params(section, cls):
    typed = getattr(validate(SHIPPED, base_dir=REPO), section)
    back = from_plain(cls, json.loads(json.dumps(plain(typed))))
    assert back == typed


def test_a_grid_of_stokes_numbers_is_st_range_and_count():
    cfg = validate(SHIPPED, base_dir=REPO)
    assert cfg.piezoviscous.two_body_stokes == Axis(
        *SHIPPED["piezoviscous"]["two_body_stokes"]["st_range"], SHIPPED["piezoviscous"]["two_body_stokes"]["count"]
    )
    rm = cfg.regime_maps["regime_map_lmu_cs_tn"]
    spec = SHIPPED["regime_maps"]["regime_map_lmu_cs_tn"]["stokes"]
    assert (rm.stokes[0], rm.stokes[-1], rm.stokes.size) == pytest.approx((*spec["st_range"], spec["count"]))


#: Validation helpers that each section once wrote for itself (now in cradle.config.checks).
FORMER_PRIVATE_CHECKS = {"_int", "_num", "_keys", "_names", "_st_window", "_rows", "_stokes_grid", "_sub", "_plain"}


def test_sections_validate_with_the_one_module_of_checks():
    for path in sorted((REPO / "cradle" / "config").glob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        defined = {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)}
        assert not defined & FORMER_PRIVATE_CHECKS, (path.name, defined & FORMER_PRIVATE_CHECKS)
        if path.name in ("checks.py", "__init__.py", "grid_error.py"):
            continue
        uses_checks = any(isinstance(n, ast.ImportFrom) and n.module == "cradle.config.checks" for n in ast.walk(tree))
        assert uses_checks, path.name
        # the generic checks come from the one module, not straight from the physics layer
        for n in ast.walk(tree):
            if isinstance(n, ast.ImportFrom) and n.module == "cradle.physics.inputs":
                generic = {a.name for a in n.names} & {"integer", "number", "boolean", "known_keys", "name"}
                assert not generic, (path.name, generic)

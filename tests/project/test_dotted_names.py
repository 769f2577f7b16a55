"""Every dotted ``cradle.*`` name that the docs, the docstrings and comments of the package and
the workflow, the rule files and config/config.yaml mention resolves to a module or an object
(a renamed or removed module leaves no stale name behind); and the data files of config/ are
the package's own (one copy)."""

from __future__ import annotations

import importlib
import importlib.util
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SOURCES = ("docs", "cradle", "workflow", "Snakefile", "config/config.yaml", "README.md", "benchmarks", "tools")
SUFFIXES = (".md", ".py", ".smk", ".yaml", ".rst")
# a dotted name not preceded by a word character or a dot; "VISC_*" names a family of constants;
# a path's folder or a result file of the chain study named "cradle" (".../cradle.nc") is no module name
NAME = re.compile(r"(?<![\w./])cradle(?:\.[A-Za-z_]\w*)+(\*)?(?!\w)(?<!\.nc)")
# the docs' worked example of adding a solver names the package it would add
EXAMPLES = ("cradle.solvers.my_family",)
# the packages of the optional extra `peers`: a module that imports one exists without it
OPTIONAL_PACKAGES = ("sksundae", "numbalsoda")
# logger names are a namespace of their own, not modules
LOGGER = re.compile(r"getLogger\(\s*f?[\"']cradle[\w.{}()' ,-]*[\"']")


def _files() -> list[Path]:
    listed = subprocess.run(["git", "ls-files", *SOURCES], cwd=ROOT, capture_output=True, text=True, check=True)
    paths = [ROOT / p for p in listed.stdout.split()]
    return [p for p in paths if p.is_file() and (p.suffix in SUFFIXES or p.name == "Snakefile")]


def _names(text: str) -> set[tuple[str, bool]]:
    text = LOGGER.sub("", text)
    return {(m.group(0).rstrip("*"), bool(m.group(1))) for m in NAME.finditer(text)}


def resolves(name: str, prefix: bool = False) -> bool:
    """Whether ``name`` is a module, or an attribute path below the longest module prefix
    (``prefix``: the last part starts the name of at least one attribute)."""
    parts = name.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ModuleNotFoundError as exc:
            if exc.name in OPTIONAL_PACKAGES and importlib.util.find_spec(".".join(parts[:i])) is not None:
                return True  # a module of an optional extra whose package is not installed here
            continue
        rest = parts[i:]
        for j, part in enumerate(rest):
            if prefix and j == len(rest) - 1:
                return any(a.startswith(part) for a in dir(obj))
            if not hasattr(obj, part):
                return False
            obj = getattr(obj, part)
        return True
    return False


def test_the_resolver_tells_stale_names_from_live_ones():
    assert resolves("cradle.config.study.load_studies") and resolves("cradle.errors.CradleInputError")
    assert not resolves("cradle.study.load_studies") and not resolves("cradle.plotting")
    assert not resolves("cradle.ehd") and not resolves("cradle.io.datasets.no_such_function")
    assert resolves("cradle.solvers.ehd.films.VISC_", prefix=True)
    assert _names('logging.getLogger(f"cradle.rule.{name}") see cradle.ode.x') == {("cradle.ode.x", False)}


def test_every_dotted_cradle_name_resolves():
    stale = {}
    files = _files()
    assert len(files) > 100
    for path in files:
        for name, prefix in _names(path.read_text(encoding="utf-8", errors="replace")):
            if not resolves(name, prefix) and not name.startswith(EXAMPLES):
                stale.setdefault(name, []).append(str(path.relative_to(ROOT)))
    assert stale == {}


@pytest.mark.parametrize("name", ["materials.yaml", "oils.yaml", "cases.yaml"])
def test_the_workflow_data_files_are_the_package_data(name):
    """config/ (the workflow's data) and cradle/data/ (the package's, read by load_library) hold one
    library: byte for byte the same (config/ links to cradle/data/)."""
    workflow_copy, package_copy = ROOT / "config" / name, ROOT / "cradle" / "data" / name
    assert workflow_copy.read_bytes() == package_copy.read_bytes()
    if workflow_copy.is_symlink():
        assert workflow_copy.resolve() == package_copy.resolve()

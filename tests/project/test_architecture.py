"""The package's architecture, enforced: layers import only downward, modules stay one idea each."""

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "cradle"
LAYERS = ("physics", "solvers", "analysis", "io", "config", "runner", "report", "plot")


def test_import_linter_layers_contract_is_kept():
    exe = shutil.which("lint-imports") or str(Path(sys.executable).with_name("lint-imports"))
    if not Path(exe).exists():
        pytest.fail("import-linter is not installed (it is in the test extra)")
    out = subprocess.run([exe], cwd=PACKAGE.parent, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    assert "KEPT" in out.stdout


def test_every_layer_is_a_subpackage():
    for layer in LAYERS:
        assert (PACKAGE / layer / "__init__.py").is_file(), layer


@pytest.mark.parametrize("path", sorted(PACKAGE.rglob("*.py")), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_module_is_at_most_800_lines(path):
    assert len(path.read_text().splitlines()) <= 800


def _local_cradle_imports(path: Path) -> list[str]:
    """Function-local imports of cradle modules (allowed only for the optional heavy EHD solver)."""
    tree = ast.parse(path.read_text())
    out = []
    for fn in ast.walk(tree):
        if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
            for node in ast.walk(fn):
                if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("cradle") \
                        and not (node.module or "").startswith("cradle.solvers.ehd"):
                    out.append(f"{fn.name}: from {node.module}")
                if isinstance(node, ast.Import) and any(a.name.startswith("cradle") for a in node.names):
                    out.append(f"{fn.name}: import {node.names[0].name}")
    return out


@pytest.mark.parametrize("path", sorted(PACKAGE.rglob("*.py")), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_function_local_cradle_imports(path):
    assert _local_cradle_imports(path) == []

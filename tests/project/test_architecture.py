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
                if (
                    isinstance(node, ast.ImportFrom)
                    and (node.module or "").startswith("cradle")
                    and not (node.module or "").startswith("cradle.solvers.ehd")
                ):
                    out.append(f"{fn.name}: from {node.module}")
                if isinstance(node, ast.Import) and any(a.name.startswith("cradle") for a in node.names):
                    out.append(f"{fn.name}: import {node.names[0].name}")
    return out


@pytest.mark.parametrize("path", sorted(PACKAGE.rglob("*.py")), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_function_local_cradle_imports(path):
    assert _local_cradle_imports(path) == []


def test_the_library_runs_without_the_workflow_engine():
    """Every module of cradle imports, and a collision runs, with Snakemake unimportable."""
    modules = sorted(
        ".".join(p.relative_to(PACKAGE.parent).with_suffix("").parts).removesuffix(".__init__")
        for p in PACKAGE.rglob("*.py")
        if p.name != "__main__.py"
    )
    code = (
        "import sys, importlib\n"
        "sys.modules['snakemake'] = None  # any import of it fails\n"
        f"for m in {modules!r}:\n"
        "    try:\n"
        "        importlib.import_module(m)\n"
        "    except ModuleNotFoundError as exc:  # the integrators of the optional extra `peers`\n"
        "        if exc.name not in ('sksundae', 'numbalsoda'):\n"
        "            raise\n"
        "import cradle\n"
        "r = cradle.collide(cradle.load_library().case('hmu_cs_tk'), 'current', [1.0])\n"
        "assert [o for o in r.outcome_names] and 'snakemake' not in [k for k, v in sys.modules.items() if v]\n"
        "print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=PACKAGE.parent, capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr[-3000:]


def test_snakemake_is_the_workflow_extra_and_the_tests_get_it():
    import tomllib

    project = tomllib.loads((PACKAGE.parent / "pyproject.toml").read_text())["project"]
    assert not any(d.lower().startswith("snakemake") for d in project["dependencies"])
    extras = project["optional-dependencies"]
    assert any(d.startswith("snakemake>=") for d in extras["workflow"])
    assert "cradle[workflow]" in extras["test"] and "cradle[workflow]" in extras["cluster"]


def _private_imports(path: Path) -> list[str]:
    """``from cradle.x import _name``: another module's private name."""
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("cradle"):
            out += [
                f"from {node.module} import {a.name}"
                for a in node.names
                if a.name.startswith("_") and not a.name.startswith("__")
            ]
    return out


@pytest.mark.parametrize("path", sorted(PACKAGE.rglob("*.py")), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_module_imports_another_modules_private_names(path):
    assert _private_imports(path) == []

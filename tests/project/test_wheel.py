"""The package works installed from a wheel, in a fresh virtual environment outside the checkout.

Builds the sdist and, from it, the wheel (``python -m build``), installs the wheel into a new
venv (dependencies pinned by requirements/lock.txt where it exists, so the install reuses what
CI already downloaded), and runs the ``cradle`` command there from a directory outside the
checkout: ``--version``, ``cases`` and a ``collide`` call, whose numbers must equal those of the
package under test. A data file left out of the wheel, a version that is not the package's own,
or a path that still points into the checkout fails here.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import venv
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml

import cradle

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[2]
DATA_FILES = ("materials.yaml", "oils.yaml", "cases.yaml")


def _run(cmd, cwd, env=None, timeout=900):
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, f"{cmd} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(wheel path, venv bin directory, a working directory outside the checkout)."""
    root = tmp_path_factory.mktemp("wheel")
    dist = root / "dist"
    _run([sys.executable, "-m", "build", "--outdir", str(dist), str(REPO)], cwd=root)
    wheels = sorted(dist.glob("cradle-*.whl"))
    assert len(wheels) == 1, sorted(p.name for p in dist.iterdir())
    env_dir = root / "venv"
    venv.EnvBuilder(with_pip=True, clear=True).create(env_dir)
    bindir = env_dir / "bin"
    pip = [str(bindir / "python"), "-m", "pip", "install", "--disable-pip-version-check", "-q"]
    lock = REPO / "requirements" / "lock.txt"
    if lock.is_file():
        pip += ["--constraint", str(lock)]
    _run([*pip, str(wheels[0])], cwd=root)
    work = root / "elsewhere"
    work.mkdir()
    return wheels[0], bindir, work


def _env(bindir: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    env["PATH"] = f"{bindir}{os.pathsep}{env.get('PATH', '')}"
    env["MPLBACKEND"] = "Agg"
    return env


def test_wheel_holds_the_package_and_its_data_files(installed):
    wheel, _, _ = installed
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
    for f in DATA_FILES:
        assert f"cradle/data/{f}" in names, f"cradle/data/{f} missing from {wheel.name}"
    assert "cradle/__init__.py" in names and "cradle/cli.py" in names
    # only the package goes into site-packages: no top-level config/, tests/ or workflow/
    dist_info = "-".join(wheel.name.split("-")[:2]) + ".dist-info"
    assert {n.split("/")[0] for n in names} == {"cradle", dist_info}
    assert f"{dist_info}/licenses/LICENSE" in names


def test_installed_package_is_imported_from_the_venv(installed):
    _, bindir, work = installed
    out = _run([str(bindir / "python"), "-c", "import cradle; print(cradle.__file__)"], cwd=work, env=_env(bindir))
    path = Path(out.strip()).resolve()
    assert path.is_relative_to(bindir.parent.resolve()) and not path.is_relative_to(REPO)


def test_version_is_the_installed_distribution_version(installed):
    wheel, bindir, work = installed
    meta = _run(
        [str(bindir / "python"), "-c", "import importlib.metadata as m; print(m.version('cradle'))"],
        cwd=work,
        env=_env(bindir),
    ).strip()
    assert meta == wheel.name.split("-")[1]
    assert not meta.startswith("0.0.0"), f"{meta}: the fallback version, not one from git"
    out = _run([str(bindir / "cradle"), "--version"], cwd=work, env=_env(bindir))
    assert out.split() == ["cradle", meta]
    api = _run([str(bindir / "python"), "-c", "import cradle; print(cradle.__version__)"], cwd=work, env=_env(bindir))
    assert api.strip() == meta


def test_cases_lists_every_case_of_the_data_files(installed):
    _, bindir, work = installed
    out = _run([str(bindir / "cradle"), "cases"], cwd=work, env=_env(bindir))
    # two tables: the two- and three-body cases, then the chain cases (each under a header line)
    listed = {
        line.split()[0] for line in out.splitlines() if line.strip() and not line.startswith(("case ", "chain case "))
    }
    cases = yaml.safe_load((REPO / "config" / "cases.yaml").read_text(encoding="utf-8"))
    expected = set(cases.get("three_body", {})) | set(cases.get("two_body", {})) | set(cases.get("chains", {}))
    assert expected and listed == expected


def test_collide_from_the_wheel_equals_the_package_under_test(installed):
    _, bindir, work = installed
    speeds = [0.3, 1.0, 1.5, 3.0]
    out = _run(
        [str(bindir / "cradle"), "collide", "--case", "hmu_cs_tk", "--velocity", *map(str, speeds), "--json"],
        cwd=work,
        env=_env(bindir),
    )
    rows = json.loads(out)
    assert len(rows) == len(speeds)
    ref = cradle.collide(cradle.load_library().case("hmu_cs_tk"), "current", np.array(speeds))
    for i, row in enumerate(rows):
        assert row["e_w12"] == pytest.approx(float(ref.e_w12[i]), rel=1e-12, abs=0)
        assert row["e_w23"] == pytest.approx(float(ref.e_w23[i]), rel=1e-12, abs=0)
        assert row["outcome"] == ref.outcome_names[i]

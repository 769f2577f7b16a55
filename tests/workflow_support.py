"""Helpers for the workflow tests: a throw-away copy of the workflow, and snakemake runs.

Not a test module. The workflow (Snakefile, workflow/, profiles/, the data files in
config/) is copied into a temporary directory with a test's own config/config.yaml, and
snakemake runs there as a subprocess (``sys.executable -m snakemake``, 2 cores).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DATA_FILES = ("materials.yaml", "oils.yaml", "cases.yaml")


def make_workdir(root: Path, config_text: str) -> Path:
    """A copy of the workflow under ``root`` whose config/config.yaml is ``config_text``."""
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    shutil.copy2(REPO / "Snakefile", root / "Snakefile")
    shutil.copytree(REPO / "workflow", root / "workflow", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(REPO / "profiles", root / "profiles")
    (root / "config").mkdir(exist_ok=True)
    for f in DATA_FILES:
        shutil.copy2(REPO / "config" / f, root / "config" / f)
    write_config(root, config_text)
    return root


def write_config(root: Path, config_text: str) -> None:
    (Path(root) / "config" / "config.yaml").write_text(textwrap.dedent(config_text), encoding="utf-8")


def snakemake_cmd(*args: str) -> list[str]:
    return [sys.executable, "-m", "snakemake", "-c2", *args]


def run_snakemake(root: Path, *args: str, timeout: float = 240) -> subprocess.CompletedProcess:
    return subprocess.run(snakemake_cmd(*args), cwd=root, capture_output=True, text=True, timeout=timeout)


_JOB_RE = re.compile(r"^\s*(?:local)?rule (\w+):\s*$")


def planned_jobs(output: str) -> list[tuple[str, dict[str, str], str]]:
    """(rule, wildcards, reason) of every job a snakemake run or dry run printed."""
    jobs = []
    current = None
    for line in output.splitlines():
        m = _JOB_RE.match(line)
        if m:
            current = [m.group(1), {}, ""]
            jobs.append(current)
            continue
        if current is None:
            continue
        s = line.strip()
        if s.startswith("wildcards:"):
            for item in s[len("wildcards:") :].split(","):
                k, _, v = item.strip().partition("=")
                current[1][k] = v
        elif s.startswith("reason:"):
            current[2] = s[len("reason:") :].strip()
    return [(r, w, why) for r, w, why in jobs]


def part_files(root: Path, study: str) -> list[Path]:
    """Parts under their final names (not the hidden temporaries of writes in progress)."""
    parts = (Path(root) / "results" / study / "parts").glob("*/*.nc")
    return sorted(p for p in parts if not p.name.startswith("."))

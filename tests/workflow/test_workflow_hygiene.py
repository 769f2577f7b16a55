"""The workflow's own hygiene: `snakemake --lint` reports nothing but the conda/container notes;
rules files hold rules and common.smk holds every function and shared global; every rule that runs
something has a log, a benchmark and resources; rule files are named after what they hold; and
building the DAG removes no file, even a part it must rebuild."""

from __future__ import annotations

import re
from pathlib import Path

from workflow_support import REPO, make_workdir, run_snakemake

RULES = REPO / "workflow" / "rules"
SMK = sorted(RULES.glob("*.smk"))
CONDA_NOTE = "Specify a conda environment or container for each rule."
_HEADER = re.compile(r"^(\s*)rule(?:\s+(\w+))?\s*:\s*$")


def _rule_blocks(path: Path) -> list[tuple[str, str]]:
    """(name, body) of every rule of a rules file (anonymous rules named '<anonymous>')."""
    lines = path.read_text().splitlines()
    out = []
    for i, line in enumerate(lines):
        m = _HEADER.match(line)
        if not m:
            continue
        indent, body = len(m.group(1)), []
        for nxt in lines[i + 1 :]:
            if nxt.strip() and len(nxt) - len(nxt.lstrip()) <= indent:
                break
            body.append(nxt)
        out.append((m.group(2) or "<anonymous>", "\n".join(body)))
    return out


def test_lint_reports_only_the_conda_notes(tmp_path):
    root = make_workdir(tmp_path / "w", (REPO / "config" / "config.yaml").read_text())
    proc = run_snakemake(root, "--lint")
    out = proc.stdout + proc.stderr
    titles = re.findall(r"^\s*\* (.+?):?\s*$", out, flags=re.M)
    assert titles, out[-3000:]
    assert {t.rstrip(":") for t in titles} == {CONDA_NOTE.rstrip(".") + "."}, out[-3000:]


def test_rules_files_hold_rules_and_common_holds_the_functions():
    for path in SMK:
        text = path.read_text()
        if path.name == "common.smk":
            assert not _rule_blocks(path), "common.smk holds no rule"
        else:
            assert not re.search(r"^\s*def \w+", text, flags=re.M), f"{path.name} defines a function"


def test_every_rule_that_runs_has_a_log_a_benchmark_and_resources():
    runs = 0
    for path in SMK:
        for name, body in _rule_blocks(path):
            if not re.search(r"^\s*(script|shell|run):", body, flags=re.M):
                continue  # a target rule: inputs only, nothing runs
            runs += 1
            for key in ("log:", "benchmark:", "resources:", "threads:"):
                assert re.search(rf"^\s*{key}", body, flags=re.M), f"{path.name}: rule {name} has no {key}"
            resources = body.split("resources:", 1)[1]
            assert "mem_mb=" in resources and "runtime=" in resources, f"{path.name}: rule {name}"
    assert runs >= 25  # the rules that run something (27 when written)


def test_shared_globals_are_declared_once_in_common():
    """A global that a rules file assigns is read by no other rules file (shared ones live in common.smk)."""
    assigned = {}
    for path in SMK:
        for name in re.findall(r"^([A-Z][A-Z0-9_]*)\s*(?:\+)?=", path.read_text(), flags=re.M):
            assigned.setdefault(name, set()).add(path.name)
    for name, files in assigned.items():
        assert len(files - {"common.smk"}) <= 1 and not (len(files) > 1 and "common.smk" in files), (name, files)
        (home,) = files if len(files) == 1 else (None,)
        if home in (None, "common.smk"):
            continue
        readers = [p.name for p in SMK if p.name != home and re.search(rf"\b{name}\b", p.read_text())]
        assert not readers, f"{name} is assigned in {home} and read in {readers}: declare it in common.smk"


def test_rule_files_are_named_after_what_they_hold():
    names = {p.stem: [n for n, _ in _rule_blocks(p)] for p in SMK}
    assert "benchmarks" not in names
    assert names["work_precision"][0] == "work_precision_study"
    assert names["regime_maps"][0] == "regime_map_study"
    assert names["bench"] == ["bench"]
    included = re.findall(r'^include: "workflow/rules/(\w+)\.smk"', (REPO / "Snakefile").read_text(), flags=re.M)
    assert sorted(included) == sorted(names)


CONFIG = """
studies:
  t:
    cases: [hmu_cs_tk]
    models: [current]
    velocity_m_s: {min: 0.5, max: 3.0, count: 8}
    jobs: split
"""


def test_building_the_dag_removes_no_file_and_names_a_corrupt_part(tmp_path):
    """A corrupt part is refused by name while the DAG is built (a non-dry run: --touch), and is
    not removed then; the old workflow removed it in its input function."""
    root = make_workdir(tmp_path / "w", CONFIG)
    part = root / "results" / "t" / "parts" / "hmu_cs_tk" / "p0_v0.nc"
    part.parent.mkdir(parents=True)
    part.write_bytes(b"CDF\x01 truncated")
    for args in (("--touch",), ("-n",)):
        proc = run_snakemake(root, *args, "results/t.nc")
        out = proc.stdout + proc.stderr
        assert proc.returncode != 0, out[-3000:]
        assert "results/t/parts/hmu_cs_tk/p0_v0.nc" in out and "cannot be read" in out and "remove it" in out
        assert part.read_bytes() == b"CDF\x01 truncated"

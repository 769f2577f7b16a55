"""JSON results of the simultaneous comparison record the data library they were computed from,
so a data edit reaches them under any --rerun-triggers (found by content, not by file times)."""

from __future__ import annotations

import json

import pytest
from workflow_support import REPO, make_workdir, run_snakemake

from cradle.config import validate
from cradle.io.provenance import digest
from cradle.io.yaml_strict import load_yaml_strict

TARGET = "results/simultaneous/compare/hmu_cs_tk.json"


def _write_rows(root, cases, data_digest):
    folder = root / "results" / "simultaneous" / "compare"
    folder.mkdir(parents=True, exist_ok=True)
    for case in cases:
        (folder / f"{case}.json").write_text(json.dumps({"case": case, "data_digest": data_digest}))


@pytest.mark.slow  # snakemake dry runs of the whole default workflow
def test_a_comparison_row_from_other_data_is_rebuilt_under_mtime_triggers(tmp_path):
    text = (REPO / "config" / "config.yaml").read_text(encoding="utf-8")
    root = make_workdir(tmp_path / "w", text)
    cfg = validate(load_yaml_strict(root / "config" / "config.yaml"), base_dir=root)
    cases = cfg.simultaneous.cases
    current = digest(cfg.raw_library)

    _write_rows(root, cases, "sha256:" + "0" * 64)
    config = root / "config" / "config.yaml"
    config.write_text(config.read_text(encoding="utf-8"), encoding="utf-8")  # the data edit, after the rows
    out = run_snakemake(root, "-n", "--rerun-triggers=mtime", TARGET)
    text_out = out.stdout + out.stderr
    assert out.returncode == 0, text_out[-3000:]
    assert "would rebuild" in text_out and "another data" in text_out and "hmu_cs_tk.json" in text_out

    _write_rows(root, cases, current)
    out = run_snakemake(root, "-n", "--rerun-triggers=mtime", TARGET)
    text_out = out.stdout + out.stderr
    assert out.returncode == 0, text_out[-3000:]
    assert "compare/hmu_cs_tk.json was computed from another data" not in text_out

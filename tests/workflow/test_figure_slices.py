"""Each figure job takes only its own slice of the `figures:` section: after editing one figure's
setting, a dry run schedules that figure only (and, for shared data, the jobs that read it).

No figure is computed: every output of the figures' DAG is made as a placeholder file (the
NetCDF ones carrying the digests the workflow checks), `snakemake --touch --forceall` records
the jobs' params as if they had run, and then dry runs after an edit list what would re-run."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import netCDF4
import pytest
import yaml
from workflow_support import REPO, make_workdir, planned_jobs, run_snakemake, write_config

from cradle.config import validate
from cradle.config.study import canonical_json
from cradle.io.provenance import digest

# several snakemake runs over the figures' DAG (--touch and dry runs), about a minute
pytestmark = pytest.mark.slow

CONFIG = (REPO / "config" / "config.yaml").read_text()
TARGETS = [f"results/figures/fig{n:02d}.{ext}" for n in range(5, 13) for ext in ("png", "pdf")]


def _placeholders(root: Path) -> None:
    proc = run_snakemake(root, "-n", *TARGETS)
    assert proc.returncode == 0, proc.stderr[-3000:]
    cfg = validate(yaml.safe_load(CONFIG), base_dir=str(root))
    library = digest(cfg.raw_library)
    datasets = {s.dataset_path("results"): s for s in cfg.studies.studies.values()}
    outputs = {p.strip() for line in re.findall(r"^\s*output: (.+)$", proc.stdout, flags=re.M) for p in line.split(",")}
    assert {t for t in TARGETS} <= outputs
    for path in sorted(outputs):
        f = root / path
        f.parent.mkdir(parents=True, exist_ok=True)
        if path.endswith(".nc"):
            with netCDF4.Dataset(f, "w") as nc:
                if path in datasets:
                    nc.setncattr("spec_digest", digest(json.loads(canonical_json(datasets[path].spec()))))
                nc.setncattr("data_digest", library)
        else:
            f.write_text("placeholder")


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    root = make_workdir(tmp_path_factory.mktemp("figs") / "w", CONFIG)
    _placeholders(root)
    proc = run_snakemake(root, "--touch", "--forceall", *TARGETS)
    assert proc.returncode == 0, proc.stderr[-3000:]
    proc = run_snakemake(root, "-n", *TARGETS)
    assert planned_jobs(proc.stdout + proc.stderr) == [], proc.stdout[-2000:]
    return root


def _after_edit(recorded, tmp_path, old, new):
    assert CONFIG.count(old) == 1
    root = tmp_path / "w"
    shutil.copytree(recorded, root, symlinks=True)
    write_config(root, CONFIG.replace(old, new))
    proc = run_snakemake(root, "-n", *TARGETS)
    assert proc.returncode == 0, proc.stdout[-3000:]
    jobs = planned_jobs(proc.stdout + proc.stderr)
    return sorted((r, w.get("fig", "")) for r, w, _ in jobs), {why for _, _, why in jobs}


def test_editing_figure_7s_setting_reruns_figure_7_only(recorded, tmp_path):
    jobs, why = _after_edit(recorded, tmp_path, "st_max_twobody: 30", "st_max_twobody: 25")
    assert jobs == [("figure", "fig07")]
    (reason,) = why  # the params are the slice: only this figure's setting differs
    assert reason.startswith("Params have changed") and '{"st_max_twobody":30.0}' in reason, reason


def test_editing_figure_8s_cases_reruns_figure_8_only(recorded, tmp_path):
    jobs, _ = _after_edit(
        recorded, tmp_path, "fig08_cases: [hmu_cs_tk, lmu_cs_tn]", "fig08_cases: [lmu_cs_tn, hmu_cs_tk]"
    )
    assert jobs == [("figure", "fig08")]


def test_editing_the_critical_grid_reruns_its_job_and_the_figures_drawing_it(recorded, tmp_path):
    jobs, _ = _after_edit(recorded, tmp_path, "n_grid: 250, rtol: 1.0e-10}", "n_grid: 200, rtol: 1.0e-10}")
    assert jobs == [("figure", f) for f in ("fig05", "fig07", "fig08", "fig10", "fig11", "fig12")] + [
        ("figure_critical", "")
    ]

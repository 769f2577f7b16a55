"""The calibration rule: a config section registers it in the default target; a bad key fails at
parse time naming the key, before any job."""

from __future__ import annotations

from workflow_support import make_workdir, planned_jobs, run_snakemake

BASE = """
studies:
  tiny:
    cases: [hmu_cs_tk]
    models: [current]
    p_gt_Pa: [5.5e+8]
    velocity_m_s: {min: 0.1, max: 2.0, count: 5}
"""


def test_calibration_section_adds_its_outputs_to_the_default_target(tmp_path):
    root = make_workdir(tmp_path / "w", BASE + "calibration: {cases: [hmu_cs_tk, lmu_cs_tn]}\n")
    proc = run_snakemake(root, "-n")
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout + proc.stderr
    assert "calibration_study" in [j[0] for j in planned_jobs(out)]
    for path in ("results/calibration.nc", "results/calibration.md", "results/figures/calibration.png"):
        assert path in out
    assert not (root / "results").exists()


def test_no_calibration_section_no_calibration_job(tmp_path):
    root = make_workdir(tmp_path / "w", BASE)
    proc = run_snakemake(root, "-n")
    assert proc.returncode == 0, proc.stderr
    assert "calibration_study" not in [j[0] for j in planned_jobs(proc.stdout + proc.stderr)]


def test_bad_calibration_key_fails_before_any_job(tmp_path):
    root = make_workdir(tmp_path / "w", BASE + "calibration: {p_gt_Pa: {lower: 9.0e+8, upper: 2.0e+8}}\n")
    proc = run_snakemake(root, "-n")
    assert proc.returncode != 0
    assert "calibration.p_gt_Pa" in proc.stdout + proc.stderr
    assert not (root / "results").exists()

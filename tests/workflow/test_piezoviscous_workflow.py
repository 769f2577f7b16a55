"""The `piezoviscous` workflow target: named only, never in the default run; Table 2 and the report
read its results when they exist or are being built."""

from workflow_support import make_workdir, planned_jobs, run_snakemake

BASE = """
studies:
  table2:
    cases: [hmu_cs_tk]
    models: [current]
    p_gt_Pa: [5.5e+8]
    velocity_m_s: {min: 0.1, max: 2.0, count: 5}
    table: true
piezoviscous:
  cases: [hmu_cs_tk, lmu_cs_tn]
  three_body_cases: [hmu_cs_tk]
  two_body_cases: [tb_hmu_ss]
"""


def _jobs(proc):
    return [j[0] for j in planned_jobs(proc.stdout + proc.stderr)]


def test_default_run_needs_no_piezoviscous_job(tmp_path):
    root = make_workdir(tmp_path / "w", BASE)
    proc = run_snakemake(root, "-n")
    assert proc.returncode == 0, proc.stderr
    jobs = _jobs(proc)
    assert "table2_extended" in jobs
    assert not [j for j in jobs if j.startswith("piezoviscous")]
    assert not (root / "results").exists()


def test_named_target_builds_the_study_and_feeds_table2(tmp_path):
    root = make_workdir(tmp_path / "w", BASE)
    proc = run_snakemake(root, "-n", "piezoviscous")
    assert proc.returncode == 0, proc.stderr
    jobs = _jobs(proc)
    assert jobs.count("piezoviscous_case") == 2
    for rule in (
        "piezoviscous_two_body",
        "piezoviscous_three_body_ew",
        "piezoviscous_collect",
        "piezoviscous_figures",
        "table2_extended",
    ):
        assert rule in jobs
    out = proc.stdout + proc.stderr
    for path in ("results/piezoviscous.nc", "results/piezoviscous/st_c_viscosity.png"):
        assert path in out
    # table2_extended waits for the ehd-pv table: it runs after piezoviscous_collect
    assert "results/piezoviscous/table2_ehd_pv.csv" in out.split("rule table2_extended")[1].split("rule ")[0]


def test_bad_piezoviscous_key_fails_before_any_job(tmp_path):
    root = make_workdir(tmp_path / "w", BASE + "  n_grid: 1\n")
    proc = run_snakemake(root, "-n")
    assert proc.returncode != 0
    assert "piezoviscous.n_grid" in proc.stdout + proc.stderr

"""An interrupted run loses nothing.

A real `snakemake` run of a study slow enough to interrupt (time integration with Radau)
is killed by process id in the middle of its sweep (SIGKILL to its process group: snakemake
and the jobs it started die at once, as on a crash or `kill -9`). Then:
every file under its final name is a complete dataset (writes are atomic); re-running
(after `snakemake --unlock`, which a hard kill requires) completes, runs the missing parts
and no others (except a part whose job finished between its rename and snakemake's own
bookkeeping, which snakemake marks incomplete and the default profile re-runs), leaves
the complete parts untouched, and the final dataset is identical to an uninterrupted
computation of the whole study (every part in one process, then merged).
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time

import pytest
import xarray as xr
from workflow_support import make_workdir, part_files, planned_jobs, run_snakemake, snakemake_cmd

CONFIG = """
studies:
  slow:
    cases: [hmu_cs_tk, lmu_ss_tn]
    models: [current]
    solver: ode
    ode: {method: Radau, rtol: 1.0e-7}
    velocity_m_s: {min: 0.4, max: 3.0, count: 16}
    velocity_blocks: 4
"""
N_PARTS = 8
REFERENCE = """
import sys, yaml
from cradle.io.datasets import merge_parts, write_dataset
from cradle.config.study import load_studies
from cradle.runner.study import run_part
root, out = sys.argv[1], sys.argv[2]
study = load_studies(yaml.safe_load(open(root + "/config/config.yaml")), base_dir=root)["slow"]
write_dataset(merge_parts([run_part(study.job_spec(*job))[0] for job in study.jobs()], study.spec()), out)
"""


def _open(path):
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return ds.load()


@pytest.mark.slow
def test_killed_run_resumes_and_equals_an_uninterrupted_run(tmp_path):
    root = make_workdir(tmp_path / "interrupted", CONFIG)
    with open(tmp_path / "first.log", "w") as log:
        proc = subprocess.Popen(
            snakemake_cmd("results/slow.nc"), cwd=root, stdout=log, stderr=subprocess.STDOUT, start_new_session=True
        )
        # kill once snakemake has recorded two finished sweep jobs, with others in flight
        deadline = time.monotonic() + 180
        while proc.poll() is None and time.monotonic() < deadline:
            if (tmp_path / "first.log").read_text().count("Finished jobid") >= 2:
                break
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGKILL)  # the process group id is snakemake's pid
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL, (tmp_path / "first.log").read_text()

    survivors = part_files(root, "slow")
    assert 2 <= len(survivors) < N_PARTS, "the kill must land mid-sweep"
    assert not (root / "results/slow.nc").exists()
    stamps = {p: (p.stat().st_ino, p.stat().st_mtime_ns) for p in survivors}
    for p in survivors:  # nothing half-written under a final name
        ds = _open(p)
        assert ds.sizes["velocity"] == 4 and ds.attrs["study"] == "slow"

    unlock = run_snakemake(root, "--unlock")
    assert unlock.returncode == 0, unlock.stderr
    # Which complete-looking parts does snakemake consider incomplete (job killed after the
    # rename, before its bookkeeping)? Without the profile's rerun-incomplete it lists them.
    probe = run_snakemake(root, "--workflow-profile", "none", "-n", "results/slow.nc")
    probe_out = probe.stdout + probe.stderr
    incomplete = set()
    if probe.returncode != 0:
        assert "incomplete" in probe_out.lower(), probe_out
        incomplete = {root / m for m in re.findall(r"results/slow/parts/\S+?\.nc", probe_out)}
        assert incomplete <= set(survivors), probe_out
    rerun = run_snakemake(root, "results/slow.nc")
    out = rerun.stdout + rerun.stderr
    assert rerun.returncode == 0, out
    jobs = planned_jobs(out)
    rebuilt = {
        root / f"results/slow/parts/{w['case']}/p{w['pblock']}_v{w['vblock']}.nc": why
        for r, w, why in jobs
        if r == "sweep"
    }
    missing = {root / f"results/slow/parts/{c}/p0_v{v}.nc" for c in ("hmu_cs_tk", "lmu_ss_tn") for v in range(4)} - set(
        survivors
    )
    print(
        f"interrupt: {len(survivors)} of {N_PARTS} parts survived, {len(incomplete)} marked incomplete, "
        f"{len(rebuilt)} rebuilt"
    )
    assert len(rebuilt) < N_PARTS  # some finished work survived the kill and was kept
    assert set(rebuilt) == missing | incomplete, (missing, incomplete, rebuilt)
    for p, stamp in stamps.items():
        if p not in rebuilt:
            assert (p.stat().st_ino, p.stat().st_mtime_ns) == stamp, f"{p} was rewritten"
    assert len(part_files(root, "slow")) == N_PARTS
    assert list((root / "results").rglob("*.tmp.nc")) == []

    # The uninterrupted run: the whole study computed in one go, in one process, with the
    # single-threaded BLAS that snakemake gives a `threads: 1` job (the thread count changes
    # the ode solver's linear algebra at the 1e-16 level).
    ref = tmp_path / "reference.nc"
    env = os.environ | {
        k: "1"
        for k in (
            "OMP_NUM_THREADS",
            "OPENBLAS_NUM_THREADS",
            "MKL_NUM_THREADS",
            "GOTO_NUM_THREADS",
            "VECLIB_MAXIMUM_THREADS",
            "NUMEXPR_NUM_THREADS",
        )
    }
    subprocess.run([sys.executable, "-c", REFERENCE, str(root), str(ref)], check=True, env=env)
    b = _open(ref)
    a = _open(root / "results/slow.nc")
    xr.testing.assert_identical(a.drop_attrs(), b.drop_attrs())
    # the same attributes, digests of the study included; only the times differ
    when = ("history", "date_created")
    assert {k: v for k, v in a.attrs.items() if k not in when} == {k: v for k, v in b.attrs.items() if k not in when}
    # the lanes flagged are the fast ones outside the models' validity (Re), no numerical failure
    assert (a["solver"] == "ode").all()
    assert ((a["flagged"] > 0) == (a["outside_validity"] > 0)).all()
    assert int(a["marginal"].sum()) == 0 and int((a["solver_status"] != 0).sum()) == 0

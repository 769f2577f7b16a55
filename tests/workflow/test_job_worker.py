"""The workflow's job worker (workflow/scripts/_job_worker.py): a script job handed to it runs in a
fork of the worker with the job's own working directory, environment, stdout/stderr and exit
status, and its CPU seconds are appended to the job's log (a fork that dies fails the job, which is
not run again); a job runs by itself where no worker answers, where it asks for more than one
thread, and inside the worker (no second hand-off);
stopping the worker removes its socket; a kernel group is loaded into the worker once its warm-up
marker exists."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import _job_worker  # workflow/scripts (conftest puts it on sys.path)
import pytest

SCRIPTS = Path(_job_worker.__file__).resolve().parent

# what Snakemake's preamble provides a script: a `snakemake` object and `__real_file__`
JOB = textwrap.dedent(
    """
    import os, sys, types
    sys.path.insert(0, {scripts!r})
    snakemake = types.SimpleNamespace(threads={threads}, log=[{log!r}])
    __real_file__ = __file__
    from _job_worker import delegate_job
    if not os.environ.get("CRADLE_IN_JOB_WORKER"):
        with open("client.txt", "w") as fh:
            fh.write(str(os.getpid()))
    delegate_job()
    with open("where.txt", "w") as fh:
        fh.write(f"{{os.getpid()}} {{os.environ.get('CRADLE_IN_JOB_WORKER', '')}} {{os.environ.get('JOB_MARK', '')}}")
    print("to stdout")
    if os.environ.get("JOB_KILL") and os.environ.get("CRADLE_IN_JOB_WORKER"):
        with open("runs.txt", "a") as fh:
            fh.write("ran\\n")
        os.kill(os.getpid(), 9)
    if os.environ.get("JOB_FAIL"):
        raise RuntimeError("the job failed")
    sys.exit(3)
    """
)


@pytest.fixture(scope="module")
def worker():
    started = _job_worker.start(wait_s=120.0)
    assert started is not None
    proc, path = started
    yield path
    _job_worker.stop(proc, path)
    assert not os.path.exists(path) and proc.returncode is not None


def _job(tmp_path: Path, path: str, threads: int = 1, **env) -> tuple[subprocess.CompletedProcess, list[str], str]:
    log = tmp_path / "job.log"
    script = tmp_path / "job.py"
    script.write_text(JOB.format(scripts=str(SCRIPTS), threads=threads, log=str(log)))
    full_env = {k: v for k, v in os.environ.items() if k != _job_worker.IN_WORKER_ENV}
    full_env.update({_job_worker.SOCKET_ENV: path, "JOB_MARK": "mark", **env})
    proc = subprocess.run([sys.executable, str(script)], cwd=tmp_path, env=full_env, capture_output=True, text=True)
    where = (tmp_path / "where.txt").read_text().split(" ")
    return proc, where, log.read_text() if log.exists() else ""


def test_a_job_runs_in_a_fork_of_the_worker_with_its_own_directory_environment_and_exit_status(tmp_path, worker):
    proc, (pid, in_worker, mark), log = _job(tmp_path, worker)
    assert proc.returncode == 3, proc.stderr
    assert in_worker == "1" and mark == "mark"  # the job's environment, in the worker
    assert pid != (tmp_path / "client.txt").read_text()  # another process: the fork
    assert "to stdout" in proc.stdout  # its stdout is the job's
    assert log.startswith("job worker: run in a fork of the job worker,") and log.rstrip().endswith("s CPU")


def test_a_failing_job_reports_its_traceback_on_the_jobs_stderr_and_fails(tmp_path, worker):
    proc, (_, in_worker, _), _ = _job(tmp_path, worker, JOB_FAIL="1")
    assert in_worker == "1"
    assert proc.returncode == 1 and "RuntimeError: the job failed" in proc.stderr


def test_a_job_whose_fork_dies_fails_and_is_not_run_again(tmp_path, worker):
    proc, _, _ = _job(tmp_path, worker, JOB_KILL="1")
    assert proc.returncode == 1 and "ended without an exit status" in proc.stderr
    assert (tmp_path / "runs.txt").read_text() == "ran\n"


def test_a_job_runs_by_itself_without_a_worker_or_with_several_threads(tmp_path, worker):
    for path, threads in ((str(tmp_path / "no-such-socket"), 1), ("off", 1), (worker, 2)):
        proc, (_, in_worker, mark), log = _job(tmp_path, path, threads=threads)
        assert proc.returncode == 3 and in_worker == "" and mark == "mark", (path, threads, proc.stderr)
        assert log == ""
    proc, (_, in_worker, _), _ = _job(tmp_path, worker, OMP_NUM_THREADS="2")
    assert proc.returncode == 3 and in_worker == ""


def test_the_worker_is_not_started_when_switched_off(monkeypatch):
    monkeypatch.setenv(_job_worker.SOCKET_ENV, "off")
    assert _job_worker.start() is None


def test_a_worker_late_to_listen_is_kept_or_stopped_as_asked():
    # a wait far shorter than its imports: kept, it listens later (the workflow's start), or stopped
    started = _job_worker.start(wait_s=1e-3, stop_if_late=False)
    assert started is not None
    proc, path = started
    try:
        assert proc.poll() is None
        for _ in range(6000):  # up to two minutes on a loaded machine
            if os.path.exists(path):
                break
            time.sleep(0.02)
        assert os.path.exists(path) and proc.poll() is None
    finally:
        _job_worker.stop(proc, path)
    assert not os.path.exists(path) and proc.returncode is not None
    assert _job_worker.start(wait_s=1e-3) is None


def test_the_worker_loads_a_kernel_group_once_its_warm_up_marker_exists(tmp_path):
    marker = tmp_path / "compiled_ode.txt"
    started = _job_worker.start(markers={"compiled_ode": str(marker)}, wait_s=120.0)
    assert started is not None
    proc, path = started
    try:
        probe = tmp_path / "probe.py"
        probe.write_text(
            textwrap.dedent(
                f"""
                import sys, types
                sys.path.insert(0, {str(SCRIPTS)!r})
                snakemake = types.SimpleNamespace(threads=1, log=[])
                __real_file__ = __file__
                from _job_worker import delegate_job
                delegate_job()
                mod = sys.modules.get("cradle.solvers.ode.compiled")
                sys.exit(10 + len(mod._lanes.signatures) if mod is not None else 9)
                """
            )
        )
        env = {k: v for k, v in os.environ.items() if k != _job_worker.IN_WORKER_ENV}
        env[_job_worker.SOCKET_ENV] = path

        def probe_code() -> int:
            return subprocess.run([sys.executable, str(probe)], cwd=tmp_path, env=env).returncode

        assert probe_code() in (9, 10)  # no marker: the group is not loaded in the worker
        marker.write_text("warm\n")
        assert probe_code() > 10  # the worker loaded it before forking this job
    finally:
        _job_worker.stop(proc, path)

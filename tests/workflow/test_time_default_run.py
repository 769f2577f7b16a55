"""tools/time_default_run.py: the CPU of the Snakemake process itself, apart from its children."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys

import pytest
from workflow_support import REPO

_spec = importlib.util.spec_from_file_location("time_default_run", REPO / "tools" / "time_default_run.py")
time_default_run = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(time_default_run)


@pytest.mark.slow  # runs Snakemake on a one-rule workflow
def test_the_snakemake_process_records_its_own_cpu_without_its_childrens(tmp_path):
    """A child that burns CPU is not counted in the process's own figure (RUSAGE_SELF)."""
    own = tmp_path / "own.txt"
    (tmp_path / "burn.py").write_text(
        "import time\nt = time.process_time()\nwhile time.process_time() - t < 1.0:\n    pass\n"
    )
    snakefile = tmp_path / "Snakefile"
    snakefile.write_text(f'rule burn:\n    output: "done"\n    shell: "{sys.executable} burn.py && touch done"\n')
    proc = subprocess.Popen(
        [
            sys.executable,
            "-c",
            time_default_run._SNAKEMAKE_RECORDING_OWN_CPU,
            str(own),
            "-c1",
            "-s",
            str(snakefile),
            "-d",
            str(tmp_path),
            "-q",
        ],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
    )
    output = proc.stdout.read().decode()
    _, status, usage = os.wait4(proc.pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0, output[-3000:]
    assert (tmp_path / "done").exists()
    own_cpu = float(own.read_text())
    total_cpu = usage.ru_utime + usage.ru_stime  # the process and every child it waited for
    assert own_cpu > 0.0
    assert total_cpu - own_cpu >= 0.9, (own_cpu, total_cpu)  # the child's second is not its own


def test_outside_the_jobs_is_the_total_less_the_warm_ups_and_the_worker_jobs():
    jobs = [(10.0, "a.log"), (2.5, "b.log")]
    assert time_default_run.outside_jobs_cpu(100.0, [(20.0, "compiled/ehd-1.log")], jobs) == 100.0 - 20.0 - 12.5
    assert time_default_run.outside_jobs_cpu(30.0, [], []) == 30.0
    # a warm-up the worker ran is one of its jobs: counted once (the cold run gave -88.8 s otherwise)
    jobs = [(54.8, "compiled/ehd-1.log"), (37.6, "benchmarks/work_precision.log")]
    warm_ups = [(54.8, "compiled/ehd-1.log"), (6.0, "compiled/compiled_ode-2.log")]
    assert time_default_run.outside_jobs_cpu(120.0, warm_ups, jobs) == pytest.approx(
        120.0 - 54.8 - 37.6 - 6.0, abs=1e-12
    )

"""The order of the default run on two cores: the kernel warm-ups first, the longest jobs before
the short ones, and no job waiting for a kernel group it does not run."""

from __future__ import annotations

import re
import subprocess
import sys
import textwrap

import pytest
from workflow_support import REPO, make_workdir, run_snakemake

pytestmark = pytest.mark.slow  # a dry run of the real workflow; a fresh interpreter running kernels
_JOB = re.compile(r"^(?:local)?rule (\w+):\s*$")
LONG_JOBS = ("work_precision_study", "simultaneous_work_precision", "grid_error")


def _dry_run_jobs(tmp_path) -> list[dict]:
    root = make_workdir(tmp_path / "w", (REPO / "config" / "config.yaml").read_text())
    proc = run_snakemake(root, "-n")
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs: list[dict] = []
    for line in (proc.stdout + proc.stderr).splitlines():
        m = _JOB.match(line)
        if m:
            jobs.append({"rule": m.group(1), "input": [], "priority": 0})
        elif jobs and line.strip().startswith("input:"):
            jobs[-1]["input"] = [s.strip() for s in line.split(":", 1)[1].split(",")]
        elif jobs and line.strip().startswith("priority:"):
            jobs[-1]["priority"] = float(line.split(":", 1)[1])
    assert jobs
    return jobs


def _groups(job) -> set[str]:
    return {m.group(1) for f in job["input"] if (m := re.fullmatch(r"results/compiled/(\w+)-[0-9a-f]{16}\.txt", f))}


def test_kernel_warm_ups_first_then_the_longest_jobs(tmp_path):
    jobs = _dry_run_jobs(tmp_path)
    compile_jobs = [j for j in jobs if j["rule"] == "compile_kernels"]
    others = [j for j in jobs if j["rule"] != "compile_kernels"]
    assert len(compile_jobs) >= 4 and others
    assert min(j["priority"] for j in compile_jobs) > max(j["priority"] for j in others)
    long_jobs = [j for j in others if j["rule"] in LONG_JOBS]
    short = [j for j in others if j["rule"] not in LONG_JOBS]
    assert {j["rule"] for j in long_jobs} == set(LONG_JOBS)
    assert min(j["priority"] for j in long_jobs) > max(j["priority"] for j in short)
    # the kernel groups each long job waits for are the ones it runs
    groups = {}
    for j in long_jobs:
        groups.setdefault(j["rule"], set()).update(_groups(j))
    assert groups == {
        "work_precision_study": {"closed_form", "compiled_ode"},
        "simultaneous_work_precision": {"simultaneous"},
        "grid_error": {"ehd"},
    }


def test_the_simultaneous_work_precision_runs_no_closed_form_kernel():
    """Why its job does not wait for the closed-form warm-up: none of those kernels is called."""
    code = textwrap.dedent(
        """
        import sys
        import numba
        import cradle
        from cradle.analysis.simultaneous import work_precision
        from cradle.solvers.simultaneous.model import SimultaneousOptions
        ref = SimultaneousOptions(method="compiled_radau", rtol=1e-8)
        work_precision(cradle.load_library().case("hmu_cs_tk"), [3.0], methods=("compiled_radau", "RK45"),
                       rtols=(1e-4,), reference=ref)
        used = [f"{n}.{k}" for n, mod in list(sys.modules.items()) if n.startswith("cradle.solvers.closed_form")
                for k, v in vars(mod).items() if isinstance(v, numba.core.registry.CPUDispatcher) and v.signatures]
        loaded = any(n.startswith("cradle.solvers.closed_form") for n in sys.modules)
        print("loaded" if loaded else "not loaded", used)
        """
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=REPO)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.strip().endswith("[]"), out.stdout


def test_the_closed_form_warm_up_covers_what_the_calibration_job_runs():
    """After the warm-up of its one kernel group, the calibration study adds no specialisation to
    any compiled function: on a cold cache its compile happens in the warm-up job, once."""
    code = textwrap.dedent(
        """
        import gc
        import yaml
        from numba.core.registry import CPUDispatcher
        from cradle.analysis.calibration import calibration_study
        from cradle.config import validate
        from cradle.solvers.compiled.warmup import warm_up

        def signatures():
            return {(d.py_func.__module__, d.py_func.__qualname__, str(s))
                    for d in gc.get_objects() if isinstance(d, CPUDispatcher) for s in d.signatures}

        cfg = validate(yaml.safe_load(open("config/config.yaml")), base_dir=".")
        warm_up("closed_form")
        before = signatures()
        calibration_study(cfg.calibration)
        print(sorted(f"{m}.{q}" for m, q, _ in signatures() - before))
        """
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=REPO)
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.strip().splitlines()[-1] == "[]", out.stdout

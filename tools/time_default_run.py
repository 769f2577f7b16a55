"""Time the default workflow run on a fresh clone: wall time and CPU time (user + sys) of
`snakemake -c2` and every job it started, as `NAME VALUE UNIT` lines like `cradle bench`.

    python tools/time_default_run.py            # cold: an empty numba cache (first run on a machine)
    python tools/time_default_run.py --warm     # numba's cache as this machine has it
    python tools/time_default_run.py --keep out # keep the clone (results, logs, benchmarks) in out/
    python tools/time_default_run.py --output results/default_run.txt   # also write the lines there

The docs' performance page (docs/gen_results.py) shows results/default_run.txt beside the
`cradle bench` lines of results/bench.txt (`snakemake -c2 bench`).

The clone is of the committed HEAD of this repository (uncommitted edits are not timed; the
script says so). cradle is imported from the clone (PYTHONPATH), so the code timed is the
clone's. CPU time comes from the kernel's accounting of the snakemake process and all the
processes it waited for (os.wait4), not from Snakemake's benchmark files, whose cpu_time
samples a running job and misses short ones. Run it on a quiet machine: with other work on
the cores the wall time grows and the CPU time a little (shared caches). The single-core reference
workload of cradle.machine_reference (machine_reference_s) is timed before and after the run, so
that the figures can be compared across machines as multiples of it.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _load() -> str:
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:
        return "unknown"


def machine_reference_s() -> tuple[float, float]:
    """(wall, CPU) seconds of the single-core reference workload of cradle.machine_reference (the
    figures the targets are scaled by)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    r = subprocess.run(
        [sys.executable, "-m", "cradle.machine_reference"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    words = r.stdout.split()
    return float(words[1]), float(words[4])


#: Runs Snakemake's command line in this process and, at its exit, writes the process's own CPU
#: seconds (user + sys, its children excluded) to the file named by the first argument: the CPU
#: of Snakemake itself (parsing, the DAG, scheduling), apart from its jobs and the job worker.
_SNAKEMAKE_RECORDING_OWN_CPU = """
import atexit, resource, sys
own_cpu_file = sys.argv.pop(1)
def _record():
    ru = resource.getrusage(resource.RUSAGE_SELF)
    with open(own_cpu_file, "w") as fh:
        fh.write(f"{ru.ru_utime + ru.ru_stime:.3f}\\n")
atexit.register(_record)
sys.argv[0] = "snakemake"
from snakemake.cli import main
main()
"""


def outside_jobs_cpu(total_cpu: float, warm_ups: list[tuple[float, str]], jobs_cpu: list[tuple[float, str]]) -> float:
    """CPU seconds of a run spent outside its jobs' work: the whole run's less the jobs the worker
    ran and the kernel warm-up jobs that ran by themselves (Snakemake itself, the job worker's imports
    and kernel loads, each job's waiting client, and any other job that ran by itself).

    ``warm_ups`` and ``jobs_cpu``: (CPU seconds, log path) of each; a warm-up run by the worker is
    among ``jobs_cpu`` and is counted once."""
    in_worker = {log for _, log in jobs_cpu}
    return total_cpu - sum(c for c, _ in jobs_cpu) - sum(c for c, log in warm_ups if log not in in_worker)


def time_run(clone: Path, cores: int, warm: bool, scratch: Path) -> dict[str, float | str]:
    env = dict(os.environ, PYTHONPATH=str(clone) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    if not warm:
        env["NUMBA_CACHE_DIR"] = str(scratch / "numba-cache")  # empty: every kernel is compiled
    log = clone / "time_default_run.log"
    own_cpu_file = scratch / "snakemake_own_cpu.txt"
    load_before = _load()
    t0 = time.perf_counter()
    with open(log, "w") as fh:
        proc = subprocess.Popen(
            [sys.executable, "-c", _SNAKEMAKE_RECORDING_OWN_CPU, str(own_cpu_file), f"-c{cores}"],
            cwd=clone,
            env=env,
            stdout=fh,
            stderr=subprocess.STDOUT,
        )
        _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    text = log.read_text()
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"snakemake failed (exit {os.waitstatus_to_exitcode(status)}); see {log}\n{text[-3000:]}")
    steps = re.findall(r"(\d+) of (\d+) steps \(100%\) done", text)
    # CPU of each kernel warm-up job (its marker), by its log's path under results/logs
    warm_ups = []
    for marker in sorted((clone / "results" / "compiled").glob("*.txt")):
        m = re.search(r"cpu_seconds: ([\d.]+)", marker.read_text())
        warm_ups.append((float(m.group(1)) if m else 0.0, f"compiled/{marker.stem}.log"))
    compile_cpu = sum(c for c, _ in warm_ups)
    # CPU of each job the workflow's job worker ran (the last line of its log; Snakemake's
    # benchmark file of such a job measures the waiting job, not the work)
    jobs_cpu = []
    for job_log in sorted((clone / "results" / "logs").rglob("*.log")):
        m = re.search(r"job worker: .*?([\d.]+) s CPU", job_log.read_text())
        if m:
            jobs_cpu.append((float(m.group(1)), str(job_log.relative_to(clone / "results" / "logs"))))
    try:
        own_cpu = float(own_cpu_file.read_text().split()[0])
    except (OSError, ValueError, IndexError):
        own_cpu = float("nan")
    return {
        "jobs_cpu": sorted(jobs_cpu, reverse=True),
        "wall": wall,
        "cpu": usage.ru_utime + usage.ru_stime,
        "snakemake_own_cpu": own_cpu,
        "user": usage.ru_utime,
        "sys": usage.ru_stime,
        "jobs": float(steps[-1][1]) if steps else float("nan"),
        "compile_cpu": compile_cpu,
        "warm_ups": warm_ups,
        "load_before": load_before,
        "load_after": _load(),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--warm", action="store_true", help="use numba's cache as it is (default: an empty one)")
    ap.add_argument("--cores", type=int, default=2, help="snakemake --cores (default: 2)")
    ap.add_argument("--keep", metavar="DIR", help="keep the clone with its results in DIR (default: removed)")
    ap.add_argument("--output", metavar="FILE", help="also write the lines to FILE (default: only print them)")
    args = ap.parse_args(argv)

    dirty = subprocess.run(
        ["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.strip()
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.strip()
    with tempfile.TemporaryDirectory(prefix="cradle-timed-") as tmp:
        scratch = Path(tmp)
        clone = Path(args.keep).resolve() if args.keep else scratch / "clone"
        if clone.exists():
            sys.exit(f"{clone} exists; name a new folder for --keep")
        subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
        ref_start = machine_reference_s()
        r = time_run(clone, args.cores, args.warm, scratch)
        ref_end = machine_reference_s()
        if not args.keep:
            shutil.rmtree(clone)
    mode = "warm" if args.warm else "cold"
    lines = [
        f"# default run of commit {commit}{' (the working tree has uncommitted edits, not timed)' if dirty else ''}, "
        f"snakemake -c{args.cores}, {mode} numba cache, {time.strftime('%Y-%m-%d %H:%M %Z')}; load average "
        f"before {r['load_before']}, after {r['load_after']}",
        f"default_run_{mode}_wall_s {r['wall']:.1f} s",
        f"default_run_{mode}_cpu_s {r['cpu']:.1f} s",
        f"# user {r['user']:.1f} s, sys {r['sys']:.1f} s; {r['jobs']:.0f} jobs; "
        f"kernel warm-up (compile or cache load) {r['compile_cpu']:.1f} s CPU of it",
        f"machine_reference_s {ref_start[0]:.4f} s",
        f"machine_reference_cpu_s {ref_start[1]:.4f} s",
        f"machine_reference_at_end_s {ref_end[0]:.4f} s",
        f"machine_reference_cpu_at_end_s {ref_end[1]:.4f} s",
    ]
    if r["jobs_cpu"]:
        top = ", ".join(f"{name.removesuffix('.log')} {cpu:.1f}" for cpu, name in r["jobs_cpu"][:8])
        lines.append(
            f"# {len(r['jobs_cpu'])} jobs run by the job worker, {sum(c for c, _ in r['jobs_cpu']):.1f} s CPU "
            f"in all; the largest (s CPU): {top}"
        )
    outside = outside_jobs_cpu(r["cpu"], r["warm_ups"], r["jobs_cpu"])
    lines += [
        f"default_run_{mode}_outside_jobs_cpu_s {outside:.1f} s",
        f"# of it the snakemake process itself {r['snakemake_own_cpu']:.1f} s CPU (parse, DAG, scheduling); the "
        "rest: the job worker's imports and kernel loads, the jobs' clients, jobs run by themselves",
    ]
    print("\n".join(lines))
    if args.output:
        out = Path(args.output)
        old = out.read_text().splitlines() if out.exists() else []
        # one block per mode: a new cold (warm) timing replaces the old one
        keep, block = [], []
        for line in old + [""]:
            if line.startswith("# default run of commit") or line == "":
                if block and f", {mode} numba cache" not in block[0]:
                    keep += block
                block = [line] if line else []
            else:
                block.append(line)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text("\n".join(keep + lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

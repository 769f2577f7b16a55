"""CPU time of compiling each numba kernel group on an empty cache, as `NAME VALUE UNIT` lines
like `cradle bench`:
    python tools/time_compile.py                  # every group, one fresh interpreter each
    python tools/time_compile.py closed_form ehd  # some of them
    python tools/time_compile.py --output results/compile.txt   # also write the lines to FILE
Each group is compiled by its warm-up (cradle.solvers.compiled.warmup, what the workflow's
compile_kernels jobs run) in a fresh interpreter. All of them share one NUMBA_CACHE_DIR, empty at
the start, in the workflow's order: a group whose kernels call another group's
(cradle.solvers.compiled.groups.GROUP_CALLS, e.g. the ODE solvers' closed-form reference) comes
after that group and finds its kernels in the cache, as in a cold workflow run, so
`compile_cpu_s_total` counts every kernel once: what a cold cache costs. A called group that was
not asked for is compiled first, uncounted (a comment line says so).
`compile_cpu_s_<group>` is the CPU time (user + sys) of the warm-up call, `process_cpu_s_<group>`
that of the whole interpreter (imports included).
NUMBA_OPT (numba's LLVM optimisation level), when set, reaches the children; the header names
the level. The single-core reference workload (cradle.machine_reference; its CPU time,
machine_reference_cpu_s, since these figures are CPU times) is timed before and after, so that
the figures can be compared across machines as multiples of it.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_CHILD = """
import sys, time
t0 = time.process_time()
from cradle.solvers.compiled.warmup import warm_up
print("warm_up", warm_up(sys.argv[1]), time.process_time() - t0)
"""


def _env(**extra: str) -> dict[str, str]:
    return dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), **extra)


def machine_reference_cpu_s() -> float:
    r = subprocess.run(
        [sys.executable, "-m", "cradle.machine_reference"], env=_env(), capture_output=True, text=True, check=True
    )
    return float(r.stdout.split()[4])  # the CPU time: these figures are CPU times


def compile_group(group: str, cache: str) -> tuple[float, float]:
    """(CPU s of the warm-up call, CPU s of the whole interpreter) with numba's cache in ``cache``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = subprocess.run(
        [sys.executable, "-c", _CHILD, group],
        env=_env(NUMBA_CACHE_DIR=cache),
        capture_output=True,
        text=True,
        check=False,
    )
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode:
        sys.exit(f"warm-up of {group} failed:\n{r.stderr[-3000:]}")
    whole = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return float(r.stdout.split()[1]), whole


def workflow_order(groups: list[str], calls: dict[str, tuple[str, ...]]) -> list[str]:
    """``groups`` and the groups they call, each after the groups it calls (else as given)."""
    order: list[str] = []

    def visit(g: str) -> None:
        if g not in order:
            for called in calls.get(g, ()):
                visit(called)
            order.append(g)

    for g in groups:
        visit(g)
    return order


def main(argv: list[str] | None = None) -> int:
    from cradle.solvers.compiled.groups import GROUP_CALLS, GROUP_FILES

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("groups", nargs="*", help=f"kernel groups (default: all of {', '.join(GROUP_FILES)})")
    ap.add_argument("--output", metavar="FILE", help="also write the lines to FILE")
    args = ap.parse_args(argv)
    groups = args.groups or list(GROUP_FILES)
    for g in groups:
        if g not in GROUP_FILES:
            sys.exit(f"unknown kernel group {g!r}; known: {', '.join(GROUP_FILES)}")
    load = " ".join(Path("/proc/loadavg").read_text().split()[:3]) if Path("/proc/loadavg").exists() else "unknown"
    lines = [
        (
            f"# numba compile per kernel group, empty cache, {time.strftime('%Y-%m-%d %H:%M %Z')}; "
            f"load average at start {load}; numba opt level {os.environ.get('NUMBA_OPT', '3 (default)')}"
        ),
        f"machine_reference_cpu_s {machine_reference_cpu_s():.4f} s",
    ]
    print("\n".join(lines), flush=True)
    total = 0.0
    with tempfile.TemporaryDirectory(prefix="cradle-compile-") as cache:
        for g in workflow_order(groups, GROUP_CALLS):
            cpu, whole = compile_group(g, cache)
            if g not in groups:
                line = f"# {g} compiled first, not counted: {', '.join(groups)} call its kernels ({cpu:.2f} s)"
                lines.append(line)
                print(line, flush=True)
                continue
            total += cpu
            for line in (f"compile_cpu_s_{g} {cpu:.2f} s", f"process_cpu_s_{g} {whole:.2f} s"):
                lines.append(line)
                print(line, flush=True)
    load = " ".join(Path("/proc/loadavg").read_text().split()[:3]) if Path("/proc/loadavg").exists() else "unknown"
    tail = [
        f"compile_cpu_s_total {total:.2f} s",
        f"machine_reference_cpu_at_end_s {machine_reference_cpu_s():.4f} s",
        f"# load average at end {load}",
    ]
    print("\n".join(tail))
    if args.output:
        Path(args.output).parent.mkdir(parents=True, exist_ok=True)
        Path(args.output).write_text("\n".join(lines + tail) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

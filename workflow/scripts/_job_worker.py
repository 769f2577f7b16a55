"""A job worker for the workflow's script jobs: one process imports the libraries every script
needs (numpy, xarray, matplotlib, cradle) once, and each job is run in a fork of it.

Why: a script job of this workflow spends more CPU importing its libraries (about 2 s) than
most jobs spend computing; a default run starts some thirty of them. A fork of a process
that has imported them starts in milliseconds, with the same code and no state of another job
(each job is its own fork, never reused).

How: the Snakefile's ``onstart`` handler starts :func:`serve` as a child of the Snakemake
process (only for a local run; ``CRADLE_JOB_WORKER=off`` in the environment switches it off)
and exports the socket's path as ``CRADLE_JOB_WORKER``; ``onsuccess`` / ``onerror`` stop it
and wait for it, so the CPU time of every job it ran is accounted to the Snakemake process as
that of its other children. A script job imports ``_helpers`` first thing; there
:func:`delegate_job` sends the job (its script file as Snakemake wrote it, working directory,
environment, and its stdin/stdout/stderr) to the worker, waits for the fork to finish and exits
with its exit status. The fork runs the script exactly as Python would (``runpy``, as
``__main__``), so the job's log, outputs and errors are those of a job run by itself. A job
runs by itself, as before, wherever the worker is absent or unreachable (a cluster node, a
script run by hand, a worker that was stopped or is still importing), when it asks for more
than one thread (the worker's libraries were loaded for one), or when a source file the worker
imported has changed since it started. Once a kernel group's warm-up marker (``results/compiled/``, written
when the group is in numba's disk cache) exists, the worker loads that group's compiled kernels
too, before its next fork, so the jobs after it start with them loaded.

What differs: Snakemake's benchmark file of a job run by the worker measures the waiting
client, so its ``cpu_time`` is not the job's; the job's CPU seconds are appended to its log
(``job worker: ... CPU``). ``tools/time_default_run.py`` measures the whole run from the
Snakemake process and its children, the worker included.
"""

from __future__ import annotations

import json
import os
import socket
import struct
import sys
import time

#: environment variable holding the worker's socket path (set by the Snakefile's onstart)
SOCKET_ENV = "CRADLE_JOB_WORKER"
#: set inside a fork of the worker: the job is already delegated
IN_WORKER_ENV = "CRADLE_IN_JOB_WORKER"
#: thread-count variables the worker pins to 1 before importing numpy (its forks serve one-thread jobs)
THREAD_ENV = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "GOTO_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
)
#: what the worker imports before serving: what most scripts import
PRELOAD = (
    "numpy",
    "pandas",
    "xarray",
    "matplotlib.pyplot",
    "snakemake.iocontainers",
    "snakemake.logging",
    "cradle",
    "cradle.config",
    "cradle.io.datasets",
    "cradle.plot.figures",
    "_helpers",
)
_HEADER = struct.Struct("!I")


def _send_msg(sock: socket.socket, payload: dict, fds: list[int] | None = None) -> None:
    data = json.dumps(payload).encode()
    msg = _HEADER.pack(len(data)) + data
    if fds:
        socket.send_fds(sock, [msg], fds)
    else:
        sock.sendall(msg)


def _recv_exact(sock: socket.socket, n: int) -> bytes:
    buf = b""
    while len(buf) < n:
        chunk = sock.recv(n - len(buf))
        if not chunk:
            raise ConnectionError("job worker connection closed")
        buf += chunk
    return buf


def _recv_msg(sock: socket.socket, with_fds: int = 0) -> tuple[dict, list[int]]:
    fds: list[int] = []
    if with_fds:
        head, fds, _, _ = socket.recv_fds(sock, _HEADER.size, with_fds)
        head = head + _recv_exact(sock, _HEADER.size - len(head)) if len(head) < _HEADER.size else head
    else:
        head = _recv_exact(sock, _HEADER.size)
    (n,) = _HEADER.unpack(head)
    return json.loads(_recv_exact(sock, n)), fds


# ------------------------------------------------------------------------------------ client


def delegate_job() -> None:
    """Run the calling script job in the worker and exit with its status, where a worker serves
    it (see the module docstring); otherwise return, and the job runs in this process."""
    path = os.environ.get(SOCKET_ENV, "")
    if not path or path == "off" or os.environ.get(IN_WORKER_ENV):
        return
    main = sys.modules.get("__main__")
    g = getattr(main, "__dict__", {})
    smk = g.get("snakemake")
    script = g.get("__real_file__")  # the file Snakemake wrote (preamble + script)
    if smk is None or not script or getattr(smk, "threads", 1) != 1:
        return
    if any(os.environ.get(k, "1") != "1" for k in THREAD_ENV):
        return
    try:
        sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        sock.settimeout(2.0)
        sock.connect(path)
        _send_msg(
            sock,
            {"script": os.path.abspath(script), "cwd": os.getcwd(), "env": dict(os.environ), "argv": sys.argv},
            [0, 1, 2],
        )
        sock.settimeout(None)
        reply, _ = _recv_msg(sock)
    except (OSError, ConnectionError, ValueError):
        return  # no worker here: run the job in this process
    if reply.get("status") != "started":
        return  # the worker declined (stale sources): run the job in this process
    try:
        reply, _ = _recv_msg(sock)
    except (OSError, ConnectionError, ValueError):
        # the job started in the worker: never run it a second time here
        print("job worker: the job's process ended without an exit status", file=sys.stderr)
        sys.stderr.flush()
        os._exit(1)
    log = getattr(smk, "log", None)
    if log:
        try:
            with open(log[0], "a") as fh:
                fh.write(f"job worker: run in a fork of the job worker, {reply['cpu_s']:.2f} s CPU\n")
        except OSError:
            pass
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(int(reply["exit_code"]))


# ------------------------------------------------------------------------------------ server


def _source_stamps() -> dict[str, tuple[int, int]]:
    """(mtime_ns, size) of the source of every module of cradle and of the scripts folder loaded."""
    here = os.path.dirname(os.path.abspath(__file__))
    out = {}
    for mod in list(sys.modules.values()):
        f = getattr(mod, "__file__", None)
        name = getattr(mod, "__name__", "")
        if not f or not f.endswith(".py"):
            continue
        if name == "cradle" or name.startswith("cradle.") or os.path.dirname(os.path.abspath(f)) == here:
            try:
                st = os.stat(f)
            except OSError:
                continue
            out[f] = (st.st_mtime_ns, st.st_size)
    return out


def _unchanged(stamps: dict[str, tuple[int, int]]) -> bool:
    for f, stamp in stamps.items():
        try:
            st = os.stat(f)
        except OSError:
            return False
        if (st.st_mtime_ns, st.st_size) != stamp:
            return False
    return True


def _run_job(conn: socket.socket, job: dict, fds: list[int]) -> None:
    """In the fork: become the job (stdio, directory, environment) and run its script."""
    import resource
    import runpy
    import threading
    import traceback

    for target, fd in zip((0, 1, 2), fds):
        os.dup2(fd, target)
        os.close(fd)
    os.chdir(job["cwd"])
    os.environ.clear()
    os.environ.update(job["env"])
    os.environ[IN_WORKER_ENV] = "1"
    sys.argv = list(job["argv"])
    try:
        _send_msg(conn, {"status": "started"})
    except OSError:
        os._exit(1)  # the job is gone already

    def _watch() -> None:  # the client gone (job cancelled): end the job too
        try:
            while conn.recv(1):
                pass
        except OSError:
            pass
        os._exit(1)

    threading.Thread(target=_watch, daemon=True).start()
    code = 0
    try:
        runpy.run_path(job["script"], run_name="__main__")
    except SystemExit as e:
        code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
        if e.code is not None and not isinstance(e.code, int):
            print(e.code, file=sys.stderr)
    except BaseException:
        traceback.print_exc()
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    ru = resource.getrusage(resource.RUSAGE_SELF)
    try:
        _send_msg(conn, {"status": "ran", "exit_code": code, "cpu_s": ru.ru_utime + ru.ru_stime})
    finally:
        os._exit(code)


def _warm_ready_groups(pending: dict[str, str], stamps: dict[str, tuple[int, int]]) -> None:
    """Load into this process the compiled kernels of every group in ``pending`` (group -> its
    warm-up marker) whose marker exists, i.e. whose ``compile_kernels`` job has put it in numba's
    disk cache: its forks then start with the kernels loaded instead of loading them each."""
    from cradle.solvers.compiled.warmup import warm_up

    for group, marker in list(pending.items()):
        if os.path.exists(marker):
            del pending[group]
            try:
                warm_up(group)
            except Exception:  # noqa: BLE001 - a fork then loads the group itself, as a job by itself does
                pass
    for f, stamp in _source_stamps().items():
        stamps.setdefault(f, stamp)  # modules the warm-up imported


def serve(path: str, parent: int, markers: dict[str, str] | None = None) -> None:
    """Import :data:`PRELOAD`, then fork one process per job sent to the socket ``path`` until
    SIGTERM or the end of process ``parent``; wait for every fork before exiting. ``markers``
    (kernel group -> warm-up marker): groups whose kernels are loaded here once their marker exists."""
    import importlib
    import signal

    for k in THREAD_ENV:
        os.environ[k] = "1"
    os.environ.setdefault("MPLBACKEND", "Agg")
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    for name in PRELOAD:
        try:
            importlib.import_module(name)
        except ModuleNotFoundError:
            # a preload only saves start-up time: a module this snakemake version lacks
            # (snakemake.iocontainers is newer than 8.12) is imported by the job itself if needed
            if not name.startswith("snakemake."):
                raise
    stamps = _source_stamps()
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(path + ".tmp")
    os.rename(path + ".tmp", path)  # visible only once it listens
    listener.listen(16)
    listener.settimeout(0.5)
    children: set[int] = set()
    pending = dict(markers or {})
    try:
        while not stop and os.getppid() == parent:
            try:
                conn, _ = listener.accept()
            except TimeoutError:
                conn = None
            except InterruptedError:
                continue
            if pending:  # before the job: its fork then inherits the group, loaded once here
                _warm_ready_groups(pending, stamps)
            if conn is not None:
                conn.settimeout(None)
                try:
                    job, fds = _recv_msg(conn, with_fds=3)
                except (OSError, ConnectionError, ValueError):
                    conn.close()
                    continue
                if len(fds) != 3 or not _unchanged(stamps):
                    for fd in fds:
                        os.close(fd)
                    try:
                        _send_msg(conn, {"status": "declined"})
                    except OSError:
                        pass
                    conn.close()
                    continue
                pid = os.fork()
                if pid == 0:
                    listener.close()
                    signal.signal(signal.SIGTERM, signal.SIG_DFL)
                    _run_job(conn, job, fds)
                children.add(pid)
                for fd in fds:
                    os.close(fd)
                conn.close()
            while children:
                pid, _ = os.waitpid(-1, os.WNOHANG)
                if pid == 0:
                    break
                children.discard(pid)
    finally:
        listener.close()
        try:
            os.unlink(path)
        except OSError:
            pass
        for pid in list(children):  # their CPU time is accounted to this process once reaped
            os.waitpid(pid, 0)


def start(
    workdir: str = ".", markers: dict[str, str] | None = None, wait_s: float = 0.0, stop_if_late: bool = True
) -> tuple[object, str] | None:
    """Start a worker as a child of this process (the Snakemake process); returns (process,
    socket path), or None where it is switched off, or did not listen within ``wait_s`` (> 0) and
    ``stop_if_late``. With ``wait_s`` 0 it returns at once: jobs that start while the worker still
    imports its libraries find no socket yet and run by themselves; so do they after a wait of
    ``wait_s`` that was too short and ``stop_if_late`` False, the worker serving the later jobs.
    ``markers``: as :func:`serve`."""
    import subprocess
    import tempfile

    if os.environ.get(SOCKET_ENV) == "off":
        return None
    folder = tempfile.mkdtemp(prefix="cradle-worker-")
    path = os.path.join(folder, "socket")
    proc = subprocess.Popen(
        [sys.executable, os.path.abspath(__file__), "serve", path, str(os.getpid()), json.dumps(markers or {})],
        cwd=workdir,
        stdin=subprocess.DEVNULL,
    )
    if wait_s > 0:
        t_end = time.monotonic() + wait_s
        while not os.path.exists(path) and proc.poll() is None and time.monotonic() < t_end:
            time.sleep(0.02)
        if proc.poll() is not None or (stop_if_late and not os.path.exists(path)):
            stop(proc, path)
            return None
    return proc, path


def stop(proc, path: str) -> None:
    """Stop a worker started by :func:`start` and wait for it (and so for the CPU time of its jobs)."""
    import shutil

    if proc.poll() is None:
        proc.terminate()
    proc.wait()
    shutil.rmtree(os.path.dirname(path), ignore_errors=True)


if __name__ == "__main__":
    if len(sys.argv) in (4, 5) and sys.argv[1] == "serve":
        serve(sys.argv[2], int(sys.argv[3]), json.loads(sys.argv[4]) if len(sys.argv) == 5 else None)
    else:
        sys.exit("usage: _job_worker.py serve SOCKET_PATH PARENT_PID [MARKERS_JSON]")

# The job worker (workflow/scripts/_job_worker.py): on a local run one process imports the
# libraries of the script jobs once and runs each one-thread job in a fork of itself, instead of
# every job importing them again (about 2 s of CPU each). Started here for a local run from the
# main Snakemake process (not for a dry run, nor with --no-hooks; CRADLE_JOB_WORKER=off switches
# it off); a job that finds no worker runs by itself, as before. Once a kernel group's warm-up
# marker exists the worker loads that group's compiled kernels too, so its forks start with them.
# The run waits for the worker to listen (its imports, a few seconds), so that the first jobs too
# run in it instead of each paying the same imports by itself; one that starts after a longer
# wait (a loaded machine) runs by itself, and the worker serves the later ones.

sys.path.insert(0, os.path.join(workflow.basedir, "workflow", "scripts"))
import _job_worker  # noqa: E402

JOB_WORKER = {}


onstart:
    if workflow.local_exec and workflow.is_main_process:
        started = _job_worker.start(
            markers={
                g: f"{RESULTS}/compiled/{g}-{KERNEL_STAMPS[g]}.txt"
                for g in KERNEL_GROUPS
            },
            wait_s=20.0,
            stop_if_late=False,
        )
        if started is not None:
            JOB_WORKER["proc"], JOB_WORKER["path"] = started
            os.environ[_job_worker.SOCKET_ENV] = JOB_WORKER["path"]


onsuccess:
    if JOB_WORKER:
        _job_worker.stop(JOB_WORKER["proc"], JOB_WORKER["path"])


onerror:
    if JOB_WORKER:
        _job_worker.stop(JOB_WORKER["proc"], JOB_WORKER["path"])

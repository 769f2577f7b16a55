"""The closed form's lanes on the thread pool: the same results for every thread and block split,
one compiled specialisation for every kind of input, and a pool that survives a fork."""

import multiprocessing
import threading

import numpy as np
import pytest

import cradle
from cradle.analysis.regime import regime_map
from cradle.physics.models import MODELS, build_pairs, criteria_for
from cradle.solvers.closed_form import kernel, series_kernel
from cradle.solvers.compiled import pool
from cradle.solvers.compiled.threads import threads

LIB = cradle.load_library()
CASE = LIB.case("hmu_cs_tk")
MODEL = MODELS["current"]
P12, P23 = build_pairs(CASE, MODEL)
# lanes sorted along St: blocks differ in cost, and the last block is a partial one
V = np.geomspace(0.05, 200.0, 5 * kernel.BLOCK + 17) * P12.stokes_velocity
P_LANE = np.exp(np.random.default_rng(11).uniform(np.log(1.2e8), np.log(2e9), V.size))


def _series(**kw):
    r = cradle.series(P12, P23, MODEL, V, masses=CASE.particle_masses, **kw)
    return {k: np.asarray(v) for k, v in vars(r).items() if isinstance(v, np.ndarray)}


def _pair(p_gt):
    r = cradle.solve_pair(P23, criteria_for(P23, MODEL, p_gt), V)
    return {k: np.asarray(v) for k, v in vars(r).items() if isinstance(v, np.ndarray)}


def _assert_identical(a, b):
    assert a.keys() == b.keys()
    for k in a:
        assert a[k].dtype == b[k].dtype, k
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


RUNS = {
    "series": lambda: _series(),
    "series, p_gt per lane": lambda: _series(p_gt=P_LANE),
    "series, continuous gaps": lambda: _series(continuous_gaps=True),
    "pair": lambda: _pair(5.5e8),
    "pair, p_gt per lane": lambda: _pair(P_LANE),
}


@pytest.mark.parametrize("name", list(RUNS))
def test_every_task_count_gives_the_same_lanes(name, monkeypatch):
    """Tasks 1 (the calling thread alone), 2, 3 and 7 (more tasks than cores, blocks dealt
    unevenly) give identical arrays, and each lane equals the lane computed alone."""
    run = RUNS[name]
    results = {}
    for tasks in (1, 2, 3, 7):
        for module in (kernel, series_kernel):
            monkeypatch.setattr(module, "batch_tasks", lambda n, t=tasks: t)
        results[tasks] = run()
    for tasks in (2, 3, 7):
        _assert_identical(results[tasks], results[1])
    monkeypatch.undo()
    # lane by lane, each alone in its batch (no block, no thread shared with another lane)
    for i in (0, kernel.BLOCK - 1, kernel.BLOCK, 3 * kernel.BLOCK + 5, V.size - 1):
        if name.startswith("series"):
            kw = {"continuous_gaps": True} if "continuous" in name else {}
            p = P_LANE[i : i + 1] if "per lane" in name else 5.5e8
            one = cradle.series(P12, P23, MODEL, V[i : i + 1], p_gt=p, masses=CASE.particle_masses, **kw)
            assert one.e_w12[0] == results[1]["e_w12"][i] and one.e_w23[0] == results[1]["e_w23"][i]
            assert one.outcome[0] == results[1]["outcome"][i] and one.nfev[0] == results[1]["nfev"][i]
        else:
            p = P_LANE[i : i + 1] if "per lane" in name else 5.5e8
            one = cradle.solve_pair(P23, criteria_for(P23, MODEL, p), V[i : i + 1])
            assert one.e_w[0] == results[1]["e_w"][i] and one.nfev[0] == results[1]["nfev"][i]
            np.testing.assert_array_equal(one.final_gap, results[1]["final_gap"][i : i + 1])


def test_thread_counts_give_the_same_lanes():
    with threads(1):
        one = RUNS["series, p_gt per lane"]()
    with threads(2):
        two = RUNS["series, p_gt per lane"]()
    _assert_identical(one, two)


def test_one_specialisation_serves_every_kind_of_input():
    """Writable or read-only speeds, masses and p_gt, a scalar or a per-lane p_gt, a small or a
    large batch, a regime map's grid: one compiled kernel each for the series and the pair (a second would cost
    seconds of compile in the job that first meets it)."""
    ro = V.copy()
    ro.flags.writeable = False
    masses = np.array(CASE.particle_masses)
    masses.flags.writeable = False
    p_ro = np.broadcast_to(np.asarray(5.5e8), V.shape)  # read-only, as series() passes one per lane
    for v in (V, ro, V[:3]):
        for p in (5.5e8, P_LANE[: v.size], p_ro[: v.size]):
            cradle.series(P12, P23, MODEL, v, p_gt=p, masses=masses)
            cradle.series(P12, P23, MODEL, v, p_gt=p, masses=CASE.particle_masses, continuous_gaps=True)
            cradle.solve_pair(P23, criteria_for(P23, MODEL, p), v)
    regime_map(CASE, MODEL, np.geomspace(1.0, 20.0, 7), np.geomspace(2e8, 8e8, 5), chunk=4)  # the map's grid
    assert len(series_kernel._series_blocks.signatures) == 1
    assert len(kernel._pair_blocks.signatures) == 1


def test_a_task_error_reaches_the_caller_after_every_task_has_run():
    ran = []
    lock = threading.Lock()

    def task(k, tasks):
        with lock:
            ran.append((k, tasks))
        if k == 2:
            raise ValueError("task 2 failed")

    with pytest.raises(ValueError, match="task 2 failed"):
        pool.run_tasks(task, 4)
    assert sorted(ran) == [(k, 4) for k in range(4)]


def _series_in_child(queue):
    with threads(2):
        queue.put(float(RUNS["series"]()["e_w12"].sum()))


def test_the_pool_runs_in_a_forked_child():
    """Threads do not survive a fork: a child that inherits a used pool makes its own (a copied
    pool would queue the tasks for threads the child does not have, and hang)."""
    pool.run_tasks(lambda k, tasks: None, 2)  # the parent's pool exists and has run a task
    want = float(RUNS["series"]()["e_w12"].sum())
    ctx = multiprocessing.get_context("fork")
    queue = ctx.Queue()
    child = ctx.Process(target=_series_in_child, args=(queue,))
    child.start()
    child.join(120)
    if child.is_alive():
        child.kill()
        pytest.fail("the series on the thread pool hung in a forked child")
    assert child.exitcode == 0
    assert queue.get(timeout=5) == want


def test_the_grid_refuses_arrays_of_another_type_or_size():
    """An output of another dtype, length or layout would compile a second kernel (or write
    past the lanes): refused before the kernel runs."""
    crit = (criteria_for(P12, MODEL, P_LANE[:4]), criteria_for(P23, MODEL, P_LANE[:4]))
    v_rows = V[:3]
    args = (P12, P23, *crit, v_rows, 4, 0, 12, CASE.particle_masses, 500)
    full = series_kernel.series_grid(*args)
    assert full["e_w12"].shape == (12,) and full["final_velocities"].shape == (12, 3)
    for bad in (np.empty(12, np.float32), np.empty(11), np.empty(24)[::2]):
        with pytest.raises(ValueError, match="e_w12"):
            series_kernel.series_grid(*args, out={"e_w12": bad})
    with pytest.raises(ValueError, match="3 p_gt values for a grid of 4 columns"):
        series_kernel.series_grid(
            P12, P23, criteria_for(P12, MODEL, P_LANE[:3]), criteria_for(P23, MODEL, P_LANE[:3]), *args[4:]
        )
    # the grid's points are those of a per-lane batch in (row, column) order
    lanes = cradle.series(
        P12, P23, MODEL, np.repeat(v_rows, 4), p_gt=np.tile(P_LANE[:4], 3), masses=CASE.particle_masses
    )
    np.testing.assert_array_equal(full["e_w12"], lanes.e_w12)
    np.testing.assert_array_equal(full["outcome"], lanes.outcome)

"""``cradle bench``: speed figures, one line per figure: ``NAME VALUE UNIT``.

machine_reference_s, machine_reference_at_end_s
    the fixed single-core workload of :mod:`cradle.machine_reference` (best of nine runs, one
    thread), at the start and at the end of the bench: how fast this machine is while the
    figures are taken. The performance targets hold on a machine where it takes 0.15 s; compare
    figures from different machines as multiples of it.
machine_reference_cpu_s, machine_reference_cpu_at_end_s
    the process CPU time of the same runs: the scale of the CPU-time figures (on a loaded
    machine the wall time of the workload grows with the load, its CPU time much less).

Every figure is measured here, on this machine, when the command runs (wall time, minimum of
repeated warm runs unless said otherwise; the compiled kernels use every available core unless
a figure says one thread):

three_body_closed_form_per_point_us
    closed-form series model (lµ_cs_tn, p_gt 5.5e8 Pa) over 1e5 striker speeds log-spaced in
    St 0.1..100, one call; min of 3 warm runs / points.
regime_map_1000x1000_s
    :func:`cradle.analysis.regime.regime_map`: outcome at every point of a 1000 x 1000
    St x p_gt grid (St 0.1..100, p_gt 1e8..1e9 Pa), all cores.
ode_best_per_point_ms
    the fastest solve_ivp (method, rtol) whose worst e_w error against the closed
    form is <= 1e-6 with no failed run, over three-body series points of two
    Table 2 cases (fully agglomerated, one pair separated, fully separated, and
    just above each critical St); mean wall time per point (each the mean of runs repeated
    until its timing precision is met, cradle.analysis.timing).
speedup_closed_form_vs_best_ode
    ode_best_per_point / three_body_closed_form_per_point: mostly the cost of the Python
    interpreter inside solve_ivp (compare speedup_closed_form_vs_compiled_ode).
critical_st_trace_s
    :func:`cradle.analysis.regime.trace_critical_stokes`: St_c,1-2 and St_c,2-3 to 1e-8
    relative over 200 p_gt values (1e8..1e9 Pa) of lµ_cs_tn.
simultaneous_per_collision_ms
    the simultaneous three-body model with its default options (compiled Radau IIA):
    CPU time per collision over the default study's striker speeds (0.01..5.5 m/s, 200
    per case, hµ_cs_tk and lµ_cs_tn), min of 3 warm runs. ``#`` lines give its largest
    e_w error against the Radau reference (``REFERENCE_OPTIONS``) on a subset of the lanes
    and the same for solve_ivp's LSODA at rtol 1e-8 (the previous default).
simultaneous_speedup_vs_solve_ivp
    CPU per collision of LSODA (rtol 1e-8) / simultaneous_per_collision, same lanes.
compiled_ode_per_collision_us, lsoda_compiled_per_collision_us, cvode_per_collision_us
    the batch integrators of :mod:`cradle.bench.peers` at equal accuracy: the project's compiled
    Dormand-Prince 5(4) (ODE method ``compiled_dopri5``), numbalsoda's LSODA (``numbalsoda_lsoda``) and
    SUNDIALS CVODE (the faster of ``cvode_bdf`` and ``cvode_adams``; Python right-hand side, as
    scikit-sundae calls it), each at the loosest rtol of 1e-5..1e-11 whose worst e_w error against
    the closed form is <= 1e-6 with no failed or misclassified run, on the two-body problems of
    the work-precision study (both films of lµ_cs_tn and hµ_cs_tk at 0.3, 0.999, 1.001 and 3
    times each pair's critical St); one thread, a batch of lanes per problem; mean over the
    problems of the time per collision. NaN where the peer is not installed (extra ``peers``).
speedup_closed_form_vs_compiled_ode, speedup_closed_form_vs_best_peer
    compiled_ode_per_collision (respectively the fastest of the three lines above) / the closed
    form's time per collision on the same problems, batched the same way, one thread.
closed_form_single_lane_us
    one ``solve_pair`` call with one speed (what one collision costs a caller, Python
    included), mean over the same problems.
closed_form_per_lane_us_at_N
    ``solve_pair`` on N = 1e3, 1e4, 1e5, 1e6, 4e6 lanes (St log-spaced 0.1..100, pair 1-2 of
    lµ_cs_tn), all cores, per lane: the cost is linear in N once the thread pool is busy.
closed_form_first_call_s
    a fresh interpreter with the compiled code in numba's on-disk cache: from before numba is
    imported to the end of the first two-body and series calls (small and parallel batches).
    Every process that uses the closed form pays this once.
closed_form_compile_s
    the same with an empty cache: compiling every closed-form kernel (paid once per machine and
    source version, then cached; concurrent first processes each compile).
ehd_per_collision_s
    formal EHD model (kd2006, default grid and tolerances, compiled BDF): CPU seconds
    per collision, mean over the two Figure 7 cases at 6 log-spaced St in 2..30 (3 with
    --quick), after one warm-up collision (numba's compiled code is cached on disk; a cold
    cache adds its one-off compile time, reported as ``ehd_compile_or_load_s``); best of 3.
ehd_pv_per_collision_s
    the same collisions under model ehd-pv (Barus, each oil's nominal alpha from oils.yaml):
    CPU seconds per two-body collision, best of 3 (target: at most 1 s).
ehd_pv_three_body_per_collision_s
    model ehd-pv on three-body cases (hµ_cs_tk and lµ_ss_tk, both films resolved, default
    numerics) at St 1, 2.45, 6 and 20 (2.45 and 6 with --quick): CPU seconds per collision,
    best of 2; the St include a near-critical run (lµ_ss_tk, St 2.45: the 1-2 pair just
    agglomerated) and a ``#`` line counts runs not ending ``ok``.

``--quick`` runs smaller problems (for the smoke test); the lines keep their
names, and figures that name a size are then extrapolated linearly in the
number of points from the smaller problem, as a ``#`` line says
(closed_form_per_lane_us_at_N always runs N lanes).
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import tempfile
import time
from functools import partial

import numpy as np

from cradle import machine_reference
from cradle._version import __version__
from cradle.analysis.regime import available_cores, regime_map, trace_critical_stokes
from cradle.analysis.simultaneous import REFERENCE_OPTIONS
from cradle.analysis.timing import best_of
from cradle.analysis.workprecision import (
    WorkPrecisionSpec,
    best_ode,
    pair_critical_stokes,
    run_work_precision,
)
from cradle.bench import peers
from cradle.bench.chains import chain_figures, simultaneous_chain_figures
from cradle.io.analysis_datasets import dataset_from_parts
from cradle.io.library import load_library
from cradle.physics.constants import P_GT_DEFAULT
from cradle.physics.models import build_pairs, build_two_body_pair, criteria_for, get_model
from cradle.physics.piezoviscosity import ViscosityLaw
from cradle.solvers.compiled.threads import threads
from cradle.solvers.registry import solve_pair
from cradle.solvers.series import series
from cradle.solvers.simultaneous.model import SimultaneousOptions, simultaneous

#: e_w error the "best ODE" must reach.
ODE_TARGET_ERROR = 1e-6
MAP_CASE = "lmu_cs_tn"


def _load() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "unknown"


def _line(name: str, value: float, unit: str) -> str:
    return f"{name} {value:.6g} {unit}"


def measure(quick: bool = False, out=print) -> dict[str, float]:
    """Run every benchmark; print each line through ``out`` as soon as it is measured."""
    lib = load_library()
    model = get_model("current")
    case = lib.case(MAP_CASE)
    p12, p23 = build_pairs(case, model)
    figures: dict[str, float] = {}

    def emit(name, value, unit):
        figures[name] = value
        out(_line(name, value, unit))

    if quick:
        out("# quick mode: reduced sizes; *_1000x1000_s is extrapolated linearly from a 200x200 map")
    out(
        f"# machine: {available_cores()} core(s) available; cradle {__version__}; {time.strftime('%Y-%m-%d %H:%M %Z')}; "
        f"load average at start {_load()}"
    )
    # how fast this machine is, at the start and at the end (the load may change in between)
    ref_wall, ref_cpu = machine_reference.measure_wall_and_cpu()
    emit("machine_reference_s", ref_wall, "s")
    emit("machine_reference_cpu_s", ref_cpu, "s")

    # --- closed-form three-body series, vectorised
    n = 10_000 if quick else 100_000
    v = np.geomspace(0.1, 100.0, n) * p12.stokes_velocity
    t, cpu = _wall_and_cpu(lambda: series(p12, p23, model, v, p_gt=P_GT_DEFAULT, masses=case.particle_masses), 3)
    cf_point = t / n
    emit("three_body_closed_form_per_point_us", cf_point * 1e6, "us")
    out(f"# three-body closed form: process CPU {cpu / n * 1e6:.3g} us per point (all threads)")

    # --- regime map
    side = 200 if quick else 1000
    st_axis = np.geomspace(0.1, 100.0, side)
    p_axis = np.geomspace(1e8, 1e9, side)
    regime_map(case, model, st_axis[:40], p_axis[:40])  # warm-up (imports, caches, thread pool)
    t_map, cpu_map = math.inf, math.inf
    for _ in range(1 if quick else 3):
        t0, c0 = time.perf_counter(), time.process_time()
        rm = regime_map(case, model, st_axis, p_axis)
        t_map = min(t_map, time.perf_counter() - t0)
        cpu_map = min(cpu_map, time.process_time() - c0)
    out(
        f"# regime map: process CPU {cpu_map * (1000 * 1000) / (side * side):.3g} s "
        "for 1000 x 1000 points (all threads; on an idle machine the wall time approaches CPU / cores)"
    )
    scale = (1000 * 1000) / (side * side)
    emit("regime_map_1000x1000_s", t_map * scale, "s")
    emit("regime_map_points_per_s", side * side / t_map, "1/s")
    emit("regime_map_workers", rm.workers, "threads")
    if rm.messages:
        for m in rm.messages:
            out(f"# regime map: {m}")

    # --- best ODE on three-body points
    spec = WorkPrecisionSpec(
        cases=(),
        three_body_cases=("lmu_cs_tn",) if quick else ("lmu_cs_tn", "hmu_cs_tk"),
        three_body_stokes=("below", "between", "above")
        if quick
        else ("below", "near_low", "between", "near_high", "above"),
        methods=("RK45", "DOP853", "LSODA") if quick else ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA"),
        rtols=(1e-7, 1e-8) if quick else (1e-6, 1e-7, 1e-8),
        repeats=2 if quick else 3,
    )
    ds = dataset_from_parts(run_work_precision(spec, library=lib))
    best = best_ode(ds, ODE_TARGET_ERROR, kinds=("three_body",))
    if best is None:
        out(f"# no solve_ivp method reached e_w error <= {ODE_TARGET_ERROR:g} without a failed run")
        emit("ode_best_per_point_ms", math.nan, "ms")
        emit("speedup_closed_form_vs_best_ode", math.nan, "x")
    else:
        meth, rtol, t_best, err = best
        out(
            f"# best ode: {meth} at rtol {rtol:g} (worst e_w error {err:.2g} over {ds.sizes['problem']} three-body points)"
        )
        emit("ode_best_per_point_ms", t_best * 1e3, "ms")
        emit("speedup_closed_form_vs_best_ode", t_best / cf_point, "x")
    n_fail = int((ds["status"].values != 0).sum())
    out(f"# work-precision runs failed: {n_fail} of {ds['status'].size}")

    # --- critical-St tracer over p_gt rows
    rows = 40 if quick else 200
    pg = np.geomspace(1e8, 1e9, rows)
    trace_critical_stokes(case, model, pg[:2], rtol=1e-8)  # warm-up
    t0 = time.perf_counter()
    tr = trace_critical_stokes(case, model, pg, rtol=1e-8)
    t_tr = time.perf_counter() - t0
    emit("critical_st_trace_s", t_tr * (200 / rows), "s")
    emit("critical_st_trace_rows", rows, "rows")
    n_nan = int(np.isnan(tr["st_c12"]).sum() + np.isnan(tr["st_c23"]).sum())
    if n_nan:
        out(f"# tracer: {n_nan} critical value(s) not found in St 0.01..1000 (NaN)")

    # --- formal EHD model, per collision
    t_first, t_ehd, n_ehd, n_bad = ehd_per_collision(lib, quick)
    emit("ehd_compile_or_load_s", t_first, "s")
    emit("ehd_per_collision_s", t_ehd, "s")
    if n_bad:
        out(f"# ehd: {n_bad} of {n_ehd} collisions did not end with status ok")
    t_pv, n_pv, n_bad = ehd_pv_per_collision(lib, quick)
    emit("ehd_pv_per_collision_s", t_pv, "s")
    if n_bad:
        out(f"# ehd-pv: {n_bad} of {n_pv} two-body collisions did not end with status ok")
    t_pv3, n_pv3, n_bad = ehd_pv_three_body_per_collision(lib, quick)
    emit("ehd_pv_three_body_per_collision_s", t_pv3, "s")
    out(f"# ehd-pv three-body: {n_pv3} collisions per pass, {n_bad} not ending ok")
    # --- simultaneous three-body model
    _simultaneous_figures(lib, quick, emit, out)
    _compiled_figures(lib, quick, emit, out)
    chain_figures(quick, emit, out)  # the series model on chains (cradle.bench.chains)
    simultaneous_chain_figures(quick, emit, out)  # the simultaneous model on chains
    ref_wall, ref_cpu = machine_reference.measure_wall_and_cpu()
    emit("machine_reference_at_end_s", ref_wall, "s")
    emit("machine_reference_cpu_at_end_s", ref_cpu, "s")
    out(f"# load average at end {_load()}")
    return figures


def ehd_per_collision(lib, quick: bool = False, repeats: int = 3) -> tuple[float, float, int, int]:
    """(CPU s of the first collision in this process, best-of-``repeats`` mean CPU s per
    collision, collisions per pass, collisions not ending 'ok') of model kd2006 on the two
    Figure 7 cases."""
    from cradle.solvers.ehd.collision import ehd_collision

    model = get_model("kd2006")
    pairs = [build_two_body_pair(lib.case(name), model) for name in ("tb_hmu_ss", "tb_lmu_cs")]
    st = np.geomspace(2.0, 30.0, 3 if quick else 6)
    jobs = [(p, float(s * p.stokes_velocity)) for p in pairs for s in st]

    def one(p, v):
        return ehd_collision(v, p.reduced_mass, p.reduced_radius, p.viscosity, p.theta, p.film.x0)

    c0 = time.process_time()
    one(*jobs[0])
    t_first = time.process_time() - c0
    best = math.inf
    n_bad = 0
    for _ in range(repeats):
        c0 = time.process_time()
        res = [one(p, v) for p, v in jobs]
        best = min(best, time.process_time() - c0)
        n_bad = sum(r.status != "ok" for r in res)
    return t_first, best / len(jobs), len(jobs), n_bad


def ehd_pv_per_collision(lib, quick: bool = False, repeats: int = 3) -> tuple[float, int, int]:
    """(best-of-``repeats`` mean CPU s per collision, collisions per pass, collisions not ending
    'ok') of model ehd-pv (Barus, nominal alpha) on the two Figure 7 cases, St as
    :func:`ehd_per_collision` (after one warm-up collision)."""
    from cradle.solvers.ehd.piezoviscous import ehd_pv_collision

    model = get_model("ehd-pv")
    pairs = [build_two_body_pair(lib.case(name), model) for name in ("tb_hmu_ss", "tb_lmu_cs")]
    st = np.geomspace(2.0, 30.0, 3 if quick else 6)
    jobs = [(p, float(s * p.stokes_velocity), ViscosityLaw("barus", p.pressure_viscosity)) for p in pairs for s in st]

    def one(p, v, law):
        return ehd_pv_collision(v, p.reduced_mass, p.reduced_radius, p.viscosity, p.theta, p.film.x0, law)

    one(*jobs[0])
    best, n_bad = math.inf, 0
    for _ in range(repeats):
        c0 = time.process_time()
        res = [one(*j) for j in jobs]
        best = min(best, time.process_time() - c0)
        n_bad = sum(r.status != "ok" for r in res)
    return best / len(jobs), len(jobs), n_bad


def ehd_pv_three_body_per_collision(lib, quick: bool = False, repeats: int = 2) -> tuple[float, int, int]:
    """(best-of-``repeats`` mean CPU s per collision, collisions per pass, runs not ending 'ok')
    of model ehd-pv on hµ_cs_tk and lµ_ss_tk (nominal alpha, default numerics)."""
    from cradle.solvers.ehd.three_body import collide_case

    st = (2.45, 6.0) if quick else (1.0, 2.45, 6.0, 20.0)
    jobs = []
    for name in ("hmu_cs_tk", "lmu_ss_tk"):
        case = lib.case(name)
        K = build_pairs(case, get_model("ehd-pv"))[0].stokes_velocity
        jobs += [(case, s * K, ViscosityLaw("barus", case.oil.pressure_viscosity)) for s in st]
    collide_case(jobs[0][0], [jobs[0][1]], jobs[0][2])  # warm-up (numba's cache)
    best, n_bad = math.inf, 0
    for _ in range(repeats):
        c0 = time.process_time()
        res = [collide_case(c, [v], law)[0] for c, v, law in jobs]
        best = min(best, time.process_time() - c0)
        n_bad = sum(r.status != "ok" for r in res)
    return best / len(jobs), len(jobs), n_bad


def _simultaneous_figures(lib, quick: bool, emit, out) -> None:
    """simultaneous_per_collision_ms and its comparison with solve_ivp (see the module docstring)."""
    sim_model = get_model("simultaneous")
    n_speed = 40 if quick else 200
    runs = []
    for name in ("hmu_cs_tk", "lmu_cs_tn"):
        c = lib.case(name)
        q12, q23 = build_pairs(c, sim_model)
        runs.append((q12, q23, c.particle_masses, np.linspace(0.01, 5.5, n_speed)))

    def cpu_per_collision(options, repeats):
        best, results = math.inf, None
        for _ in range(repeats):
            t0 = time.process_time()
            results = [simultaneous(a, b, sim_model, v, options=options, masses=m) for a, b, m, v in runs]
            best = min(best, time.process_time() - t0)
        return best / sum(v.size for *_, v in runs), results

    default = SimultaneousOptions()
    simultaneous(*runs[0][:2], sim_model, runs[0][3][:2], options=default, masses=runs[0][2])  # warm-up (compiled code)
    t_fast, fast = cpu_per_collision(default, 3)
    emit("simultaneous_per_collision_ms", t_fast * 1e3, "ms")
    lsoda = SimultaneousOptions(method="LSODA", rtol=1e-8)
    t_slow, slow = cpu_per_collision(lsoda, 1)
    emit("simultaneous_speedup_vs_solve_ivp", t_slow / t_fast, "x")
    # accuracy of both against the tight Radau reference, on every k-th lane
    k = max(n_speed // (2 if quick else 10), 1)
    err = {"fast": 0.0, "slow": 0.0}
    mismatch = {"fast": 0, "slow": 0}
    for (a, b, m, v), rf, rs in zip(runs, fast, slow):
        ref = simultaneous(a, b, sim_model, v[::k], options=REFERENCE_OPTIONS, masses=m)
        for key, r in (("fast", rf), ("slow", rs)):
            e = max(np.max(np.abs(r.e_w12[::k] - ref.e_w12)), np.max(np.abs(r.e_w23[::k] - ref.e_w23)))
            err[key] = max(err[key], float(e))
            mismatch[key] += int(np.sum(r.outcome[::k] != ref.outcome))
    n_ref = sum(v[::k].size for *_, v in runs)
    out(
        f"# simultaneous: default {default.method} rtol {default.rtol:g}: largest e_w error {err['fast']:.2g}, "
        f"{mismatch['fast']} outcome(s) differ; LSODA rtol 1e-8: {t_slow * 1e3:.3g} ms per collision, "
        f"largest e_w error {err['slow']:.2g}, {mismatch['slow']} differ ({n_ref} lanes against Radau rtol "
        f"{REFERENCE_OPTIONS.rtol:g})"
    )


LANE_COUNTS = (1_000, 10_000, 100_000, 1_000_000, 4_000_000)


def _two_body_problems(lib, spec: WorkPrecisionSpec):
    """(pair, criteria, St) of the work-precision study's two-body problems."""
    model = get_model(spec.model)
    problems = []
    for cname in spec.cases:
        for pair in build_pairs(lib.case(cname), model):
            crit = criteria_for(pair, model, spec.p_gt)
            st_c = pair_critical_stokes(pair, crit)
            if np.isfinite(st_c):
                problems += [(pair, crit, f * st_c) for f in spec.stokes_factors]
    return problems


def _wall_and_cpu(fn, repeats: int) -> tuple[float, float]:
    """Minimum wall time and minimum process CPU time (all threads) of ``repeats`` warm runs."""
    fn()
    wall, cpu = math.inf, math.inf
    for _ in range(max(1, repeats)):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall, cpu = min(wall, time.perf_counter() - t0), min(cpu, time.process_time() - c0)
    return wall, cpu


def _per_lane(fn, lanes: int, repeats: int) -> float:
    _, t, _ = best_of(fn, repeats)
    return t / lanes


def _compiled_figures(lib, quick: bool, emit, out) -> None:
    problems = _two_body_problems(lib, WorkPrecisionSpec())
    n_cf = 500 if quick else 2000
    repeats = 2 if quick else 3
    refs = [solve_pair(p, c, [st * p.stokes_velocity]) for p, c, st in problems]
    with threads(1):
        cf = [
            _per_lane(partial(solve_pair, p, c, np.full(n_cf, st * p.stokes_velocity)), n_cf, 5)
            for p, c, st in problems
        ]
    t_cf = float(np.mean(cf))
    out(f"# closed form: {t_cf * 1e6:.3g} us per collision on the {len(problems)} two-body problems (one thread)")
    # (lanes per problem, timed repeats): the Python-driven CVODE costs milliseconds per collision
    sizes = {
        "compiled_dopri5": (50 if quick else 200, repeats),
        "numbalsoda_lsoda": (10 if quick else 50, repeats),
        "cvode_bdf": (2 if quick else 5, 1),
        "cvode_adams": (2 if quick else 5, 1),
    }
    found = {m: peers.at_target(m, problems, refs, n, r, ODE_TARGET_ERROR, out) for m, (n, r) in sizes.items()}

    def per_collision(methods):
        ts = [found[m][1] for m in methods if found[m] is not None]
        return min(ts) if ts else math.nan

    t_dopri, t_lsoda, t_cvode = (
        per_collision(["compiled_dopri5"]),
        per_collision(["numbalsoda_lsoda"]),
        per_collision(["cvode_bdf", "cvode_adams"]),
    )
    emit("compiled_ode_per_collision_us", t_dopri * 1e6, "us")
    emit("speedup_closed_form_vs_compiled_ode", t_dopri / t_cf, "x")
    emit("lsoda_compiled_per_collision_us", t_lsoda * 1e6, "us")
    emit("cvode_per_collision_us", t_cvode * 1e6, "us")
    best = min((m for m in found if found[m] is not None), key=lambda m: found[m][1], default=None)
    if best is None:
        out(f"# no integrator reached worst e_w error <= {ODE_TARGET_ERROR:g} without a failed run")
        emit("speedup_closed_form_vs_best_peer", math.nan, "x")
    else:
        out(f"# best peer at worst e_w error <= {ODE_TARGET_ERROR:g}: {best} at rtol {found[best][0]:g}")
        emit("speedup_closed_form_vs_best_peer", found[best][1] / t_cf, "x")
    single = [
        best_of(partial(solve_pair, p, c, np.array([st * p.stokes_velocity])), 20, 0.05)[1] for p, c, st in problems
    ]
    emit("closed_form_single_lane_us", float(np.mean(single)) * 1e6, "us")

    model = get_model("current")
    pair = build_pairs(lib.case(MAP_CASE), model)[0]
    crit = criteria_for(pair, model, P_GT_DEFAULT)
    for n in LANE_COUNTS:
        v = np.geomspace(0.1, 100.0, n) * pair.stokes_velocity
        reps = 1 if n >= 1_000_000 and quick else (2 if n >= 1_000_000 else 5)
        t, cpu = _wall_and_cpu(lambda v=v: solve_pair(pair, crit, v), reps)
        emit(f"closed_form_per_lane_us_at_{n}", t / n * 1e6, "us")
        out(f"# {n} lanes: process CPU {cpu / n * 1e6:.3g} us per lane (all threads)")

    emit("closed_form_first_call_s", _first_call_seconds(None), "s")
    with tempfile.TemporaryDirectory() as cache:
        emit("closed_form_compile_s", _first_call_seconds(cache), "s")


_FIRST_CALL = """
import time
import numpy as np
import cradle
from cradle import MODELS, build_pairs, criteria_for
lib = cradle.load_library(); case = lib.case("lmu_cs_tn"); m = MODELS["current"]
p12, p23 = build_pairs(case, m)
t0 = time.perf_counter()
import cradle.solvers.closed_form.kernel
for n in (1, 2000):
    cradle.solve_pair(p12, criteria_for(p12, m), np.full(n, 0.1))
    cradle.series(p12, p23, m, np.full(n, 0.1), masses=case.particle_masses)
print(time.perf_counter() - t0)
"""


def _first_call_seconds(cache_dir: str | None) -> float:
    """Seconds from importing the kernel to the end of its first calls, in a fresh interpreter
    (``cache_dir``: an empty numba cache, so that everything compiles)."""
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    r = subprocess.run(
        [sys.executable, "-c", _FIRST_CALL], capture_output=True, text=True, env=env, timeout=600, check=False
    )
    if r.returncode:
        raise RuntimeError(f"first-call benchmark failed: {r.stderr.strip()[-2000:]}")
    return float(r.stdout.split()[-1])


def main(quick: bool = False) -> int:
    """Entry point of ``cradle bench [--quick]``; returns the exit status."""
    measure(quick=quick, out=lambda s: print(s, flush=True))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main(quick="--quick" in sys.argv))

"""Figure 7 study with the formal EHD solver (kd2006): cost, convergence and St_c.

    python benchmarks/ehd_bench.py [--n 48] [--points 30] [--procs 2] [--convergence] [--stc]

Runs `points` log-spaced Stokes numbers in [0.5, 30] on each of the two Figure 7 cases
(tb_hmu_ss, tb_lmu_cs) on `procs` worker processes and prints the wall time, the cost per
collision and e_w(St). --convergence adds the grid (32/48/64/96 cells), tolerance and entry-depth
study at a few St; --stc bisects the critical Stokes number of each case. BLAS threads are
pinned to one per process (the matrices are small; threading only adds contention).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import argparse  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402
from concurrent.futures import ProcessPoolExecutor  # noqa: E402

import numpy as np  # noqa: E402

from cradle.solvers.ehd.collision import EHDSettings, ehd_collision  # noqa: E402
from cradle.solvers.ehd.scales import ehd_theta  # noqa: E402

# Figure 7 caption (oil thicknesses in micrometres, see physics-notes erratum 2)
CASES = {
    "tb_hmu_ss": dict(E=1.93e11, nu=0.35, rho=8030.0, a=12.7e-3, mu=12.0, x0=294e-6),
    "tb_lmu_cs": dict(E=2.03e11, nu=0.28, rho=7830.0, a=12.7e-3, mu=5.12, x0=180e-6),
}


def case_args(name: str) -> dict:
    c = CASES[name]
    m = c["rho"] * 4.0 / 3.0 * math.pi * c["a"] ** 3
    return dict(
        reduced_mass_kg=m / 2,
        reduced_radius_m=c["a"] / 2,
        viscosity_Pa_s=c["mu"],
        theta_per_Pa=ehd_theta(c["E"], c["nu"]),
        x0_m=c["x0"],
    )


def v_for(St: float, args: dict) -> float:
    return St * 6 * math.pi * args["viscosity_Pa_s"] * args["reduced_radius_m"] ** 2 / args["reduced_mass_kg"]


def run_one(job):
    name, St, kw = job
    args = case_args(name)
    c0 = time.process_time()
    r = ehd_collision(v_for(St, args), **args, settings=EHDSettings(**kw))
    return name, St, kw, r, time.process_time() - c0


def st_c(name: str, kw: dict, lo=1.0, hi=4.0, tol=2e-3) -> tuple[float, int]:
    args = case_args(name)
    s = EHDSettings(**kw)
    agg = lambda St: ehd_collision(v_for(St, args), **args, settings=s).agglomerated  # noqa: E731
    assert agg(lo) and not agg(hi), (name, lo, hi)
    k = 0
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if agg(mid) else (lo, mid)
        k += 1
    return 0.5 * (lo + hi), k


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=EHDSettings().n_radial)
    ap.add_argument("--points", type=int, default=30)
    ap.add_argument("--procs", type=int, default=2)
    ap.add_argument("--convergence", action="store_true")
    ap.add_argument("--stc", action="store_true")
    a = ap.parse_args()

    Sts = np.geomspace(0.5, 30.0, a.points)
    jobs = [(name, float(St), dict(n_radial=a.n)) for name in CASES for St in Sts]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(a.procs) as ex:
        out = list(ex.map(run_one, jobs))
    wall = time.perf_counter() - t0
    cost = np.array([r.wall_time_s for *_, r, _ in out])
    cpu = np.array([c for *_, c in out])
    print(
        f"Figure 7 study: {len(jobs)} collisions, n_radial = {a.n}, {a.procs} processes: "
        f"wall {wall:.1f} s; per collision wall mean {cost.mean():.2f} s, max {cost.max():.2f} s; "
        f"CPU mean {cpu.mean():.2f} s, max {cpu.max():.2f} s, sum {cpu.sum():.1f} s; "
        f"load average {os.getloadavg()[0]:.1f}"
    )
    bad = [(n, St, r.status, r.message) for n, St, _, r, _ in out if r.status != "ok"]
    print(f"non-ok results: {len(bad)}", *bad, sep="\n  ")
    print(
        f"{'case':10s} {'St':>7s} {'eps':>9s} {'e_w':>8s} {'h_min um':>9s} {'p_max Pa':>9s} "
        f"{'w_max um':>9s} {'nfev':>6s} {'s':>5s}"
    )
    for n, St, _, r, _ in out:
        print(
            f"{n:10s} {St:7.3f} {r.epsilon:9.3e} {r.e_w:8.4f} {r.min_gap_m * 1e6:9.3f} "
            f"{r.peak_pressure_Pa:9.3e} {r.max_deformation_m * 1e6:9.3f} {r.nfev:6d} {r.wall_time_s:5.2f}"
        )

    if a.convergence:
        specs = [dict(n_radial=n) for n in (32, 48, 64, 96)]
        specs += [
            dict(n_radial=a.n, rtol=1e-5),
            dict(n_radial=a.n, rtol=1e-7, atol=1e-10),
            dict(n_radial=a.n, start_depth=0.02),
            dict(n_radial=a.n, start_depth=0.005),
        ]
        conv_jobs = [(name, St, kw) for name in CASES for St in (3.0, 6.0, 15.0, 30.0) for kw in specs]
        with ProcessPoolExecutor(a.procs) as ex:
            res = list(ex.map(run_one, conv_jobs))
        print("\nconvergence: e_w (status, s per collision)")
        for name in CASES:
            for St in (3.0, 6.0, 15.0, 30.0):
                row = [
                    f"{kw}: {r.e_w:.6f} ({r.status}, {r.wall_time_s:.2f}s)"
                    for nm, s_, kw, r, _ in res
                    if nm == name and s_ == St
                ]
                print(f"{name} St={St}:", *row, sep="\n    ")

    if a.stc:
        print("\ncritical Stokes number (e_w > e_w_min = 1e-3), bisection to 2e-3:")
        for name in CASES:
            for n in (32, a.n, 64):
                v, k = st_c(name, dict(n_radial=n))
                print(f"  {name} n_radial={n}: St_c = {v:.3f} ({k} bisections)")
            for ewmin in (1e-4, 1e-2):
                v, _ = st_c(name, dict(n_radial=a.n, e_w_min=ewmin))
                print(f"  {name} n_radial={a.n} e_w_min={ewmin:g}: St_c = {v:.3f}")


if __name__ == "__main__":
    main()

"""Grid convergence of the formal EHD models with Richardson error estimates.

    python benchmarks/ehd_convergence.py [--model kd2006|ehd-pv] [--grids 24 48 96]

For the two Figure 7 cases: e_w at a few St and the critical Stokes number St_c (bisection to
1e-4 relative) on three grids n, 2n, 4n. From the three values f_n, f_2n, f_4n the observed order
p = log2(|f_n - f_2n| / |f_2n - f_4n|) and the Richardson estimates of the discretisation error
of the default grid (the middle one), |f_2n - f_4n| (2^p) / (2^p - 1), and of the finest,
|f_2n - f_4n| / (2^p - 1), are printed (the default grid is 48 cells).
"""

from __future__ import annotations

import argparse
import math
import time

import cradle
from cradle.analysis.convergence import richardson as richardson_estimate
from cradle.physics.models import build_two_body_pair
from cradle.physics.piezoviscosity import ViscosityLaw
from cradle.solvers.ehd.collision import EHDSettings, ehd_collision
from cradle.solvers.ehd.piezoviscous import ehd_pv_collision


def run(pair, oil, model, n, St):
    s = EHDSettings(n_radial=n)
    args = (St * pair.stokes_velocity, pair.reduced_mass, pair.reduced_radius, pair.viscosity, pair.theta, pair.film.x0)
    if model == "kd2006":
        return ehd_collision(*args, settings=s)
    return ehd_pv_collision(*args, ViscosityLaw("barus", oil.pressure_viscosity), settings=s)


def st_c(pair, oil, model, n, lo=1.0, hi=4.0, rtol=1e-4):
    assert run(pair, oil, model, n, lo).agglomerated and not run(pair, oil, model, n, hi).agglomerated
    while hi - lo > rtol * hi:
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if run(pair, oil, model, n, mid).agglomerated else (lo, mid)
    return math.sqrt(lo * hi)


def richardson(f):
    """(observed order, error of the middle grid's value, error of the finest, verdict) by
    cradle.analysis.convergence.richardson: outside the asymptotic range (differences not shrinking
    monotonically, or the order more than ORDER_WINDOW from the formal order) the order is NaN or
    as observed, the middle grid's error the largest difference (an estimate), the finest's NaN."""
    r = richardson_estimate(*f)
    p = float(r["order"])
    if not bool(r["asymptotic"]):
        return p, float(r["error"]), math.nan, str(r["verdict"])
    return p, float(r["error"]), abs(f[1] - f[2]) / (2.0**p - 1.0), str(r["verdict"])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", default="kd2006", choices=("kd2006", "ehd-pv"))
    ap.add_argument("--grids", type=int, nargs=3, default=(24, 48, 96))
    ap.add_argument("--st", type=float, nargs="*", default=(3.0, 6.0, 15.0, 30.0))
    a = ap.parse_args()
    lib = cradle.load_library()
    model = cradle.get_model(a.model)
    t0 = time.process_time()
    print(
        f"model {a.model}, grids {a.grids}; columns: f_n f_2n f_4n | observed order p | "
        f"Richardson error of the {a.grids[1]}-cell value | of the {a.grids[2]}-cell value | asymptotic or not"
    )
    for name in ("tb_hmu_ss", "tb_lmu_cs"):
        case = lib.case(name)
        pair = build_two_body_pair(case, model)
        for St in a.st:
            f = [run(pair, case.oil, a.model, n, St).e_w for n in a.grids]
            p, e_mid, e_fine, verdict = richardson(f)
            print(
                f"{name} e_w(St={St:g}): {f[0]:.6f} {f[1]:.6f} {f[2]:.6f} | p = {p:.2f} | {e_mid:.2e} | "
                f"{e_fine:.2e} | {verdict}"
            )
        f = [st_c(pair, case.oil, a.model, n) for n in a.grids]
        p, e_mid, e_fine, verdict = richardson(f)
        print(f"{name} St_c: {f[0]:.5f} {f[1]:.5f} {f[2]:.5f} | p = {p:.2f} | {e_mid:.2e} | {e_fine:.2e} | {verdict}")
    print(f"# CPU {time.process_time() - t0:.1f} s")


if __name__ == "__main__":
    main()

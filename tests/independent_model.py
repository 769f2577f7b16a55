"""An independent implementation of the Donahue et al. (2010) series model, for pinned numbers.

Self-contained on purpose: numpy, scipy and PyYAML only, reading the raw data files
``config/materials.yaml``, ``oils.yaml`` and ``cases.yaml``; nothing from ``cradle`` is
imported, so a wrong reduced mass, theta, criterion or cascade in the package cannot
hide behind a shared helper. Written from the paper (eqs 1-13, sections 3.2-3.5) and
physics-notes sections 1-4:

* eqs 2-4 in the gap variable: dv/dx = K (1 - x/x_max)^2 / x, K = 6 pi mu a~^2 / m~, so
  v(x) = v0 - K I(x, x0) with I(a, b) = ln(b/a) - 2(b - a)/x_max + (b^2 - a^2)/(2 x_max^2);
* rebound at the largest gap at which x <= max(x_gt(v(x)), x_r, x_b) holds, first met
  from above (eq 11 with the instantaneous speed, eq 12 with the collision's initial
  relative speed, theta of eq 13 read as 2(1 - nu^2)/(pi E));
* rebound speed e_d v(x_reb), outbound u(x) = u_reb - K I(x_reb, x) up to x_f;
* series: 1-2, then 2-3, then whichever pair approaches, each repeat from the pair's x0,
  momentum conserved, a pair agglomerated when its last collision agglomerated;
  with ``continuous_gaps`` each repeat starts at the gap where the pair's last collision
  left it: its rest gap (where the approach, or the outbound motion after a rebound,
  stopped) or x_f after a separation.

Numerics differ from the package's on purpose: every root is found with
``scipy.optimize.brentq``; the glass-transition crossing is bracketed by scanning the
approach on a log grid from x0 down (the first grid point past p_gt), with a bounded
scalar maximisation of the axis pressure when no grid point reaches it; the
agglomeration cascade is run collision by collision until no pair approaches (round-off
ends it: the relative speeds halve at each agglomeration), with no shortcut.

Run it as a script to print the pinned numbers of the tests:
``python tests/independent_model.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from scipy.optimize import brentq, minimize_scalar

CONFIG = Path(__file__).resolve().parent.parent / "config"
P_ATM = 101_325.0  # Pa; eq 5 and eq 11 use absolute pressure
SCAN_POINTS = 4001  # log-grid points of the glass-transition scan along one approach
MAX_COLLISIONS = 20_000  # safety net of the cascade (a full FA cascade needs ~100)


def load(config_dir: Path = CONFIG) -> dict:
    """The three raw data files, as plain dicts."""
    out = {}
    for name in ("materials", "oils", "cases"):
        with open(config_dir / f"{name}.yaml", encoding="utf-8") as fh:
            out[name] = yaml.safe_load(fh)
    return out


@dataclass(frozen=True)
class PairProps:
    """Two like spheres of one material in one oil (SI)."""

    mass: float  # one particle, kg
    m_red: float  # reduced mass, kg
    a_red: float  # reduced radius, m
    mu: float  # Pa s
    e_d: float
    theta: float  # 1/Pa
    x_b: float  # m

    @property
    def K(self) -> float:
        """6 pi mu a~^2 / m~, m/s (St = v0 / K, eq 1)."""
        return 6.0 * math.pi * self.mu * self.a_red**2 / self.m_red


def pair_props(raw: dict, material: str, oil: str) -> PairProps:
    mat = raw["materials"][material]
    a = mat["radius_mm"] * 1e-3
    mass = 4.0 / 3.0 * math.pi * a**3 * mat["density_kg_m3"]
    E = mat["youngs_modulus_GPa"] * 1e9
    nu = mat["poisson_ratio"]
    return PairProps(
        mass=mass,
        m_red=mass * mass / (mass + mass),
        a_red=a * a / (a + a),
        mu=raw["oils"][oil]["viscosity_cP"] * 1e-3,
        e_d=mat["dry_restitution"],
        theta=2.0 * (1.0 - nu**2) / (math.pi * E),
        x_b=mat.get("roughness_um", 1.0) * 1e-6,
    )


def radius(raw: dict, material: str) -> float:
    return raw["materials"][material]["radius_mm"] * 1e-3


# ----------------------------------------------------------------------------- eqs 5, 8, 11, 12


def layer_integral(a: float, b: float, x_max: float) -> float:
    """I(a, b) = int_a^b (1 - s/x_max)^2 / s ds."""
    return math.log(b / a) - 2.0 * (b - a) / x_max + (b * b - a * a) / (2.0 * x_max**2)


def x_gt(v: float, p: PairProps, x_max: float, p_gt: float) -> float:
    """Eq 11."""
    q = 3.0 * p.mu * p.a_red * v
    return math.sqrt(q * x_max**2 / ((p_gt - P_ATM) * x_max**2 + q))


def x_r(v0: float, p: PairProps) -> float:
    """Eq 12 (3 pi, the collision's initial relative speed)."""
    return (3.0 * math.pi * p.theta * p.mu * p.a_red**1.5 * v0 / math.sqrt(2.0)) ** 0.4


def x_excess(h: float, a: float, x0: float) -> float:
    """Eq 8: final 2-3 film thickness from the bridge height h."""
    root = math.sqrt(a * a - h * h / 4.0)
    return (h * h - 2.0 * a * (a - root) + 3.0 * x0 * (a + root)) / (6.0 * a)


def x_excess_from_volume(h: float, a: float, x0: float) -> float:
    """Eqs 6-7: the indented-cylinder volume over one cap area (eq 8 must equal it)."""
    delta = a - math.sqrt(a * a - h * h / 4.0)
    v_cyl = h * h / 4.0 * math.pi * (2.0 * delta + x0)
    v_cap = math.pi / 3.0 * (3.0 * a - delta) * delta**2
    return (v_cyl - 2.0 * v_cap) / (2.0 * math.pi * a * delta)


# ----------------------------------------------------------------------------- one pair collision


@dataclass(frozen=True)
class PairResult:
    separating_speed: float  # m/s, 0 when agglomerated
    agglomerated: bool
    rebound_gap: float  # m, NaN when the approach stopped first
    criterion: str  # "gt", "r", "b" or "none"
    end_gap: float = math.nan  # m: where the pair came to rest (agglomerated) or x_f (separated)


def collide_pair(v0: float, p: PairProps, x0: float, x_f: float, x_max: float, p_gt: float) -> PairResult:
    """A two-body collision at relative approach speed v0 (m/s) on a film (x0, x_f, x_max)."""
    K = p.K
    st = v0 / K
    u0 = math.log(x0)

    def speed(x):  # approach speed at gap x
        return v0 - K * layer_integral(x, x0, x_max)

    # where the approach stops: I(x*, x0) = St (I >= ln(x0/x) - 2 x0/x_max bounds the bracket)
    # (at the round-off speeds that end an agglomeration cascade, I(x0, x0) - St may round to >= 0:
    # the approach then stops within round-off of x0)
    def F(u):
        return layer_integral(math.exp(u), x0, x_max) - st

    u_lo = u0 - st - 2.0 * x0 / x_max - 1.0
    u_star = brentq(F, u_lo, u0, xtol=1e-15, rtol=1e-15) if F(u0) < 0.0 else u0
    x_star = math.exp(u_star)

    # glass transition: f(u) >= 0 <=> x <= x_gt(v(x)) <=> axis pressure >= p_gt
    log_thr = math.log(p_gt - P_ATM)

    def f(u):
        x = math.exp(u)
        v = speed(x)
        gauge = 3.0 * p.mu * p.a_red * v * (1.0 / x**2 - 1.0 / x_max**2)
        return math.log(gauge) - log_thr if (v > 0.0 and gauge > 0.0) else -math.inf

    candidates = []  # (gap, name)
    if f(u0) >= 0.0:
        candidates.append((x0, "gt"))
    else:
        grid = np.linspace(u0, u_star, SCAN_POINTS)[:-1]
        xg = np.exp(grid)
        vg = v0 - K * (grid[0] - grid - 2.0 * (x0 - xg) / x_max + (x0**2 - xg**2) / (2.0 * x_max**2))
        with np.errstate(divide="ignore", invalid="ignore"):
            gauge = 3.0 * p.mu * p.a_red * vg * (1.0 / xg**2 - 1.0 / x_max**2)
            vals = np.where((vg > 0) & (gauge > 0), np.log(gauge) - log_thr, -np.inf)
        hit = np.flatnonzero(vals >= 0.0)
        if hit.size:
            k = hit[0]
            candidates.append((math.exp(brentq(f, grid[k], grid[k - 1], xtol=1e-15, rtol=1e-15)), "gt"))
        else:  # the pressure peak may rise above p_gt between two grid points
            k = int(np.argmax(vals))
            lo, hi = grid[min(k + 1, grid.size - 1)], grid[max(k - 1, 0)]
            opt = minimize_scalar(lambda u: -f(u), bounds=(lo, hi), method="bounded", options={"xatol": 1e-14})
            if -opt.fun >= 0.0:
                candidates.append((math.exp(brentq(f, opt.x, hi, xtol=1e-15, rtol=1e-15)), "gt"))
    for gap, name in ((x_r(v0, p), "r"), (p.x_b, "b")):
        if gap >= x0:
            candidates.append((x0, name))
        elif gap > x_star:
            candidates.append((gap, name))
    if not candidates:
        return PairResult(0.0, True, math.nan, "none", x_star)
    x_reb, name = max(candidates, key=lambda c: c[0])  # max keeps the first of equal gaps
    u_reb = p.e_d * speed(x_reb)
    u_out = u_reb - K * layer_integral(x_reb, x_f, x_max)
    if u_out > 0.0:
        return PairResult(u_out, False, x_reb, name, x_f)
    # the outbound motion stops where K I(x_reb, x) = u_reb
    x_rest = (
        math.exp(
            brentq(
                lambda u: u_reb - K * layer_integral(x_reb, math.exp(u), x_max),
                math.log(x_reb),
                math.log(x_f),
                xtol=1e-15,
                rtol=1e-15,
            )
        )
        if u_reb > 0.0
        else x_reb
    )
    return PairResult(0.0, True, x_reb, name, x_rest)


# ----------------------------------------------------------------------------- three bodies


@dataclass(frozen=True)
class SeriesResult:
    outcome: str  # FA, NC, RNC, FS
    e_w12: float
    e_w23: float
    n_collisions: int
    velocities: tuple[float, float, float]
    n_rebounds: tuple[int, int] = (0, 0)  # rebounds of pair 1-2 and of pair 2-3


def three_body_case(raw: dict, name: str) -> dict:
    return raw["cases"]["three_body"][name]


def series(
    raw: dict, case: str, v0: float, p_gt: float = 5.5e8, x0_23: float | None = None, continuous_gaps: bool = False
) -> SeriesResult:
    """The series model for a Table 2 case at striker speed v0 (m/s).

    ``x0_23`` (m) replaces the case's initial 2-3 film (x_excess,2-3 stays as given).
    ``continuous_gaps``: each repeat of a pair starts where its last collision left it.
    """
    c = three_body_case(raw, case)
    p = pair_props(raw, c["material"], c["oil"])
    x0_12 = c["x0_12_um"] * 1e-6
    x0_23 = c["x0_23_um"] * 1e-6 if x0_23 is None else x0_23
    if "x_excess_23_um" in c:
        xe = c["x_excess_23_um"] * 1e-6
    else:
        xe = x_excess(c["bridge_height_um"] * 1e-6, radius(raw, c["material"]), x0_23)
    films = ((x0_12, x0_12, x0_12), (x0_23, xe, xe))  # (x0, x_f, x_max) of 1-2 and 2-3
    v = [v0, 0.0, 0.0]
    agglomerated = [False, False]
    start = [films[0][0], films[1][0]]
    rebounds = [0, 0]
    k, n = 0, 0
    while v[k] - v[k + 1] > 0.0 and n < MAX_COLLISIONS:
        rel = v[k] - v[k + 1]
        r = collide_pair(rel, p, start[k], films[k][1], films[k][2], p_gt)
        vcm = 0.5 * (v[k] + v[k + 1])  # equal masses
        v[k], v[k + 1] = vcm - 0.5 * r.separating_speed, vcm + 0.5 * r.separating_speed
        agglomerated[k] = r.agglomerated
        rebounds[k] += not math.isnan(r.rebound_gap)
        if continuous_gaps:
            start[k] = r.end_gap
        n += 1
        k = 1 - k
    if n >= MAX_COLLISIONS:
        raise RuntimeError(f"{case} at {v0} m/s: the cascade did not end in {MAX_COLLISIONS} collisions")
    e12 = 0.0 if agglomerated[0] else (v[1] - v[0]) / v0
    e23 = 0.0 if agglomerated[1] else (v[2] - v[1]) / v0
    outcome = {(True, True): "FA", (True, False): "NC", (False, True): "RNC", (False, False): "FS"}[tuple(agglomerated)]
    return SeriesResult(outcome, e12, e23, n, tuple(v), tuple(rebounds))


def two_body(raw: dict, case: str, v0: float, p_gt: float = 5.5e8) -> PairResult:
    """A two-body case of cases.yaml (dry striker on a wetted target: x0 = x_f = x_max)."""
    c = raw["cases"]["two_body"][case]
    p = pair_props(raw, c["material"], c["oil"])
    x0 = c["x0_um"] * 1e-6
    return collide_pair(v0, p, x0, x0, x0, p_gt)


def critical_stokes(raw: dict, case: str, pair: str, st_lo: float, st_hi: float, p_gt: float = 5.5e8) -> float:
    """St (of the 1-2 pair at the striker speed) at which pair '12' or '23' stops being agglomerated.

    [st_lo, st_hi] must bracket the change (agglomerated at st_lo, not at st_hi); brentq
    locates the jump of the +/-1 indicator to 1e-12 relative.
    """
    c = three_body_case(raw, case)
    K = pair_props(raw, c["material"], c["oil"]).K
    idx = 0 if pair == "12" else 1
    agg = {"FA": (True, True), "NC": (True, False), "RNC": (False, True), "FS": (False, False)}

    def indicator(st):
        return -1.0 if agg[series(raw, case, st * K, p_gt).outcome][idx] else 1.0

    if not (indicator(st_lo) < 0.0 < indicator(st_hi)):
        raise ValueError(f"[{st_lo}, {st_hi}] does not bracket the separation of pair {pair} in {case}")
    return brentq(indicator, st_lo, st_hi, xtol=1e-13, rtol=1e-12)


def two_body_critical_stokes(raw: dict, case: str, st_lo: float, st_hi: float, p_gt: float = 5.5e8) -> float:
    """St at which a two-body case starts to separate: the root of the outbound speed at x_f."""
    c = raw["cases"]["two_body"][case]
    p = pair_props(raw, c["material"], c["oil"])
    x0 = c["x0_um"] * 1e-6

    def indicator(st):
        return -1.0 if collide_pair(st * p.K, p, x0, x0, x0, p_gt).agglomerated else 1.0

    if not (indicator(st_lo) < 0.0 < indicator(st_hi)):
        raise ValueError(f"[{st_lo}, {st_hi}] does not bracket the separation of {case}")
    return brentq(indicator, st_lo, st_hi, xtol=1e-13, rtol=1e-12)


def pair_of_case(raw: dict, case: str, which: str) -> tuple[PairProps, tuple[float, float, float]]:
    """(properties, (x0, x_f, x_max)) of pair '12' or '23' of a three-body case."""
    c = three_body_case(raw, case)
    p = pair_props(raw, c["material"], c["oil"])
    if which == "12":
        x0 = c["x0_12_um"] * 1e-6
        return p, (x0, x0, x0)
    xe = c["x_excess_23_um"] * 1e-6
    return p, (c["x0_23_um"] * 1e-6, xe, xe)


def _print_pins() -> None:
    """Print the numbers that tests/physics/test_pinned_numbers.py pins (full precision)."""
    raw = load()
    for case in ("hmu_cs_tk", "lmu_cs_tn"):
        p, (_, _, xm) = pair_of_case(raw, case, "12")
        print(case, f"m={p.mass!r} K={p.K!r} St(0.5)={0.5 / p.K!r} theta={p.theta!r}")
        print("  x_gt(0.5)", repr(x_gt(0.5, p, xm, 5.5e8)), "x_r(0.5)", repr(x_r(0.5, p)))
        for which, speeds in (("12", (1.0, 1.5, 2.0)), ("23", (0.3, 0.6, 1.0))):
            p, film = pair_of_case(raw, case, which)
            for v in speeds:
                r = collide_pair(v, p, *film, 5.5e8)
                print(f"  pair {which} at {v}: e_w={r.separating_speed / v!r} gap={r.rebound_gap!r} {r.criterion}")
    print(
        "x_excess(12.59 mm)",
        repr(x_excess(12.59e-3, 12.7e-3, 10e-6)),
        repr(x_excess_from_volume(12.59e-3, 12.7e-3, 10e-6)),
    )
    for case in ("tb_hmu_ss", "tb_lmu_cs"):
        c = raw["cases"]["two_body"][case]
        print(
            case,
            "K",
            repr(pair_props(raw, c["material"], c["oil"]).K),
            "St_c",
            repr(two_body_critical_stokes(raw, case, 2.0, 6.0)),
        )
        for v in (0.5, 1.0, 2.0):
            r = two_body(raw, case, v)
            print(" ", v, repr(r.separating_speed / v), repr(r.rebound_gap), r.criterion)
    for case, p_gt, speeds in (
        ("hmu_cs_tk", 5.5e8, (1.0, 1.38, 2.0)),
        ("lmu_cs_tn", 5.5e8, (0.4, 0.75, 1.2)),
        ("lmu_cs_tn", 2.0e8, (0.498,)),
    ):
        for v in speeds:
            r = series(raw, case, v, p_gt)
            print(case, p_gt, v, r.outcome, repr(r.e_w12), repr(r.e_w23), r.n_collisions)
    for case, pair, lo, hi in (
        ("hmu_cs_tk", "12", 4.5, 5.1),
        ("hmu_cs_tk", "23", 5.1, 5.5),
        ("lmu_cs_tn", "23", 5.0, 5.5),
        ("lmu_cs_tn", "12", 7.0, 8.0),
    ):
        print(case, f"St_c{pair}", repr(critical_stokes(raw, case, pair, lo, hi)))


if __name__ == "__main__":
    _print_pins()

"""Absolute numbers pinned by an independent computation (tests/independent_model.py).

Every other two- and three-body test compares solvers that share cradle's parameters, so a
wrong reduced mass, theta or criterion would pass them. Here each number is

* a literal: the first block was computed by hand and with numpy against the paper; the others
  were computed by ``tests/independent_model.py`` (``python tests/independent_model.py``
  prints them at full precision), a short script written from the paper that imports nothing
  from cradle and uses its own root finding;
* checked twice: the independent script must reproduce it (so the literal is not a typo)
  and cradle's public API must give the same number.

Tolerance: 1e-6 relative (the literals carry 7-10 significant digits); outcomes exactly.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import independent_model as im
import numpy as np
import pytest

import cradle
from cradle.analysis.transitions import critical_stokes
from cradle.physics.lubrication import elastohydrodynamic_gap, glass_transition_gap

RAW = im.load()
LIB = cradle.load_library()
CURRENT = cradle.get_model("current")
RTOL = 1e-6
P_GT = 5.5e8


# ----------------------------------------------------------------------------- independent side


def _ind_pair(case, which="12"):
    return im.pair_of_case(RAW, case, which)


def _ind_pair_collision(case, which, v, field):
    p, film = _ind_pair(case, which)
    r = im.collide_pair(v, p, *film, P_GT)
    return r.separating_speed / v if field == "e_w" else r.rebound_gap


def _ind_two_body(case, v, field):
    r = im.two_body(RAW, case, v, P_GT)
    return r.separating_speed / v if field == "e_w" else r.rebound_gap


def _ind_two_body_props(case):
    c = RAW["cases"]["two_body"][case]
    return im.pair_props(RAW, c["material"], c["oil"])


# ----------------------------------------------------------------------------- cradle side


def _cr_pairs(case):
    return cradle.build_pairs(LIB.case(case), CURRENT)


def _cr_pair_collision(case, which, v, field):
    pair = _cr_pairs(case)[0 if which == "12" else 1]
    r = cradle.solve_pair(pair, cradle.criteria_for(pair, CURRENT, P_GT), [v])
    return float(r.e_w[0] if field == "e_w" else r.rebound_gap[0])


def _cr_two_body(case, v, field):
    r = cradle.collide(LIB.case(case), "current", [v], p_gt=P_GT)
    return float(r.e_w[0] if field == "e_w" else r.rebound_gap[0])


def _cr_bridge_case(h_um):
    """A copy of hmu_cs_tk defined by its bridge height (eq 8), through the config loader."""
    entry = dict(RAW["cases"]["three_body"]["hmu_cs_tk"])
    entry.pop("x_excess_23_um")
    entry["bridge_height_um"] = h_um
    lib = cradle.load_library(extra_cases={"three_body": {"hmu_cs_tk_bridge": entry}})
    return lib.case("hmu_cs_tk_bridge")


def _cr_two_body_stokes_velocity(case):
    r = cradle.collide(LIB.case(case), "current", [1.0], p_gt=P_GT)
    return 1.0 / float(r.stokes[0])


def _cr_two_body_critical(case, lo, hi):
    """Bisection (in St) of the first separating speed of a two-body case through cradle.collide."""
    K = _cr_two_body_stokes_velocity(case)

    def agg(st):
        return bool(cradle.collide(LIB.case(case), "current", [st * K], p_gt=P_GT).agglomerated[0])

    assert agg(lo) and not agg(hi)
    for _ in range(60):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if agg(mid) else (lo, mid)
    return hi


# ----------------------------------------------------------------------------- the pins


@dataclass(frozen=True)
class Pin:
    name: str
    value: float
    independent: Callable[[], float]
    cradle: Callable[[], float]
    rtol: float = RTOL
    atol: float = 0.0


PINS = [
    # --- hµ_cs_tk (chrome steel, 12000 cP): computed by hand and numpy from the paper ---
    Pin(
        "hmu_cs_tk particle mass m [kg]",
        0.0671833,
        lambda: _ind_pair("hmu_cs_tk")[0].mass,
        lambda: LIB.case("hmu_cs_tk").material.mass,
    ),
    Pin(
        "hmu_cs_tk K = 6 pi mu a~^2/m~ [m/s]",
        0.2715178,
        lambda: _ind_pair("hmu_cs_tk")[0].K,
        lambda: _cr_pairs("hmu_cs_tk")[0].stokes_velocity,
    ),
    Pin(
        "hmu_cs_tk St(0.5 m/s)",
        1.84150,
        lambda: 0.5 / _ind_pair("hmu_cs_tk")[0].K,
        lambda: float(cradle.collide(LIB.case("hmu_cs_tk"), "current", [0.5]).stokes[0]),
    ),
    Pin(
        "hmu_cs_tk theta [1/Pa]",
        2.890191e-12,
        lambda: _ind_pair("hmu_cs_tk")[0].theta,
        lambda: _cr_pairs("hmu_cs_tk")[0].theta,
    ),
    Pin(
        "hmu_cs_tk x_gt(0.5 m/s, x_max 412 um) [um]",
        14.40841,
        lambda: 1e6 * im.x_gt(0.5, _ind_pair("hmu_cs_tk")[0], 412e-6, P_GT),
        lambda: (
            1e6
            * float(
                glass_transition_gap(
                    0.5, _cr_pairs("hmu_cs_tk")[0].viscosity, _cr_pairs("hmu_cs_tk")[0].reduced_radius, 412e-6, P_GT
                )
            )
        ),
    ),
    Pin(
        "hmu_cs_tk x_r(0.5 m/s) [um]",
        5.090938,
        lambda: 1e6 * im.x_r(0.5, _ind_pair("hmu_cs_tk")[0]),
        lambda: (
            1e6
            * float(
                elastohydrodynamic_gap(
                    0.5,
                    _cr_pairs("hmu_cs_tk")[0].theta,
                    _cr_pairs("hmu_cs_tk")[0].viscosity,
                    _cr_pairs("hmu_cs_tk")[0].reduced_radius,
                )
            )
        ),
    ),
    Pin(
        "hmu_cs_tk pair 1-2 e_w(1.5 m/s)",
        0.4232907127,
        lambda: _ind_pair_collision("hmu_cs_tk", "12", 1.5, "e_w"),
        lambda: _cr_pair_collision("hmu_cs_tk", "12", 1.5, "e_w"),
    ),
    Pin(
        "hmu_cs_tk pair 1-2 rebound gap(1.5 m/s) [um]",
        21.09079,
        lambda: 1e6 * _ind_pair_collision("hmu_cs_tk", "12", 1.5, "gap"),
        lambda: 1e6 * _cr_pair_collision("hmu_cs_tk", "12", 1.5, "gap"),
    ),
    Pin(
        "hmu_cs_tk pair 1-2 e_w(2.0 m/s)",
        0.6145226347,
        lambda: _ind_pair_collision("hmu_cs_tk", "12", 2.0, "e_w"),
        lambda: _cr_pair_collision("hmu_cs_tk", "12", 2.0, "e_w"),
    ),
    Pin(
        "hmu_cs_tk pair 1-2 rebound gap(2.0 m/s) [um]",
        25.92066,
        lambda: 1e6 * _ind_pair_collision("hmu_cs_tk", "12", 2.0, "gap"),
        lambda: 1e6 * _cr_pair_collision("hmu_cs_tk", "12", 2.0, "gap"),
    ),
    # eq 8 at h = 12.59 mm, x_0,2-3 = 10 um: 1532.866 um. Table 2's 1534 um is h = 12.5948 mm;
    # 12.59 mm is that h to four digits (h in [12.585, 12.595] mm gives 1531.7-1534.04 um).
    Pin(
        "x_excess(h 12.59 mm, x0 10 um, a 12.7 mm) [um]",
        1532.866036,
        lambda: 1e6 * im.x_excess(12.59e-3, 12.7e-3, 10e-6),
        lambda: 1e6 * _cr_bridge_case(12590).x_excess_23,
    ),
    Pin(
        "x_excess(h 12.59 mm) as V_cyl,ind / A_cap (eqs 6-7) [um]",
        1532.866036,
        lambda: 1e6 * im.x_excess_from_volume(12.59e-3, 12.7e-3, 10e-6),
        lambda: 1e6 * _cr_bridge_case(12590).x_excess_23,
    ),
    # --- lµ_cs_tn (chrome steel, 5120 cP), computed by independent_model.py ---
    Pin(
        "lmu_cs_tn K [m/s]",
        0.115847588017,
        lambda: _ind_pair("lmu_cs_tn")[0].K,
        lambda: _cr_pairs("lmu_cs_tn")[0].stokes_velocity,
    ),
    Pin(
        "lmu_cs_tn St(0.5 m/s)",
        4.31601562500,
        lambda: 0.5 / _ind_pair("lmu_cs_tn")[0].K,
        lambda: float(cradle.collide(LIB.case("lmu_cs_tn"), "current", [0.5]).stokes[0]),
    ),
    Pin(
        "lmu_cs_tn x_gt(0.5 m/s, x_max 202 um) [um]",
        9.40707680006,
        lambda: 1e6 * im.x_gt(0.5, _ind_pair("lmu_cs_tn")[0], 202e-6, P_GT),
        lambda: (
            1e6
            * float(
                glass_transition_gap(
                    0.5, _cr_pairs("lmu_cs_tn")[0].viscosity, _cr_pairs("lmu_cs_tn")[0].reduced_radius, 202e-6, P_GT
                )
            )
        ),
    ),
    Pin(
        "lmu_cs_tn x_r(0.5 m/s) [um]",
        3.62103976060,
        lambda: 1e6 * im.x_r(0.5, _ind_pair("lmu_cs_tn")[0]),
        lambda: (
            1e6
            * float(
                elastohydrodynamic_gap(
                    0.5,
                    _cr_pairs("lmu_cs_tn")[0].theta,
                    _cr_pairs("lmu_cs_tn")[0].viscosity,
                    _cr_pairs("lmu_cs_tn")[0].reduced_radius,
                )
            )
        ),
    ),
    Pin(
        "lmu_cs_tn pair 1-2 e_w(1.0 m/s)",
        0.660348312853,
        lambda: _ind_pair_collision("lmu_cs_tn", "12", 1.0, "e_w"),
        lambda: _cr_pair_collision("lmu_cs_tn", "12", 1.0, "e_w"),
    ),
    Pin(
        "lmu_cs_tn pair 1-2 rebound gap(1.0 m/s) [um]",
        12.1430580075,
        lambda: 1e6 * _ind_pair_collision("lmu_cs_tn", "12", 1.0, "gap"),
        lambda: 1e6 * _cr_pair_collision("lmu_cs_tn", "12", 1.0, "gap"),
    ),
    Pin(
        "lmu_cs_tn pair 1-2 e_w(2.0 m/s)",
        0.864952907052,
        lambda: _ind_pair_collision("lmu_cs_tn", "12", 2.0, "e_w"),
        lambda: _cr_pair_collision("lmu_cs_tn", "12", 2.0, "e_w"),
    ),
    # the 2-3 film (x0 10 um, x_max = x_f = 892 um): agglomerates at 0.3 m/s after a gt rebound
    # at 6.72 um; at 0.6 m/s the axis pressure exceeds p_gt already at x0 (immediate rebound)
    Pin(
        "lmu_cs_tn pair 2-3 rebound gap(0.3 m/s) [um]",
        6.72315710801,
        lambda: 1e6 * _ind_pair_collision("lmu_cs_tn", "23", 0.3, "gap"),
        lambda: 1e6 * _cr_pair_collision("lmu_cs_tn", "23", 0.3, "gap"),
    ),
    Pin(
        "lmu_cs_tn pair 2-3 e_w(0.3 m/s)",
        0.0,
        lambda: _ind_pair_collision("lmu_cs_tn", "23", 0.3, "e_w"),
        lambda: _cr_pair_collision("lmu_cs_tn", "23", 0.3, "e_w"),
    ),
    Pin(
        "lmu_cs_tn pair 2-3 e_w(0.6 m/s), immediate rebound",
        0.408205743163,
        lambda: _ind_pair_collision("lmu_cs_tn", "23", 0.6, "e_w"),
        lambda: _cr_pair_collision("lmu_cs_tn", "23", 0.6, "e_w"),
    ),
    Pin(
        "lmu_cs_tn pair 2-3 e_w(1.0 m/s), immediate rebound",
        0.640923445898,
        lambda: _ind_pair_collision("lmu_cs_tn", "23", 1.0, "e_w"),
        lambda: _cr_pair_collision("lmu_cs_tn", "23", 1.0, "e_w"),
    ),
    # --- two-body cases of Figure 7 (dry striker on a wetted target, x0 = x_f = x_max) ---
    Pin(
        "tb_hmu_ss K [m/s]",
        0.264755199498,
        lambda: _ind_two_body_props("tb_hmu_ss").K,
        lambda: _cr_two_body_stokes_velocity("tb_hmu_ss"),
    ),
    Pin(
        "tb_hmu_ss e_w(0.5 m/s) (agglomerates on approach)",
        0.0,
        lambda: _ind_two_body("tb_hmu_ss", 0.5, "e_w"),
        lambda: _cr_two_body("tb_hmu_ss", 0.5, "e_w"),
    ),
    Pin(
        "tb_hmu_ss e_w(1.0 m/s)",
        0.127169798431,
        lambda: _ind_two_body("tb_hmu_ss", 1.0, "e_w"),
        lambda: _cr_two_body("tb_hmu_ss", 1.0, "e_w"),
    ),
    Pin(
        "tb_hmu_ss rebound gap(1.0 m/s) [um]",
        15.6818018527,
        lambda: 1e6 * _ind_two_body("tb_hmu_ss", 1.0, "gap"),
        lambda: 1e6 * _cr_two_body("tb_hmu_ss", 1.0, "gap"),
    ),
    Pin(
        "tb_hmu_ss e_w(2.0 m/s)",
        0.628357960511,
        lambda: _ind_two_body("tb_hmu_ss", 2.0, "e_w"),
        lambda: _cr_two_body("tb_hmu_ss", 2.0, "e_w"),
    ),
    Pin(
        "tb_lmu_cs e_w(0.5 m/s)",
        0.160031059843,
        lambda: _ind_two_body("tb_lmu_cs", 0.5, "e_w"),
        lambda: _cr_two_body("tb_lmu_cs", 0.5, "e_w"),
    ),
    Pin(
        "tb_lmu_cs rebound gap(0.5 m/s) [um]",
        7.18436192918,
        lambda: 1e6 * _ind_two_body("tb_lmu_cs", 0.5, "gap"),
        lambda: 1e6 * _cr_two_body("tb_lmu_cs", 0.5, "gap"),
    ),
    Pin(
        "tb_lmu_cs e_w(2.0 m/s)",
        0.876007331557,
        lambda: _ind_two_body("tb_lmu_cs", 2.0, "e_w"),
        lambda: _cr_two_body("tb_lmu_cs", 2.0, "e_w"),
    ),
    Pin(
        "tb_hmu_ss critical St (current model)",
        3.44445400245,
        lambda: im.two_body_critical_stokes(RAW, "tb_hmu_ss", 2.0, 6.0),
        lambda: _cr_two_body_critical("tb_hmu_ss", 2.0, 6.0),
    ),
    Pin(
        "tb_lmu_cs critical St (current model)",
        3.86018107619,
        lambda: im.two_body_critical_stokes(RAW, "tb_lmu_cs", 2.0, 6.0),
        lambda: _cr_two_body_critical("tb_lmu_cs", 2.0, 6.0),
    ),
]


@pytest.mark.parametrize("pin", PINS, ids=lambda p: p.name)
def test_independent_script_reproduces_pin(pin):
    assert pin.independent() == pytest.approx(pin.value, rel=pin.rtol, abs=pin.atol)


@pytest.mark.parametrize("pin", PINS, ids=lambda p: p.name)
def test_cradle_reproduces_pin(pin):
    assert pin.cradle() == pytest.approx(pin.value, rel=pin.rtol, abs=pin.atol)


def test_table2_excess_lies_within_the_rounding_of_the_bridge_height():
    """1534 um (Table 2, hµ_cs_tk) is eq 8 at a bridge height that rounds to 12.59 mm."""
    lo, hi = (1e6 * im.x_excess(h, 12.7e-3, 10e-6) for h in (12.585e-3, 12.595e-3))
    assert lo < 1534.0 < hi
    assert 1e6 * _cr_bridge_case(12595).x_excess_23 == pytest.approx(1534.0, abs=0.05)


# ----------------------------------------------------------------------------- three-body series


#: (case, p_gt Pa, striker speed m/s) -> (outcome, e_w,1-2, e_w,2-3), from independent_model.series.
SERIES_PINS = {
    ("hmu_cs_tk", 5.5e8, 1.00): ("FA", 0.0, 0.0),
    ("hmu_cs_tk", 5.5e8, 1.38): ("RNC", 0.0124761071986, 0.0),
    ("hmu_cs_tk", 5.5e8, 2.00): ("FS", 0.0520025825663, 0.317778786919),
    ("lmu_cs_tn", 5.5e8, 0.40): ("FA", 0.0, 0.0),
    ("lmu_cs_tn", 5.5e8, 0.75): ("NC", 0.0, 0.267398203602),
    ("lmu_cs_tn", 5.5e8, 1.20): ("FS", 0.0169020805385, 0.567549619010),
    # lµ_cs_tn at p_gt = 2e8 Pa has an RNC window near St 4.3 (small e_w,1-2)
    ("lmu_cs_tn", 2.0e8, 0.498): ("RNC", 0.0124463335038, 0.0),
}


@pytest.mark.parametrize("key", list(SERIES_PINS), ids=lambda k: f"{k[0]}-{k[1]:.2g}Pa-{k[2]}m_s")
def test_series_pins(key):
    case, p_gt, v0 = key
    outcome, e12, e23 = SERIES_PINS[key]
    ind = im.series(RAW, case, v0, p_gt)
    res = cradle.collide(LIB.case(case), "current", [v0], p_gt=p_gt)
    assert ind.outcome == outcome and res.outcome_names[0] == outcome
    for got in ((ind.e_w12, ind.e_w23), (float(res.e_w12[0]), float(res.e_w23[0]))):
        assert got[0] == pytest.approx(e12, rel=RTOL, abs=0.0)
        assert got[1] == pytest.approx(e23, rel=RTOL, abs=0.0)
    if outcome == "FA":  # all three at the common velocity: momentum m v0 over 3 m
        np.testing.assert_allclose(ind.velocities, v0 / 3.0, rtol=1e-12)
        np.testing.assert_allclose(res.final_velocities[0], v0 / 3.0, rtol=1e-12)


#: critical Stokes numbers of the series model at 5.5e8 Pa (first St at which each pair separates)
CRITICAL_PINS = {
    ("hmu_cs_tk", "12"): (4.99470705945, (4.5, 5.1)),
    ("hmu_cs_tk", "23"): (5.21505985585, (5.1, 5.5)),
    ("lmu_cs_tn", "23"): (5.23826461845, (5.0, 5.5)),
    ("lmu_cs_tn", "12"): (7.56484940496, (7.0, 8.0)),
}


@pytest.mark.parametrize("key", list(CRITICAL_PINS), ids=lambda k: f"{k[0]}-St_c{k[1]}")
def test_critical_stokes_pins(key):
    case, pair = key
    value, (lo, hi) = CRITICAL_PINS[key]
    assert im.critical_stokes(RAW, case, pair, lo, hi) == pytest.approx(value, rel=RTOL)
    got = critical_stokes(LIB.case(case), "current", p_gt=P_GT, st_range=(1.0, 20.0), n_grid=200, rtol=1e-12)
    assert got[f"st_c{pair}"] == pytest.approx(value, rel=RTOL)

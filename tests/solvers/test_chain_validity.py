"""Model-validity checks of chains: each contact's Re, Ca, gap ratio and St resolution at its own
approach speeds (Re at the largest, Ca and St at the first), recorded by the series kernels.

Against the two-body flags (N = 2, equal), the three-body flags (N = 3: never stricter than the
three-body bounds, equal where the recorded speed is the bound), thresholds computed by hand,
recorded speeds against closed-form collision sequences, and the energy bound of docs/chains.md."""

from __future__ import annotations

import json
import logging
import math

import numpy as np
import pytest

import cradle
from cradle.cli import main
from cradle.physics.chain import Body, ChainCase, Contact, chain_of, uniform_chain
from cradle.physics.validity import VALIDITY_BIT, ValidityThresholds, chain_validity, relative_speed_bound

LIB = cradle.load_library()
RE, CA, GAP, ST = (VALIDITY_BIT[n] for n in ("reynolds", "capillary", "gap_ratio", "stokes_unresolved"))
#: thresholds at which both Re and Ca checks fire within the St sweeps below
STRICT = ValidityThresholds(re_max=0.01, ca_min=3e4)


ST_SWEEP = np.geomspace(0.3, 3000.0, 160)


def _speeds(chain, st=ST_SWEEP):
    return st * chain.stokes_velocity(0)


def _re(oil, v, x0):
    return oil.density * v * x0 / oil.viscosity


def _ca(oil, reduced_radius, v, x0):
    return 3.0 * oil.viscosity * reduced_radius * v / (oil.surface_tension * x0)


@pytest.mark.parametrize("name", LIB.two_body_cases)
@pytest.mark.parametrize("thresholds", [ValidityThresholds(), STRICT])
def test_two_sphere_chain_flags_equal_the_two_body_flags(name, thresholds):
    case = LIB.case(name)
    chain = chain_of(case)
    v = _speeds(chain)
    two = cradle.collide(case, "current", v, validity=thresholds).diagnostics
    res = cradle.collide(chain, "current", v, validity=thresholds)
    got = res.diagnostics
    np.testing.assert_array_equal(res.approach_first[:, 0], v)  # one collision, at v0
    np.testing.assert_array_equal(res.approach_max[:, 0], v)
    np.testing.assert_array_equal(got["outside_validity"][:, 0], two["outside_validity"])
    np.testing.assert_array_equal(got["lane_outside_validity"], two["outside_validity"])
    for key in ("reynolds", "capillary", "gap_ratio"):
        np.testing.assert_allclose(got[key][:, 0], two[key], rtol=1e-15)
    if thresholds is STRICT:  # the sweep crosses both thresholds
        bits = got["outside_validity"][:, 0]
        assert np.any(bits & RE) and not np.all(bits & RE) and np.any(bits & CA) and not np.all(bits & CA)


@pytest.mark.parametrize("name", LIB.three_body_cases)
def test_three_sphere_chain_is_never_stricter_than_the_three_body_bounds_and_equal_where_they_coincide(name):
    case = LIB.case(name)
    chain = chain_of(case)
    v = _speeds(chain)
    three = cradle.collide(case, "current", v, validity=STRICT).diagnostics
    res = cradle.collide(chain, "current", v, validity=STRICT)
    d = res.diagnostics
    lane = d["lane_outside_validity"]
    assert np.all(lane & ~three["outside_validity"] == 0)  # every chain flag is a three-body flag
    assert np.any(lane & RE) and np.any(lane & CA)  # the test can fail
    # contact 1-2: at v0 (by hand); its speeds are v0 (equal spheres: body 2 never moves backwards)
    oil, a12 = case.oil, chain.reduced_radius(0)
    np.testing.assert_array_equal(res.approach_first[:, 0], v)
    np.testing.assert_array_equal(res.approach_max[:, 0], v)
    np.testing.assert_allclose(d["reynolds"][:, 0], _re(oil, v, case.x0_12), rtol=1e-14)
    np.testing.assert_allclose(d["capillary"][:, 0], _ca(oil, a12, v, case.x0_12), rtol=1e-14)
    # contact 2-3: first approached at the common speed where 1-2 agglomerated (the lower bound)
    m1, m2, _ = case.particle_masses
    low = m1 / (m1 + m2) * v
    at_bound = np.isclose(res.approach_first[:, 1], low, rtol=1e-14, atol=0)
    assert at_bound.any()
    np.testing.assert_allclose(
        d["capillary"][at_bound, 1], _ca(oil, chain.reduced_radius(1), low[at_bound], case.x0_23), rtol=1e-13
    )
    not_re = ~np.int8(RE)
    np.testing.assert_array_equal(lane[at_bound] & not_re, three["outside_validity"][at_bound] & not_re)
    # Re: the recorded largest speed lies within the bound (1 + e_d) m1 v0 / (m1 + m2)
    assert np.all(np.nanmax(d["reynolds"], axis=1) <= three["reynolds"] * (1 + 1e-12))
    assert np.all(res.approach_max[:, 1] <= (1.0 + case.material.dry_restitution) * low * (1 + 1e-12))


def test_reynolds_threshold_flags_above_and_not_below():
    """Re of contact 1-2 at 2 and 0.5 times the threshold (speeds from Re = rho v x0 / mu by hand); the
    other checks set out of reach."""
    chain = LIB.case("cradle5_hmu_cs_tk")
    con = chain.contacts[0]
    thresholds = ValidityThresholds(re_max=0.05, ca_min=1e-30, gap_ratio_max=1e30, stokes_resolution=1e-300)
    v_at = thresholds.re_max * con.oil.viscosity / (con.oil.density * con.x0)
    d = cradle.collide(chain, "current", [0.5 * v_at, 2.0 * v_at], validity=thresholds).diagnostics
    np.testing.assert_allclose(d["reynolds"][:, 0], [0.5 * thresholds.re_max, 2.0 * thresholds.re_max], rtol=1e-14)
    assert d["outside_validity"][0].tolist() == [0, 0, 0, 0]
    assert d["outside_validity"][1, 0] == RE and d["lane_outside_validity"].tolist() == [0, RE]


def test_each_contact_is_checked_with_its_own_film_and_speeds():
    chain = LIB.case("cradle5_hmu_cs_tk")
    v = np.geomspace(0.05, 20.0, 25)
    res = cradle.collide(chain, "current", v, validity=STRICT)
    d = res.diagnostics
    for c, con in enumerate(chain.contacts):
        a = chain.reduced_radius(c)
        np.testing.assert_allclose(d["reynolds"][:, c], _re(con.oil, res.approach_max[:, c], con.x0), rtol=1e-14)
        np.testing.assert_allclose(d["capillary"][:, c], _ca(con.oil, a, res.approach_first[:, c], con.x0), rtol=1e-14)
        np.testing.assert_allclose(d["gap_ratio"][:, c], con.x0 / a, rtol=1e-15)
        expect = np.where(d["reynolds"][:, c] > STRICT.re_max, RE, 0) | np.where(
            d["capillary"][:, c] < STRICT.ca_min, CA, 0
        )
        np.testing.assert_array_equal(d["outside_validity"][:, c] & (RE | CA), expect)
    # the bridged 10 um films see a Re 40 times smaller than the striker's 412 um film at like speeds
    assert np.all(d["reynolds"][:, 1:] < d["reynolds"][:, :1] / 20)
    only_first = (d["outside_validity"][:, 0] & RE != 0) & np.all(d["outside_validity"][:, 1:] & RE == 0, axis=1)
    assert only_first.any()


def _dry(n, e_d=1.0, radii=None):
    s = chain_of(LIB.case("tb_hmu_ss")).bodies[0]
    if radii is None:
        return uniform_chain(f"dry{n}", n, s, Contact(("1", "2"), e_d))
    bodies = tuple(Body(str(i + 1), s.material, r) for i, r in enumerate(radii))
    contacts = tuple(Contact((str(i + 1), str(i + 2)), e_d) for i in range(len(radii) - 1))
    return ChainCase("dry_unequal", bodies, contacts)


@pytest.mark.parametrize("solver", ["closed_form", "ode"])
@pytest.mark.parametrize("n", [2, 5, 8])
def test_dry_newtons_cradle_approaches_every_contact_once_at_v0(n, solver):
    v = np.array([0.1, 1.0, 7.0])
    res = cradle.collide(_dry(n), "current", v, solver=solver)
    np.testing.assert_array_equal(res.approach_first, np.repeat(v[:, None], n - 1, axis=1))
    np.testing.assert_array_equal(res.approach_max, res.approach_first)
    # dry contacts have no film: nothing to check, nothing flagged
    assert np.all(res.diagnostics["outside_validity"] == 0) and np.isnan(res.diagnostics["reynolds"]).all()


def test_light_sphere_between_heavy_ones_first_approaches_at_the_elastic_speed():
    """Dry elastic M, m, M: 2-3 is first approached at 2 M v0 / (M + m) (a closed-form collision)."""
    big, small = 0.01, 0.002
    chain = _dry(3, radii=(big, small, big))
    M, m = chain.masses[0], chain.masses[1]
    v = np.array([0.5, 2.0])
    res = cradle.collide(chain, "current", v)
    np.testing.assert_allclose(res.approach_first[:, 0], v, rtol=0)
    np.testing.assert_allclose(res.approach_first[:, 1], 2 * M / (M + m) * v, rtol=1e-14)
    # the light sphere rebounds from body 3 into body 1: 1-2 approaches again, faster than v0 here
    u1 = (M - m) / (M + m) * v
    u2 = 2 * M / (M + m) * v * (m - M) / (m + M)
    assert np.all(res.approach_max[:, 0] >= (u1 - u2) * (1 - 1e-14)) and np.all(u1 - u2 > v)


def _random_wet_chains(seed=7, count=60):
    rng = np.random.default_rng(seed)
    three = chain_of(LIB.case("hmu_cs_tk"))
    mat, oil = three.bodies[0].material, three.contacts[0].oil
    for i in range(count):
        n = int(rng.integers(2, 7))
        wall = bool(rng.random() < 0.3)
        radii = rng.uniform(0.002, 0.02, n)
        bodies = [Body(str(k + 1), mat, float(r)) for k, r in enumerate(radii)]
        if wall:
            bodies[-1] = Body(str(n), mat, math.inf)
        contacts = []
        for k in range(n - 1):
            x0 = float(rng.uniform(2e-5, 5e-4))
            xe = float(x0 * rng.uniform(1.0, 5.0)) if rng.random() < 0.5 else None
            contacts.append(Contact((str(k + 1), str(k + 2)), float(rng.uniform(0.5, 1.0)), oil, x0, xe))
        yield ChainCase(f"random{i}", tuple(bodies), tuple(contacts)), rng.uniform(0.05, 20.0, 8)


def test_recorded_speeds_obey_the_energy_bound_and_the_shortcut_bounds_the_full_cascade():
    """Without the shortcut every recorded speed lies within the energy bound; with it the first
    speeds are the same and the largest is never below the full cascade's."""
    n_lanes = n_shortcut = 0
    for chain, v in _random_wet_chains():
        full = cradle.collide(chain, "current", v, cascade_shortcut=False)
        short = cradle.collide(chain, "current", v)
        bound = np.stack([relative_speed_bound(chain.masses, c, v) for c in range(len(chain.contacts))], axis=1)
        ok = full.valid & short.valid
        n_lanes += int(ok.sum())
        n_shortcut += int((ok & short.shortcut).sum())
        assert np.all(full.approach_max[ok] <= bound[ok] * (1 + 1e-12))
        np.testing.assert_array_equal(short.approach_first[ok], full.approach_first[ok])
        assert np.all(short.approach_max[ok] >= full.approach_max[ok] * (1 - 1e-12))
        assert np.all(short.diagnostics["approach_speed_max"][ok] <= bound[ok] * (1 + 1e-12))
        assert np.all(short.diagnostics["approach_speed_max"][ok] >= full.approach_max[ok] * (1 - 1e-12))
    assert n_lanes > 200 and n_shortcut > 50  # lanes capped without the shortcut are left out


def test_energy_bound_is_attained_by_an_elastic_pair_and_a_wall():
    """Two dry elastic spheres meet once at v0 = the bound; a sphere on a wall likewise."""
    m = np.array([2.0, 5.0])
    np.testing.assert_allclose(relative_speed_bound(m, 0, 3.0), 3.0, rtol=1e-15)
    np.testing.assert_allclose(relative_speed_bound([2.0, math.inf], 0, 3.0), 3.0, rtol=1e-15)
    # equal spheres: v0 sqrt(2 (1 - 1/N))
    np.testing.assert_allclose(relative_speed_bound(np.ones(5), 2, 1.0), math.sqrt(1.6), rtol=1e-15)


def test_a_contact_never_approached_and_a_dry_contact_are_not_flagged():
    pair = LIB.case("chain_hmu_cs_tk").pairs(cradle.get_model("current"))[0]
    liquid = (LIB.case("hmu_cs_tk").oil.density, LIB.case("hmu_cs_tk").oil.surface_tension)
    every = ValidityThresholds(re_max=1e-30, ca_min=1e30, gap_ratio_max=1e-30)  # any approached contact fails
    first = np.array([[1.0, np.nan, 1.0]])
    d = chain_validity([pair, pair, None], [liquid, liquid, None], first, first, every)
    assert d["outside_validity"].tolist() == [[RE | CA | GAP, 0, 0]]
    assert np.isnan(d["reynolds"][0, 1:]).all() and np.isnan(d["gap_ratio"][0, 1:]).all()


def test_simultaneous_chain_takes_bounds_at_least_as_strict_as_the_three_body_ones():
    case = LIB.case("hmu_cs_tk")
    chain = chain_of(case)
    v = _speeds(chain, np.geomspace(1.0, 300.0, 6))
    three = cradle.collide(case, "simultaneous", v, validity=STRICT).diagnostics
    res = cradle.collide(chain, "simultaneous", v, validity=STRICT)
    d = res.diagnostics
    assert d["approach_speeds"] == "bounds" and res.approach_first is None
    assert np.all(three["outside_validity"] & ~d["lane_outside_validity"] == 0)
    m1, m2, _ = case.particle_masses
    np.testing.assert_allclose(d["approach_speed_first"], np.c_[v, m1 / (m1 + m2) * v], rtol=1e-15)
    np.testing.assert_allclose(np.nanmin(d["capillary"], axis=1), three["capillary"], rtol=1e-14)
    assert np.all(np.nanmax(d["reynolds"], axis=1) >= three["reynolds"] * (1 - 1e-14))


def test_collide_logs_and_the_cli_shows_the_contacts_outside_validity(caplog, capsys):
    chain = LIB.case("cradle5_hmu_cs_tk")
    with caplog.at_level(logging.INFO, logger="cradle.validity"):
        res = cradle.collide(chain, "current", [0.1, 10.0])
    assert res.diagnostics["lane_outside_validity"].tolist() == [0, RE]  # Re 0.33 of the 412 um film at 10 m/s
    assert any("1 of 2 lanes outside the models' validity (reynolds)" in r.getMessage() for r in caplog.records)
    assert main(["collide", "--case", "cradle5_hmu_cs_tk", "--velocity", "0.1", "10", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["outside_validity"] for r in rows] == [["", "", "", ""], ["reynolds", "", "", ""]]
    assert rows[1]["reynolds"][0] == pytest.approx(res.diagnostics["reynolds"][1, 0], rel=1e-15)
    assert main(["collide", "--case", "cradle5_hmu_cs_tk", "--velocity", "10"]) == 0
    assert "OUTSIDE VALIDITY (1-2: reynolds)" in capsys.readouterr().out

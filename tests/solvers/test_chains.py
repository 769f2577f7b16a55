"""Chains of N bodies: data, the series model on chains, outcomes, limits and an independent oracle."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import independent_chain as ic
import numpy as np
import pytest

import cradle
from cradle.analysis.chains import chain_critical_stokes, chain_sequence
from cradle.analysis.transitions import critical_stokes
from cradle.cli import main
from cradle.errors import CradleInputError
from cradle.io.library import build_library
from cradle.physics.chain import Body, ChainCase, Contact, bridge_excess_thickness, chain_of, uniform_chain
from cradle.physics.lubrication import excess_thickness
from cradle.solvers.chain_series import chain_series

LIB = cradle.load_library()
TABLE2 = LIB.three_body_cases
ST = np.geomspace(0.5, 300.0, 240)


def _velocities(case, st=ST):
    return st * case.stokes_velocity(0)


def _hmu_chain(n: int) -> ChainCase:
    """n chrome-steel spheres with hmu_cs_tk's films: 1-2 the striker's film, the others bridged."""
    three = chain_of(LIB.case("hmu_cs_tk"))
    return uniform_chain(f"hmu_{n}", n, three.bodies[0], three.contacts[0], three.contacts[1])


# ----------------------------------------------------------------------------- today's cases as chains


@pytest.mark.parametrize("name", TABLE2)
@pytest.mark.parametrize("model", ["current", "no-bridge"])
def test_three_body_case_as_chain_reproduces_the_series_model(name, model):
    case = LIB.case(name)
    chain = chain_of(case)
    v = _velocities(chain)
    a = cradle.collide(case, model, v)
    b = cradle.collide(chain, model, v)
    assert np.array_equal(a.outcome, b.three_body_outcome)
    np.testing.assert_allclose(b.e_w[:, 0], a.e_w12, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.e_w[:, 1], a.e_w23, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.final_velocities, a.final_velocities, rtol=0, atol=1e-12 * v.max())
    np.testing.assert_allclose(b.stokes[:, 0], a.stokes, rtol=1e-14)
    assert b.valid.all() and not b.capped.any()
    assert set(b.outcome_names) <= {"FA", "NC", "RNC", "FS"}
    # the chain's shortcut may end a cascade sooner, never later
    assert np.all(b.n_collisions <= a.n_collisions)


def test_data_file_chain_equals_the_table2_case():
    a = cradle.collide(LIB.case("hmu_cs_tk"), "current", _velocities(chain_of(LIB.case("hmu_cs_tk"))))
    b = cradle.collide(LIB.case("chain_hmu_cs_tk"), "current", a.velocity)
    assert np.array_equal(a.outcome, b.three_body_outcome)
    np.testing.assert_array_equal(np.c_[a.e_w12, a.e_w23], b.e_w)


def test_chain_critical_stokes_is_the_three_body_one():
    ref = critical_stokes(LIB.case("hmu_cs_tk"))
    got = chain_critical_stokes(LIB.case("chain_hmu_cs_tk"))
    assert got["st_c"] == [ref["st_c12"], ref["st_c23"]]
    assert chain_sequence(LIB.case("chain_hmu_cs_tk"))["sequence"] == ["123", "1|23", "1|2|3"]  # FA, RNC, FS


@pytest.mark.parametrize("name", LIB.two_body_cases)
def test_two_body_case_as_chain_reproduces_the_two_body_model(name):
    case = LIB.case(name)
    chain = chain_of(case)
    v = _velocities(chain)
    a = cradle.collide(case, "current", v)
    b = cradle.collide(chain, "current", v)
    np.testing.assert_array_equal(b.agglomerated[:, 0], a.agglomerated)
    np.testing.assert_allclose(b.e_w[:, 0], a.e_w, rtol=0, atol=1e-13)
    assert a.agglomerated.any() and not a.agglomerated.all()  # the sweep crosses St_c


# ----------------------------------------------------------------------------- limits and invariants


def _wall_case(scale: float | None) -> ChainCase:
    """The two-body sphere of tb_hmu_ss against a wall (scale None) or a sphere ``scale`` times larger
    (mass scale^3 times, same material)."""
    two = chain_of(LIB.case("tb_hmu_ss"))
    s = two.bodies[0]
    other = Body("2", s.material, math.inf if scale is None else scale * s.radius)
    return ChainCase(f"wall_{scale}", (s, other), two.contacts)


def test_wall_is_the_limit_of_a_large_heavy_sphere():
    wall = _wall_case(None)
    v = np.geomspace(0.2, 20.0, 60)
    w = cradle.collide(wall, "current", v)
    assert w.agglomerated.any() and not w.agglomerated.all()
    errors = []
    for scale in (1e2, 1e3, 1e4):
        big = _wall_case(scale)
        assert big.bodies[1].mass == pytest.approx(1e12 * big.bodies[0].mass, rel=1e-12) or scale != 1e4
        b = cradle.collide(big, "current", v)
        errors.append(np.abs(b.e_w - w.e_w).max())
        np.testing.assert_allclose(b.stokes, w.stokes, rtol=3.0 / scale)  # a~ = a (1 + 1/scale)^-1
    assert errors[-1] < 1e-3
    assert errors[0] > errors[1] > errors[2]  # converges as the sphere grows
    # the wall stays at rest, the sphere leaves backwards with e_w v0
    assert np.all(w.final_velocities[:, 1] == 0.0)
    np.testing.assert_allclose(-w.final_velocities[:, 0] / v, w.e_w[:, 0], rtol=1e-14)


def test_wall_st_is_half_the_two_sphere_st_of_the_same_sphere():
    """m~ = m, a~ = a against a wall; m/2, a/2 against a like sphere: St halves."""
    wall = LIB.case("wall_tb_hmu_ss")
    two = chain_of(LIB.case("tb_hmu_ss"))
    assert wall.stokes_velocity(0) == pytest.approx(2.0 * two.stokes_velocity(0), rel=1e-14)
    assert wall.reduced_mass(0) == wall.bodies[0].mass and wall.reduced_radius(0) == wall.bodies[0].radius


@pytest.mark.parametrize("n", range(2, 9))
def test_momentum_energy_and_e_w_bounds_on_chains(n):
    chain = _hmu_chain(n)
    v = _velocities(chain, np.geomspace(0.5, 1e4, 150))
    r = chain_series(chain, "current", v)
    m = np.asarray(chain.masses)
    np.testing.assert_allclose(r.final_velocities @ m, m[0] * v, rtol=1e-12)
    energy = 0.5 * (r.final_velocities**2 * m).sum(axis=1)
    assert np.all(energy <= 0.5 * m[0] * v**2 * (1 + 1e-12))
    e_d = chain.contacts[0].dry_restitution
    assert np.all(r.e_w >= 0.0) and np.all(r.e_w <= e_d + 1e-12)
    assert r.valid.all() and not r.capped.any()
    assert len(set(r.partitions)) >= 2  # the sweep sees more than one outcome


@pytest.mark.parametrize("n", range(2, 9))
def test_dry_chain_is_newtons_cradle(n):
    s = chain_of(LIB.case("hmu_cs_tk")).bodies[0]
    dry = Contact(("1", "2"), 1.0)
    chain = uniform_chain(f"dry{n}", n, s, dry)
    r = chain_series(chain, "current", [0.3, 1.0, 7.0])
    expected = np.zeros((3, n))
    expected[:, -1] = [0.3, 1.0, 7.0]
    np.testing.assert_array_equal(r.final_velocities, expected)
    assert r.partitions == ["|".join("123456789"[:n])] * 3
    np.testing.assert_array_equal(r.n_collisions, n - 1)


def test_vanishing_viscosity_tends_to_newtons_cradle():
    """The wetted chain with e_d = 1 as mu -> 0 (St -> infinity): the last ball leaves with v0."""
    base = _hmu_chain(5)
    errs = []
    for mu_scale in (1e-4, 1e-6, 1e-8):
        cons = tuple(
            replace(c, dry_restitution=1.0, oil=replace(c.oil, viscosity=c.oil.viscosity * mu_scale))
            for c in base.contacts
        )
        r = chain_series(replace(base, contacts=cons), "current", [1.0])
        errs.append(abs(r.final_velocities[0, -1] - 1.0) + np.abs(r.final_velocities[0, :-1]).max())
    assert errs[0] > errs[1] > errs[2] and errs[2] < 1e-3


def _unequal(swap: bool) -> ChainCase:
    cs = LIB.materials["chrome_steel_52100"]
    ss = LIB.materials["stainless_steel_316"]
    a, b = Body("1", cs, 6.35e-3), Body("2", ss, 12.7e-3)
    if swap:
        a, b = Body("1", ss, 12.7e-3), Body("2", cs, 6.35e-3)
    con = Contact(("1", "2"), 0.93, LIB.oils["silicone_12000cP"], 300e-6)
    return ChainCase("unequal", (a, b), (con,))


def test_swapping_an_unequal_pair_leaves_st_and_e_w_unchanged():
    v = np.geomspace(0.1, 30.0, 200)
    a = chain_series(_unequal(False), "current", v)
    b = chain_series(_unequal(True), "current", v)
    np.testing.assert_array_equal(a.stokes, b.stokes)
    np.testing.assert_allclose(a.e_w, b.e_w, rtol=0, atol=1e-14)  # only the momentum bookkeeping's rounding
    assert np.array_equal(a.agglomerated, b.agglomerated)
    assert a.agglomerated.any() and not a.agglomerated.all()


def test_unequal_pair_uses_its_own_reduced_quantities_and_theta():
    c = _unequal(False)
    m1, m2 = c.bodies[0].mass, c.bodies[1].mass
    assert c.reduced_mass(0) == pytest.approx(m1 * m2 / (m1 + m2), rel=1e-15)
    assert c.reduced_radius(0) == pytest.approx(6.35e-3 * 12.7e-3 / (19.05e-3), rel=1e-15)
    cs, ss = LIB.materials["chrome_steel_52100"], LIB.materials["stainless_steel_316"]
    theta = (1 - cs.poisson_ratio**2) / (math.pi * cs.youngs_modulus) + (1 - ss.poisson_ratio**2) / (
        math.pi * ss.youngs_modulus
    )
    assert c.pair(0, cradle.get_model("current")).theta == pytest.approx(theta, rel=1e-15)
    K = 6 * math.pi * 12.0 * c.reduced_radius(0) ** 2 / c.reduced_mass(0)
    assert c.stokes_velocity(0) == pytest.approx(K, rel=1e-14)


def test_bridge_reading_reduces_to_eq8_for_equal_spheres_and_takes_2a_against_a_wall():
    a, h, x0 = 12.7e-3, 6e-3, 10e-6
    assert bridge_excess_thickness(h, a, a, x0) == pytest.approx(float(excess_thickness(h, a, x0)), rel=1e-15)
    assert bridge_excess_thickness(h, a, math.inf, x0) == pytest.approx(float(excess_thickness(h, 2 * a, x0)))
    with pytest.raises(CradleInputError, match="diameter"):
        bridge_excess_thickness(3 * a, a, 2 * a, x0)


def test_shortcut_is_exact_against_the_full_cascade():
    chain = _hmu_chain(5)
    v = _velocities(chain, np.geomspace(0.5, 1e3, 30))
    a = chain_series(chain, "current", v)
    b = chain_series(chain, "current", v, cascade_shortcut=False, max_collisions=200_000)
    assert a.shortcut.any()
    assert a.partitions == b.partitions
    np.testing.assert_allclose(a.e_w, b.e_w, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.final_velocities, b.final_velocities, rtol=0, atol=1e-9 * v.max())


def test_ode_solver_on_a_chain_agrees_with_the_closed_form():
    chain = LIB.case("striker_half_hmu_cs_tk")
    v = np.array([3.0, 9.0])  # 1|23 and 1|2|3
    a = chain_series(chain, "current", v)
    b = chain_series(chain, "current", v, solver="ode", options=cradle.ODEOptions("Radau", 1e-9))
    assert a.partitions == b.partitions
    np.testing.assert_allclose(b.e_w, a.e_w, atol=1e-6)


# ----------------------------------------------------------------------------- independent oracle


def test_independent_n4_chain_agrees_over_a_st_sweep():
    p, films = ic.chain_of_case("hmu_cs_tk", 4)
    chain = _hmu_chain(4)
    st = np.geomspace(1.0, 100.0, 24)
    v = st * chain.stokes_velocity(0)
    assert chain.stokes_velocity(0) == pytest.approx(p.K, rel=1e-12)
    r = chain_series(chain, "current", v)
    ref = [ic.chain_series(p, films, float(x)) for x in v]
    assert r.partitions == [o.partition for o in ref]
    np.testing.assert_allclose(r.e_w, [o.e_w for o in ref], rtol=0, atol=1e-8)
    assert len(set(r.partitions)) >= 2


# ----------------------------------------------------------------------------- input errors


def _raw_chain(**over):
    d = {
        "bodies": [{"material": "chrome_steel_52100"}, {"material": "chrome_steel_52100"}],
        "contacts": [{"between": ["1", "2"], "oil": "silicone_12000cP", "x0_um": 300}],
    }
    d.update(over)
    return d


def _build(chain):
    import yaml

    from cradle.io.library import DEFAULT_DATA_DIR

    mats = yaml.safe_load((DEFAULT_DATA_DIR / "materials.yaml").read_text(encoding="utf-8"))
    oils = yaml.safe_load((DEFAULT_DATA_DIR / "oils.yaml").read_text(encoding="utf-8"))
    return build_library(mats, oils, {"chains": {"c": chain}}).case("c")


@pytest.mark.parametrize(
    "chain, match",
    [
        (_raw_chain(contacts=[{"between": ["1", "3"], "oil": "silicone_12000cP", "x0_um": 300}]), "missing body '3'"),
        (
            _raw_chain(bodies=[{"material": "chrome_steel_52100", "wall": True}, {"material": "chrome_steel_52100"}]),
            "wall may only be the last",
        ),
        (
            _raw_chain(bodies=[{"material": "chrome_steel_52100"}, {"material": "stainless_steel_316"}]),
            "dry_restitution: is required",
        ),
        (_raw_chain(contacts=[]), "need 1 contacts"),
        (_raw_chain(bodies=[{"material": "chrome_steel_52100"}], contacts=[]), "at least 2 bodies"),
        (_raw_chain(contacts=[{"between": ["1", "2"], "dry": True, "x0_um": 3}]), "dry contact has no liquid"),
        (_raw_chain(contacts=[{"between": ["1", "2"], "oil": "silicone_12000cP", "x0_um": 0.5}]), "roughness"),
        (
            _raw_chain(contacts=[{"between": ["1", "2"], "oil": "silicone_12000cP", "x0_um": 30, "x_excess_um": 20}]),
            "x_excess_um",
        ),
        (
            _raw_chain(
                bodies=[
                    {"material": "chrome_steel_52100"},
                    {"material": "chrome_steel_52100", "wall": True, "radius_mm": 3},
                ]
            ),
            "wall has no radius",
        ),
        (_raw_chain(spin=1), "unknown key"),
        (_raw_chain(bodies=[{"material": "unobtainium"}, {"material": "chrome_steel_52100"}]), "unknown material"),
    ],
)
def test_bad_chain_input_is_refused_naming_the_key(chain, match):
    with pytest.raises(CradleInputError, match=match) as info:
        _build(chain)
    assert info.value.key.startswith("cases.chains.c")


def test_unequal_materials_with_e_d_given_and_a_wall_are_accepted():
    c = _build(
        _raw_chain(
            bodies=[
                {"material": "chrome_steel_52100", "radius_mm": 5},
                {"material": "stainless_steel_316", "wall": True},
            ],
            contacts=[
                {
                    "between": ["1", "2"],
                    "oil": "silicone_12000cP",
                    "x0_um": 300,
                    "dry_restitution": 0.95,
                    "bridge_height_um": 4000,
                }
            ],
        )
    )
    assert c.has_wall and c.contacts[0].dry_restitution == 0.95
    assert c.contacts[0].x_excess == pytest.approx(bridge_excess_thickness(4e-3, 5e-3, math.inf, 300e-6))
    assert c.body_labels == ("1", "W")


def test_two_body_only_solvers_are_refused_on_longer_chains():
    with pytest.raises(CradleInputError, match=r"runs on chains of at most 1 contact\(s\), not 2"):
        cradle.collide(LIB.case("chain_hmu_cs_tk"), "kd2006", [1.0])


@pytest.mark.parametrize("model", ["kd2006", "ehd-pv"])
def test_formal_ehd_on_a_two_sphere_chain_is_the_two_body_model(model):
    v = [2.0]
    a = cradle.collide(LIB.case("tb_hmu_ss"), model, v)
    b = cradle.collide(chain_of(LIB.case("tb_hmu_ss")), model, v)
    assert b.e_w[0, 0] == pytest.approx(a.e_w[0], rel=1e-14) and b.agglomerated[0, 0] == a.agglomerated[0]


def test_formal_ehd_wall_is_the_limit_of_a_large_heavy_sphere():
    v = [2.0]
    wall = cradle.collide(_wall_case(None), "kd2006", v)
    big = cradle.collide(_wall_case(1e4), "kd2006", v)
    pair = cradle.collide(chain_of(LIB.case("tb_hmu_ss")), "kd2006", v)
    assert wall.valid.all() and 0 < wall.e_w[0, 0] < 1
    assert abs(big.e_w[0, 0] - wall.e_w[0, 0]) < 1e-3
    assert abs(pair.e_w[0, 0] - wall.e_w[0, 0]) > 1e-2  # the wall is not the two-sphere collision
    assert wall.stokes[0, 0] == pytest.approx(0.5 * pair.stokes[0, 0], rel=1e-14)


# ----------------------------------------------------------------------------- CLI


def test_cli_collide_json_on_a_chain(capsys):
    assert main(["collide", "--case", "cradle5_hmu_cs_tk", "--velocity", "1", "3", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["partition"] for r in rows] == ["12345", "1|234|5"]
    assert rows[1]["contact"] == ["1-2", "2-3", "3-4", "4-5"] and len(rows[1]["e_w"]) == 4
    assert rows[1]["e_w"][0] > 0 and rows[1]["e_w"][1] == 0.0 and rows[1]["valid"]


def test_cli_lists_and_criticals_chain_cases(capsys):
    assert main(["cases"]) == 0
    out = capsys.readouterr().out
    assert "cradle5_hmu_cs_tk" in out and "wall_tb_hmu_ss" in out
    assert main(["critical", "--case", "chain_hmu_cs_tk"]) == 0
    out = capsys.readouterr().out
    ref = critical_stokes(LIB.case("hmu_cs_tk"))
    assert f"St_c,1-2 = {ref['st_c12']:.10g}" in out and f"St_c,2-3 = {ref['st_c23']:.10g}" in out


# ----------------------------------------------------------------------------- random chains (properties)

from hypothesis import given  # noqa: E402
from hypothesis import strategies as hs  # noqa: E402


@hs.composite
def random_chains(draw):
    """Chains of 2 ... 8 bodies of the two steels, radii 2-20 mm, films 20-500 um (some bridged,
    some dry), e_d 0.3-1, a wall at the end or not."""
    mats = [LIB.materials["chrome_steel_52100"], LIB.materials["stainless_steel_316"]]
    oil = LIB.oils["silicone_12000cP"]
    n = draw(hs.integers(2, 8))
    wall = draw(hs.booleans())
    bodies = [Body(str(i + 1), draw(hs.sampled_from(mats)), draw(hs.floats(2e-3, 20e-3))) for i in range(n)]
    if wall:
        bodies[-1] = Body(str(n), draw(hs.sampled_from(mats)), math.inf)
    contacts = []
    for i in range(n - 1):
        e_d = draw(hs.floats(0.3, 1.0))
        if draw(hs.integers(0, 5)) == 0:
            contacts.append(Contact((str(i + 1), str(i + 2)), e_d))
            continue
        x0 = draw(hs.floats(20e-6, 500e-6))
        x_ex = x0 * draw(hs.floats(1.0, 100.0)) if draw(hs.booleans()) else None
        contacts.append(Contact((str(i + 1), str(i + 2)), e_d, oil, x0, x_ex))
    return ChainCase("random", tuple(bodies), tuple(contacts))


@given(random_chains(), hs.floats(0.05, 20.0))
def test_random_chains_conserve_momentum_dissipate_energy_and_end_with_no_pair_approaching(chain, v0):
    r = chain_series(chain, "current", [v0, 3 * v0])
    m = np.asarray(chain.masses)
    assert np.all(r.energy_ratio <= 1 + 1e-12)
    if r.capped.any():
        # a lane that reaches the collision cap is flagged, never valid (dry contacts collapse
        # inelastically without end; a light sphere between heavy ones or pressed into a wall
        # settles only slowly, wet or dry)
        assert not r.valid[r.capped].any()
        return
    assert r.valid.all()
    if not chain.has_wall:
        np.testing.assert_allclose(r.final_velocities @ m, m[0] * r.velocity, rtol=1e-12)
    else:
        assert np.all(r.final_velocities[:, -1] == 0.0)
    rel = r.final_velocities[:, 1:] - r.final_velocities[:, :-1]
    assert np.all(rel >= -1e-12 * v0)  # no pair approaches at the end
    assert np.all(r.e_w[r.agglomerated] == 0.0) and np.all(r.e_w >= -1e-12)
    assert np.all(np.abs(rel[r.agglomerated]) <= 1e-9 * v0)  # an agglomerated pair moves as one
    for p, a in zip(r.partitions, r.agglomerated):
        assert p.count("|") == int((~a).sum())


@given(random_chains(), hs.floats(0.05, 20.0))
def test_random_chains_shortcut_and_skip_are_exact(chain, v0):
    a = chain_series(chain, "current", [v0])
    # 5000 solved collisions, and 20 times as many agglomerations decided without a solve
    b = chain_series(chain, "current", [v0], cascade_shortcut=False, max_collisions=5000)
    if b.capped[0]:  # an inelastic collapse of dry contacts: the cap, flagged, not compared
        return
    assert a.partitions == b.partitions
    np.testing.assert_allclose(a.e_w, b.e_w, rtol=0, atol=1e-9)

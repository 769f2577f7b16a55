"""The simultaneous model on chains of N bodies (N - 1 films at once), against the three-body and
two-body models, the closed form, the wall limit and the conservation laws."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

import cradle
from cradle.errors import CradleInputError
from cradle.physics.chain import Body, ChainCase, Contact, chain_of, uniform_chain
from cradle.solvers.chain_series import chain_series
from cradle.solvers.simultaneous.model import SimultaneousOptions

LIB = cradle.load_library()
TABLE2 = LIB.three_body_cases
ST = np.geomspace(0.5, 300.0, 14)
TIGHT = SimultaneousOptions(rtol=1e-10, agglomeration_threshold=1e-9)


def _hmu_chain(n: int) -> ChainCase:
    three = chain_of(LIB.case("hmu_cs_tk"))
    return uniform_chain(f"hmu_{n}", n, three.bodies[0], three.contacts[0], three.contacts[1])


@pytest.mark.parametrize("name", TABLE2)
def test_three_body_case_as_chain_reproduces_the_simultaneous_model(name):
    case = LIB.case(name)
    chain = chain_of(case)
    v = ST * chain.stokes_velocity(0)
    a = cradle.collide(case, "simultaneous", v)
    b = cradle.collide(chain, "simultaneous", v)
    assert np.array_equal(a.outcome, b.three_body_outcome)
    np.testing.assert_allclose(b.e_w[:, 0], a.e_w12, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.e_w[:, 1], a.e_w23, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.final_velocities, a.final_velocities, rtol=0, atol=1e-12 * v.max())
    np.testing.assert_array_equal(b.n_collisions, a.n_collisions)
    np.testing.assert_array_equal(b.first_criterion, np.c_[a.first_criterion_12, a.first_criterion_23])
    assert b.valid.all() and b.solver == "simultaneous"
    assert len(set(b.outcome_names)) >= 2  # the sweep crosses a transition


@pytest.mark.parametrize("name", ["tb_hmu_ss", "wall_tb_hmu_ss"])
def test_one_film_chain_is_the_two_body_model(name):
    """Two spheres, or a sphere on a wall: the two-body closed form to the integrator's accuracy."""
    case = LIB.case(name)
    chain = case if isinstance(case, ChainCase) else chain_of(case)
    v = np.geomspace(0.3, 30.0, 16) * chain.stokes_velocity(0)
    cf = cradle.collide(chain, "current", v)
    sim = cradle.collide(chain, "simultaneous", v, options=TIGHT)
    np.testing.assert_array_equal(sim.agglomerated, cf.agglomerated)
    np.testing.assert_array_equal(sim.first_criterion, cf.first_criterion)
    assert np.abs(sim.e_w - cf.e_w).max() < 1e-8
    assert cf.agglomerated.any() and not cf.agglomerated.all()
    if not chain.has_wall:  # the two-body case through its own door: the same runs
        two = cradle.collide(case, "simultaneous", v, options=TIGHT)
        np.testing.assert_allclose(sim.e_w[:, 0], two.e_w, rtol=0, atol=1e-12)
    else:  # the wall stays put, the sphere leaves backwards with e_w v0
        assert np.all(sim.final_velocities[:, 1] == 0.0)
        sep = ~sim.agglomerated[:, 0]  # (an agglomerated sphere creeps at below the decay threshold)
        np.testing.assert_allclose(-sim.final_velocities[sep, 0] / v[sep], sim.e_w[sep, 0], rtol=0, atol=1e-12)
        assert np.abs(sim.final_velocities[~sep, 0]).max() <= TIGHT.agglomeration_threshold * v.max()


def _wall_case(scale: float | None) -> ChainCase:
    two = chain_of(LIB.case("tb_hmu_ss"))
    s = two.bodies[0]
    other = Body("2", s.material, math.inf if scale is None else scale * s.radius)
    return ChainCase(f"wall_{scale}", (s, other), two.contacts)


def test_wall_is_the_limit_of_a_large_heavy_sphere():
    """a2 = 1e4 a1 (m2 = 1e12 m1): converges to the wall as the sphere grows."""
    v = np.geomspace(0.3, 20.0, 12)
    w = cradle.collide(_wall_case(None), "simultaneous", v, options=TIGHT)
    errors = []
    for scale in (1e2, 1e3, 1e4):
        big = _wall_case(scale)
        b = cradle.collide(big, "simultaneous", v, options=TIGHT)
        errors.append(np.abs(b.e_w - w.e_w).max())
    assert big.bodies[1].mass == pytest.approx(1e12 * big.bodies[0].mass, rel=1e-12)
    assert w.agglomerated.any() and not w.agglomerated.all()
    assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-3


@pytest.mark.parametrize("n", range(2, 9))
def test_momentum_energy_and_e_w_bounds_on_chains(n):
    chain = _hmu_chain(n)
    v = np.geomspace(0.5, 3e3, 10) * chain.stokes_velocity(0)
    r = cradle.collide(chain, "simultaneous", v)
    m = np.asarray(chain.masses)
    np.testing.assert_allclose(r.final_velocities @ m, m[0] * v, rtol=1e-12)
    assert np.all(r.energy_ratio <= 1.0 + 1e-12)
    e_d = chain.contacts[0].dry_restitution
    assert np.all(r.e_w >= 0.0) and np.all(r.e_w <= e_d + 1e-12)
    assert r.valid.all() and not r.capped.any() and np.all(r.solver_status == 0)
    assert len(set(r.partitions)) >= 2
    # no pair approaches at the end but inside a decayed (agglomerated) film
    rel = r.final_velocities[:, :-1] - r.final_velocities[:, 1:]
    assert np.all((rel <= 1e-5 * v[:, None]) | r.agglomerated)


def test_sphere_pressed_into_a_wall_by_a_chain():
    """Three spheres on a wall: the wall's reaction breaks momentum, never energy or e_w <= e_d."""
    three = chain_of(LIB.case("hmu_cs_tk"))
    s = three.bodies[0]
    bodies = (*(replace(s, name=str(i + 1)) for i in range(3)), Body("W", s.material, math.inf))
    con = three.contacts[1]
    contacts = tuple(replace(con, between=(bodies[i].name, bodies[i + 1].name)) for i in range(3))
    chain = ChainCase("three_on_wall", bodies, contacts)
    v = np.geomspace(0.5, 3e3, 8) * chain.stokes_velocity(0)
    r = cradle.collide(chain, "simultaneous", v)
    assert np.all(r.final_velocities[:, -1] == 0.0)
    assert np.all(r.energy_ratio <= 1.0 + 1e-12) and r.valid.all()
    assert np.all(r.e_w >= 0.0) and np.all(r.e_w <= con.dry_restitution + 1e-12)
    m = np.asarray(chain.masses[:-1])
    assert np.abs(r.final_velocities[:, :-1] @ m - m[0] * v).max() > 0.1 * m[0] * v.min()  # the wall pushed


@pytest.mark.parametrize("n", [2, 5, 8])
def test_vanishing_viscosity_tends_to_newtons_cradle(n):
    """e_d = 1 and mu -> 0: the last ball leaves with v0, the others at rest."""
    base = _hmu_chain(n)
    errs = []
    for mu_scale in (1e-3, 1e-5, 1e-7):
        cons = tuple(
            replace(c, dry_restitution=1.0, oil=replace(c.oil, viscosity=c.oil.viscosity * mu_scale))
            for c in base.contacts
        )
        r = chain_series(replace(base, contacts=cons), "simultaneous", [1.0])
        assert r.valid.all() and not r.agglomerated[0, -1]
        errs.append(abs(r.final_velocities[0, -1] - 1.0) + np.abs(r.final_velocities[0, :-1]).max())
    assert errs[0] > errs[1] > errs[2] and errs[2] < 1e-3


def test_dry_contacts_are_refused_by_the_simultaneous_model():
    s = chain_of(LIB.case("hmu_cs_tk")).bodies[0]
    with pytest.raises(CradleInputError, match="needs a film at every contact, and contact 1-2 is dry"):
        cradle.collide(uniform_chain("dry3", 3, s, Contact(("1", "2"), 1.0)), "simultaneous", [1.0])


def test_cli_collide_and_critical_on_a_chain_with_the_simultaneous_model(capsys):
    import json

    from cradle.cli import main

    assert main(["collide", "--case", "cradle5_hmu_cs_tk", "--model", "simultaneous", "--velocity", "1", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    api = cradle.collide(LIB.case("cradle5_hmu_cs_tk"), "simultaneous", [1.0])
    assert rows[0]["solver"] == "simultaneous" and rows[0]["partition"] == api.partitions[0]
    np.testing.assert_allclose(rows[0]["e_w"], api.e_w[0], rtol=0, atol=1e-15)
    assert main(["critical", "--case", "chain_hmu_cs_tk", "--model", "simultaneous"]) == 0
    out = capsys.readouterr().out
    assert "St_c,1-2 = " in out and "St_c,2-3 = " in out


def test_a_run_stopped_at_the_event_cap_is_flagged_and_not_valid():
    r = cradle.collide(LIB.case("cradle5_hmu_cs_tk"), "simultaneous", [3.0], options=SimultaneousOptions(max_events=2))
    assert r.capped[0] and not r.valid[0] and r.solver_status[0] != 0
    assert len(r.messages) == 1 and "event cap max_events=2" in r.messages[0]

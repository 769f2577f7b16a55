"""Two-body formal EHD (kd2006, ehd-pv) on chains of one contact: unequal spheres enter only
through the contact's m~ and a~, and a sphere on a wall is the limit of a large heavy sphere."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

import cradle
from cradle.physics.chain import Body, ChainCase, chain_of
from cradle.physics.parameters import TwoBodyCase

LIB = cradle.load_library()


def _unequal_and_equivalent() -> tuple[ChainCase, TwoBodyCase]:
    """Spheres of one material, radii a and 2a, against the equal pair of radius 2 a~ whose density
    gives the same m~ (so the same a~, m~, theta, x_b and film)."""
    two = chain_of(LIB.case("tb_hmu_ss"))
    s = two.bodies[0]
    a1, a2 = s.radius, 2.0 * s.radius
    chain = ChainCase("unequal", (Body("1", s.material, a1), Body("2", s.material, a2)), two.contacts)
    a_eq = 2.0 * chain.reduced_radius(0)
    rho = 2.0 * chain.reduced_mass(0) / (4.0 / 3.0 * math.pi * a_eq**3)
    mat = replace(s.material, radius=a_eq, density=rho)
    case = LIB.case("tb_hmu_ss")
    return chain, TwoBodyCase("equivalent", mat, case.oil, case.x0)


@pytest.mark.parametrize("model", ["kd2006", "ehd-pv"])
def test_unequal_spheres_are_the_equal_pair_of_the_same_reduced_mass_and_radius(model):
    chain, equal = _unequal_and_equivalent()
    v = [2.0]
    a = cradle.collide(chain, model, v)
    b = cradle.collide(equal, model, v)
    assert a.stokes[0, 0] == pytest.approx(b.stokes[0], rel=1e-12)
    assert a.valid.all() and 0.0 < a.e_w[0, 0] < 1.0
    assert a.e_w[0, 0] == pytest.approx(b.e_w[0], rel=1e-9, abs=1e-12)


def test_ehd_pv_wall_is_the_limit_of_a_large_heavy_sphere():
    two = chain_of(LIB.case("tb_hmu_ss"))
    s = two.bodies[0]
    v = [2.0]
    wall = cradle.collide(ChainCase("w", (s, Body("2", s.material, math.inf)), two.contacts), "ehd-pv", v)
    big = ChainCase("big", (s, Body("2", s.material, 1e4 * s.radius)), two.contacts)
    assert big.bodies[1].mass == pytest.approx(1e12 * s.mass, rel=1e-12)
    b = cradle.collide(big, "ehd-pv", v)
    assert wall.valid.all() and 0.0 < wall.e_w[0, 0] < 1.0
    assert abs(b.e_w[0, 0] - wall.e_w[0, 0]) < 1e-3

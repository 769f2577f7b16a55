"""The compiled lane summaries of the chain series (e_w, St, energy ratio, validity) and its cap
messages: each invariant check still flags the lane that breaks it, the values equal an
independent NumPy evaluation, and the parallel blocks agree with the serial loop."""

from __future__ import annotations

import numpy as np
import pytest

import cradle
from cradle.physics.chain import chain_of, uniform_chain
from cradle.solvers.chain_series import BALANCE_RTOL, chain_series
from cradle.solvers.closed_form.chain_kernel import lane_summaries
from cradle.solvers.closed_form.kernel import PARALLEL_MIN_LANES

V0 = 2.0  # m/s
MASSES = np.array([1.0, 1.0, 1.0])  # kg
K = np.array([0.5, 0.25])  # m/s, the contacts' Stokes velocities


def _one(vel, agg=(False, False), masses=MASSES, wall=False, blocked=False):
    e_w, st, ratio, valid = lane_summaries(
        np.array([vel], float) * V0, np.array([agg]), np.array([V0]), masses, K, wall, np.array([blocked]), BALANCE_RTOL
    )
    return e_w[0], st[0], ratio[0], valid[0]


def test_newtons_cradle_lane_is_valid_with_its_e_w_and_stokes():
    e_w, st, ratio, valid = _one([0.0, 0.0, 1.0])
    np.testing.assert_array_equal(e_w, [0.0, 1.0])
    np.testing.assert_array_equal(st, [V0 / 0.5, V0 / 0.25])
    assert ratio == 1.0 and valid


def test_an_agglomerated_contact_has_e_w_zero():
    third = 1.0 / 3.0
    e_w, _, ratio, valid = _one([third, third, third], agg=(True, True))
    np.testing.assert_array_equal(e_w, [0.0, 0.0])
    assert ratio == pytest.approx(third, rel=1e-15) and valid


@pytest.mark.parametrize(
    "vel, why",
    [
        ([-0.5, 0.5, 1.0], "energy risen (momentum conserved)"),
        ([0.0, 0.0, 0.5], "momentum lost (energy fell)"),
        ([0.0, np.nan, 1.0], "not finite"),
        ([0.0, np.inf, 1.0], "not finite"),
    ],
)
def test_each_broken_invariant_makes_the_lane_invalid(vel, why):
    assert not _one(vel)[3], why


def test_a_blocked_lane_is_invalid():
    """Capped, or a pair solve that did not end ok: never valid, however balanced."""
    assert _one([0.0, 0.0, 1.0])[3] and not _one([0.0, 0.0, 1.0], blocked=True)[3]


def test_against_a_wall_momentum_is_not_required_and_the_wall_has_no_energy():
    masses = np.array([1.0, 1.0, np.inf])
    e_w, _, ratio, valid = _one([-0.5, 0.0, 0.0], masses=masses, wall=True)
    assert valid and ratio == pytest.approx(0.25, rel=1e-15)
    np.testing.assert_array_equal(e_w, [0.5, 0.0])
    assert not _one([-1.5, 0.0, 0.0], masses=masses, wall=True)[3]  # energy risen


def test_summaries_equal_an_independent_numpy_evaluation_serial_and_in_parallel_blocks():
    rng = np.random.default_rng(3)
    n, nb = 4 * PARALLEL_MIN_LANES + 17, 5
    m = rng.uniform(0.5, 2.0, nb)
    v0 = rng.uniform(0.1, 3.0, n)
    vel = rng.normal(0.0, 0.4, (n, nb)) * v0[:, None]
    vel[:, -1] = (m[0] * v0 - (vel[:, :-1] * m[:-1]).sum(axis=1)) / m[-1]  # momentum conserved
    vel[::7, 2] += 1e-6 * v0[::7]  # these lanes lose it
    agg = rng.random((n, nb - 1)) < 0.3
    blocked = rng.random(n) < 0.05
    K = rng.uniform(0.1, 1.0, nb - 1)
    e_w, st, ratio, valid = lane_summaries(vel, agg, v0, m, K, False, blocked, BALANCE_RTOL)
    ref_ratio = (0.5 * (vel**2 * m).sum(axis=1)) / (0.5 * m[0] * v0**2)
    ref_valid = (
        (ref_ratio <= 1 + BALANCE_RTOL)
        & ~blocked
        & (np.abs((vel * m).sum(axis=1) - m[0] * v0) <= BALANCE_RTOL * m[0] * v0)
    )
    np.testing.assert_array_equal(e_w, np.where(agg, 0.0, (vel[:, 1:] - vel[:, :-1]) / v0[:, None]))
    np.testing.assert_array_equal(st, v0[:, None] / K[None, :])
    np.testing.assert_allclose(ratio, ref_ratio, rtol=1e-15, atol=0)
    np.testing.assert_array_equal(valid, ref_valid)
    assert 0 < valid.sum() < n and not valid[::7].any()
    for lo in range(0, n, 97):  # serial calls on slices: the same lanes
        part = lane_summaries(
            vel[lo : lo + 97], agg[lo : lo + 97], v0[lo : lo + 97], m, K, False, blocked[lo : lo + 97], BALANCE_RTOL
        )
        for whole, piece in zip((e_w, st, ratio, valid), part):
            np.testing.assert_array_equal(whole[lo : lo + 97], piece)


def test_one_cap_message_per_capped_lane_naming_its_speed_and_collisions():
    three = chain_of(cradle.load_library().case("hmu_cs_tk"))
    chain = uniform_chain("cap5", 5, three.bodies[0], three.contacts[0], three.contacts[1])
    v = np.geomspace(0.1, 1000.0, 60) * chain.stokes_velocity(0)
    r = chain_series(chain, "current", v, max_collisions=2)
    assert 0 < r.capped.sum() < v.size and not r.valid[r.capped].any()
    assert len(r.messages) == int(r.capped.sum())
    for i, msg in zip(np.flatnonzero(r.capped), r.messages):
        assert msg.startswith(f"v0={v[i]:.6g} m/s: stopped at the collision cap after {r.n_collisions[i]} collisions")
        assert "flagged, not valid" in msg


def _finished(case, final_velocities, agglomerated):
    """The kernel's output of finished, uncapped lanes with these final velocities (m/s)."""
    n, nc = len(final_velocities), len(case.contacts)
    return {
        "final_velocities": np.array(final_velocities, float),
        "agglomerated": np.array(agglomerated, bool).reshape(n, nc),
        "capped": np.zeros(n, bool),
        "solver_status": np.zeros(n, np.int8),
        "n_collisions": np.ones(n, np.int64),
        "shortcut": np.zeros(n, bool),
        "first_criterion": np.zeros((n, nc), np.int8),
        "n_rebounds": np.ones((n, nc), np.int64),
        "nfev": np.zeros(n, np.int64),
    }


def test_one_contact_above_e_d_is_not_valid_though_energy_and_momentum_hold():
    from cradle.physics.models import get_model
    from cradle.solvers.chain_series import _result

    case = chain_of(cradle.load_library().case("tb_hmu_ss"))  # two like spheres
    e_d, v0 = case.contacts[0].dry_restitution, 1.0
    m = np.asarray(case.masses, float)
    assert m[0] == m[1] and e_d < 0.95
    # momentum conserved (v1 + v2 = v0), energy below the striker's, e_w = v2 - v1: one lane at e_d
    # (a dry rebound), one at 0.95 > e_d, which only the e_w <= e_d bound of a single contact catches
    lanes = [[(1 - e) / 2, (1 + e) / 2] for e in (e_d, 0.95)]
    res = _result(case, get_model("current"), "closed_form", np.full(2, v0), _finished(case, lanes, [False, False]), [])
    np.testing.assert_allclose(res.e_w[:, 0], [e_d, 0.95], rtol=1e-15)
    assert (res.energy_ratio <= 1.0).all()
    assert res.valid.tolist() == [True, False]
    assert len(res.messages) == 1 and "above e_d" in res.messages[0]

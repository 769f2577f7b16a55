"""The compiled chain series against its stored reference (recorded before the quiet speeds and the
separate agglomeration cap of the kernel): results to 1e-12, criteria, rebounds and partitions
identical, never more collisions; lanes the reference capped now settle or stay flagged."""

from __future__ import annotations

import numpy as np
import pytest
from chain_reference_cases import FIELDS, PATH, reference_chains

import cradle
from cradle.solvers.chain_series import chain_series

REFERENCE = np.load(PATH)
CHAINS = reference_chains()


@pytest.mark.parametrize("name", sorted(CHAINS))
def test_chain_series_reproduces_its_stored_reference(name):
    chain, v = CHAINS[name]
    ref = {f: REFERENCE[f"{name}.{f}"] for f in FIELDS}
    np.testing.assert_array_equal(REFERENCE[f"{name}.velocity"], v)
    r = chain_series(chain, "current", v)
    ok = ~ref["capped"]
    np.testing.assert_allclose(r.final_velocities[ok], ref["final_velocities"][ok], rtol=0, atol=1e-12 * v.max())
    for f in ("agglomerated", "first_criterion", "n_rebounds"):
        np.testing.assert_array_equal(getattr(r, f)[ok], ref[f][ok], err_msg=f)
    assert np.all(r.n_collisions[ok] <= ref["n_collisions"][ok])
    assert not r.capped[ok].any() and r.valid[ok].all()
    # a lane the reference capped: settled now (valid) or still flagged, never a quiet valid cap
    assert np.all(r.valid[~ok] == ~r.capped[~ok])


def test_reference_covers_long_cascades_and_capped_lanes():
    """The stored lanes include cascades the old cap stopped (light spheres between heavy ones)."""
    assert REFERENCE["light_middle5.capped"].any()
    assert REFERENCE["hmu8.n_collisions"].max() > 100
    assert cradle.collide(CHAINS["light_middle5"][0], "current", CHAINS["light_middle5"][1]).valid.all()


@pytest.mark.parametrize("name", ["hmu_cs_tk", "lmu_ss_tn"])
def test_quiet_speed_brackets_the_first_rebound(name):
    """Below the quiet speed the closed form agglomerates on the approach (no rebound); just above
    the bracket it rebounds -- the speed the kernel decides collisions by is the true edge."""
    from cradle.physics.chain import chain_of
    from cradle.physics.models import criteria_for, get_model
    from cradle.solvers.closed_form.chain_kernel import QUIET_MARGIN, QUIET_RTOL, contact_parameters, quiet_speeds
    from cradle.solvers.closed_form.kernel import collide, log_threshold

    model = get_model("current")
    chain = chain_of(cradle.load_library().case(name))
    pairs = chain.pairs(model)
    P, dry, _ = contact_parameters(pairs, [criteria_for(p, model) for p in pairs])
    quiet = quiet_speeds(P, dry, 5.5e8)
    for c in range(len(pairs)):
        lt = log_threshold(P[c], 5.5e8)
        for v in np.geomspace(1e-3 * quiet[c], quiet[c], 9):
            _sep, agg, ureb, *_ = collide(P[c], v, lt, False)
            assert agg and ureb == -np.inf
        above = quiet[c] * (1 + QUIET_MARGIN) * (1 + 2 * QUIET_RTOL)
        _sep, agg, ureb, *_ = collide(P[c], above, lt, False)
        assert ureb > -np.inf

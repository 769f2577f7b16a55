"""The simultaneous model against the results it gave before its compiled lane was made faster
(tests/solvers/data/simultaneous_reference.npz, written by tools/make_simultaneous_reference.py
from the runs of tests/simultaneous_reference.py): every array of every run. Counts, outcomes,
criteria, flags and messages identical; every float within 1e-12 relative (on the machine that
wrote the file they are bit for bit the same)."""

from functools import cache
from pathlib import Path

import numpy as np
import pytest
from simultaneous_reference import arrays, runs

DATA = np.load(Path(__file__).with_name("data") / "simultaneous_reference.npz")
REL = 1e-12
TAGS = sorted({key.split(":")[0] for key in DATA.files})


@cache
def _results() -> dict:
    return dict(runs())


def test_the_reference_covers_every_engine_and_ending():
    results = _results()
    assert set(results) == set(TAGS)
    kinds = {tag.split("/")[0] for tag in results}
    assert {"bench", "table2", "p_gt", "current", "tight", "cradle5", "pair", "scipy"} <= kinds
    capped, limited = results["capped"], results["step_limit"]
    assert capped.capped.any() and len(capped.messages) == int(capped.capped.sum())  # each capped lane says so
    assert (limited.solver_status != 0).all() and all("step limit" in m for m in limited.messages)


@pytest.mark.parametrize("tag", TAGS)
def test_every_output_is_as_stored(tag):
    got = arrays(_results()[tag])
    want = {key.split(":", 1)[1]: DATA[key] for key in DATA.files if key.split(":")[0] == tag}
    assert set(got) == set(want)
    for name, value in got.items():
        ref = want[name]
        assert value.shape == ref.shape, name
        if ref.dtype.kind == "f":
            np.testing.assert_array_equal(np.isnan(value), np.isnan(ref), err_msg=name)
            ok = ~np.isnan(ref)
            np.testing.assert_allclose(value[ok], ref[ok], rtol=REL, atol=0, err_msg=f"{tag} {name}")
        else:
            np.testing.assert_array_equal(value, ref.astype(value.dtype), err_msg=f"{tag} {name}")

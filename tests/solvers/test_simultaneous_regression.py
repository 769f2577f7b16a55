"""The simultaneous model against the results it gave before its compiled lane was made faster
(tests/solvers/data/simultaneous_reference.npz, written by tools/make_simultaneous_reference.py
from the runs of tests/simultaneous_reference.py): every array of every run. Counts, outcomes,
criteria, flags and messages identical; every float bit for bit the same with the libraries that
wrote the file. With other versions of the numerical
libraries (tests/stored_environment.py) the floats hold to 1e-6 and the integrators' evaluation
counts to 5 %."""

import json
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from simultaneous_reference import ENVIRONMENT_KEY, arrays, runs
from stored_environment import same_environment

DATA = np.load(Path(__file__).with_name("data") / "simultaneous_reference.npz")
#: the libraries that computed the stored runs
STORED_WITH = json.loads(str(DATA[ENVIRONMENT_KEY]))
#: with other libraries than those that wrote the file, every float within this relative
#: difference, the accuracy of the runs' integrators, since an adaptive run may then take other
#: steps (the lowest allowed versions: scipy's LSODA run's e_w within 1.3e-11, its end time within
#: 5e-8); with those libraries, bit for bit
REL = 1e-6
TAGS = sorted({key.split(":")[0] for key in DATA.files if ":" in key})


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
    want = {key.split(":", 1)[1]: DATA[key] for key in DATA.files if ":" in key and key.split(":")[0] == tag}
    assert set(got) == set(want)
    for name, value in got.items():
        ref = want[name]
        assert value.shape == ref.shape, name
        if ref.dtype.kind == "f":
            np.testing.assert_array_equal(np.isnan(value), np.isnan(ref), err_msg=name)
            ok = ~np.isnan(ref)
            if same_environment(STORED_WITH):  # the libraries that wrote the file: bit for bit
                np.testing.assert_array_equal(value[ok], ref[ok], err_msg=f"{tag} {name}")
            else:
                np.testing.assert_allclose(value[ok], ref[ok], rtol=REL, atol=0, err_msg=f"{tag} {name}")
        elif "nfev" in name and not same_environment(STORED_WITH):
            # an integrator's work may differ by a few steps where other libraries round
            # differently (scipy's LSODA under the lowest allowed SciPy: 1752 against 1767)
            np.testing.assert_allclose(value, ref, rtol=0.05, err_msg=f"{tag} {name}")
        else:
            np.testing.assert_array_equal(value, ref.astype(value.dtype), err_msg=f"{tag} {name}")

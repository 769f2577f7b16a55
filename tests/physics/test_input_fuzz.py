"""Property tests of the one input model: the same input gets the same answer or the same
refusal through every door (the workflow config, the ``cradle`` command line, the Python API
and the data files), across the declared input box and well outside it.

Example counts (ci profile): speeds and pressures 450, library values 200, argument types
350, velocity grids 200 (1200); the closed-form solver only, so that each example costs milliseconds.
"""

import contextlib
import copy
import datetime
import io
import itertools
import json
import math
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import cradle
from cradle.cli import main
from cradle.config import validate
from cradle.config.study import load_studies
from cradle.errors import CradleInputError
from cradle.io.library import DEFAULT_DATA_DIR, build_library
from cradle.physics.inputs import P_GT_MAX, VELOCITY_MAX
from cradle.physics.parameters import PHYSICAL_BOUNDS

LIB = cradle.load_library()
# two- and three-body cases: a chain case is studied in its own config section (chains:)
CASES = sorted(n for n, c in LIB.cases.items() if c.kind != "chain")
#: Every example count of this file, so that the total is reported (and kept at >= 1200 in CI).
EXAMPLES = {"speeds_and_pressures": 450, "library_values": 200, "argument_types": 350, "velocity_grids": 200}


def _settings(name):
    # the profile's count when it asks for more (HYPOTHESIS_PROFILE=fuzz), else this test's share
    return settings(
        max_examples=max(EXAMPLES[name], settings.default.max_examples),
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
    )


def test_example_budget_of_the_input_fuzzers():
    assert sum(EXAMPLES.values()) >= 1200


#: Numbers inside the declared box, at its edges and far outside it (subnormals, huge, signs).
def numbers(lo, hi):
    edge = [
        lo,
        hi,
        math.nextafter(hi, math.inf),
        math.nextafter(lo, -math.inf),
        0.0,
        -0.0,
        -lo,
        5e-324,
        2e-323,
        1e-300,
        1e300,
        1e308,
        math.inf,
        -math.inf,
        math.nan,
    ]
    return st.one_of(
        st.floats(min_value=lo, max_value=hi),
        st.floats(min_value=lo, max_value=hi).map(
            lambda x: math.exp(math.log(lo) + (math.log(hi) - math.log(lo)) * ((x - lo) / (hi - lo)))
        )
        if lo > 0
        else st.floats(min_value=lo, max_value=hi),
        st.sampled_from(edge),
        st.floats(allow_nan=True, allow_infinity=True),
    )


def _which(key: str) -> str:
    """The quantity a refusal names, whatever the door's spelling of the key."""
    return "p_gt" if "p_gt" in key or "p-gt" in key else "velocity" if "velocit" in key else key


def _api(case, v, p):
    try:
        r = cradle.collide(LIB.case(case), "current", [v], p_gt=p)
    except CradleInputError as exc:
        return ("refused", _which(exc.key))
    return ("ok", r)


def _cli(case, v, p):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(["collide", "--case", case, "--velocity", repr(v), "--p-gt", repr(p), "--json"])
        except SystemExit as exc:  # argparse: "-1e-300" reads as an option, not a value
            rc = exc.code
            assert rc == 2 and "argument --" in err.getvalue(), err.getvalue()
            return ("refused", _which(err.getvalue().split("argument ", 1)[1].split(":", 1)[0]))
    if rc == 2:
        return ("refused", _which(err.getvalue().split("cradle: error: ", 1)[1].split(":", 1)[0]))
    assert rc == 0 and err.getvalue() == ""
    return ("ok", json.loads(out.getvalue()))


def _workflow(case, v, p):
    cfg = {
        "data_dir": str(DEFAULT_DATA_DIR),
        "studies": {"s": {"cases": [case], "models": ["current"], "velocity_m_s": [v], "p_gt_Pa": [p]}},
    }
    try:
        study = load_studies(cfg)["s"]
    except CradleInputError as exc:
        return ("refused", _which(exc.key))
    return ("ok", study)


@_settings("speeds_and_pressures")
@given(case=st.sampled_from(CASES), v=numbers(1e-6, VELOCITY_MAX), p=numbers(1.1e5, P_GT_MAX))
def test_speeds_and_pressures_same_at_every_door(case, v, p):
    api, cli, wf = _api(case, v, p), _cli(case, v, p), _workflow(case, v, p)
    assert api[0] == cli[0] == wf[0], (api, cli, wf)
    if api[0] == "refused":
        assert api[1] == cli[1] == wf[1] in ("velocity", "p_gt"), (api, cli, wf)
        return
    # accepted: inside the bounds, and the same numbers from the API and the command line
    assert 0 < v <= VELOCITY_MAX and 101325.0 < p <= P_GT_MAX
    res, row = api[1], cli[1][0]
    assert wf[1].velocity == (v,) and wf[1].p_gt == (p,)
    assert row["velocity"] == v and row["stokes"] == float(res.stokes[0])
    if LIB.case(case).kind == "three_body":
        assert row["outcome"] == cradle.physics.parameters.OUTCOME_NAMES[res.outcome[0]]
        assert row["e_w12"] == float(res.e_w12[0]) and row["e_w23"] == float(res.e_w23[0])
    else:
        assert row["e_w"] == float(res.e_w[0])


# --------------------------------------------------------------------------- data files


LIBRARY_FIELDS = [
    ("materials", "chrome_steel_52100", "density_kg_m3"),
    ("materials", "chrome_steel_52100", "radius_mm"),
    ("materials", "chrome_steel_52100", "dry_restitution"),
    ("materials", "stainless_steel_316", "youngs_modulus_GPa"),
    ("oils", "silicone_12000cP", "viscosity_cP"),
    ("oils", "silicone_12000cP", "surface_tension_N_m"),
    ("cases", "three_body.hmu_cs_tk", "x0_12_um"),
    ("cases", "three_body.lmu_cs_tn", "x0_23_um"),
]
_counter = itertools.count()
RAW = {
    w: yaml.safe_load((DEFAULT_DATA_DIR / f"{w}.yaml").read_text(encoding="utf-8"))
    for w in ("materials", "oils", "cases")
}


class DUMPER(getattr(yaml, "CSafeDumper", yaml.SafeDumper)):
    """Text always quoted: the test compares values through the doors, not YAML spellings (how a
    plain scalar reads is the strict reader's rule, tested in test_input_doors.py)."""


DUMPER.add_representer(str, lambda dumper, s: dumper.represent_scalar("tag:yaml.org,2002:str", s, style='"'))


def _library_value():
    return st.one_of(
        st.sampled_from(LIBRARY_FIELDS).flatmap(
            lambda f: st.tuples(st.just(f), numbers(*PHYSICAL_BOUNDS.get(f[2], (1e-3, 1.0))))
        ),
        st.tuples(
            st.just(("materials", "chrome_steel_52100", "label")),
            st.text(alphabet=st.characters(codec="utf-8", exclude_categories=["Cs"]), max_size=6),
        ),
    )


def _set(tree, dotted, field, value):
    node = tree
    for part in dotted.split("."):
        node = node.setdefault(part, {})
    node[field] = value


@pytest.fixture(scope="module")
def data_root():
    with tempfile.TemporaryDirectory() as d:
        yield Path(d)


@_settings("library_values")
@given(fv=_library_value())
def test_library_values_same_in_data_files_inline_and_api(data_root, fv):
    (what, entry, field), value = fv
    raw = copy.deepcopy(RAW)
    # door 1: the data files, written and read back by load_library (a fresh folder each time)
    d = data_root / str(next(_counter))
    d.mkdir()
    for w in ("materials", "oils", "cases"):
        if w != what:
            shutil.copyfile(DEFAULT_DATA_DIR / f"{w}.yaml", d / f"{w}.yaml")
    edited = copy.deepcopy(RAW[what])
    _set(edited, entry, field, value)
    (d / f"{what}.yaml").write_text(yaml.dump(edited, Dumper=DUMPER, allow_unicode=True), encoding="utf-8")
    # door 2: the workflow config's inline entries; door 3: the API's build_library
    inline = {}
    _set(inline, entry, field, value)
    _set(raw[what], entry, field, value)
    results = []
    for door in (
        lambda: cradle.load_library(d),
        lambda: validate({"data_dir": str(DEFAULT_DATA_DIR), what: inline}).library,
        lambda: build_library(raw["materials"], raw["oils"], raw["cases"]),
    ):
        try:
            lib = door()
        except CradleInputError as exc:
            results.append(("refused", exc.key))
            continue
        results.append(("ok", lib))
    kinds = {r[0] for r in results}
    assert len(kinds) == 1, (value, results)
    if "refused" in kinds:
        assert len({r[1] for r in results}) == 1, (value, results)
        return
    libs = [r[1] for r in results]
    assert libs[0].materials == libs[1].materials == libs[2].materials
    assert libs[0].oils == libs[1].oils == libs[2].oils
    assert libs[0].cases == libs[1].cases == libs[2].cases


# --------------------------------------------------------------------------- argument types


def _odd_values():
    return st.one_of(
        st.booleans(),
        st.complex_numbers(allow_nan=False, allow_infinity=False, max_magnitude=10),
        st.text(max_size=4),
        st.just(datetime.timedelta(seconds=1)),
        st.just(np.timedelta64(1, "s")),
        st.just(np.timedelta64(500, "s")),
        st.just(np.datetime64("2020-01-01")),
        st.none(),
        st.just(object()),
        st.floats(min_value=0.05, max_value=5.0),
        st.integers(min_value=-3, max_value=600),
        st.sampled_from([np.float32(0.5), np.int64(3), np.bool_(True), np.complex64(1.0)]),
    )


def _odd_arrays():
    elements = st.floats(min_value=0.05, max_value=5.0)
    return st.one_of(
        _odd_values(),
        st.lists(_odd_values(), min_size=1, max_size=3),
        st.lists(elements, min_size=1, max_size=3).map(np.array),
        st.lists(elements, min_size=1, max_size=3).map(lambda x: np.array(x) + 0j),
        st.lists(elements, min_size=1, max_size=3).map(lambda x: np.ma.array(x, mask=[False] * len(x))),
        st.lists(st.booleans(), min_size=1, max_size=3).map(np.array),
        st.lists(elements, min_size=1, max_size=3).map(lambda x: np.array(x, dtype=object)),
    )


def _is_real(x) -> bool:
    return (
        isinstance(x, (int, float, np.integer, np.floating))
        and not isinstance(x, (bool, np.bool_, np.timedelta64))
        and np.isfinite(x)
    )


@_settings("argument_types")
@given(velocities=_odd_arrays(), max_collisions=_odd_values(), cascade=_odd_values(), case=st.sampled_from(CASES))
def test_api_takes_real_numbers_integers_and_booleans_only(velocities, max_collisions, cascade, case):
    c = LIB.case(case)
    kw = dict(max_collisions=max_collisions, cascade_shortcut=cascade) if c.kind == "three_body" else {}
    try:
        res = cradle.collide(c, "current", velocities, **kw)
    except CradleInputError as exc:
        assert exc.key in ("velocities", "max_collisions", "cascade_shortcut"), exc
        items = velocities.tolist() if isinstance(velocities, np.ndarray) else velocities
        items = items if isinstance(items, list) else [items]
        ok_v = (
            not isinstance(velocities, np.ma.MaskedArray)
            and not (isinstance(velocities, np.ndarray) and velocities.dtype.kind not in "iuf")
            and all(_is_real(x) and 0 < x <= VELOCITY_MAX for x in items)
        )
        if exc.key == "velocities":
            assert not ok_v, (velocities, exc)
        elif exc.key == "max_collisions":
            assert not (
                _is_real(max_collisions) and isinstance(max_collisions, (int, np.integer)) and max_collisions >= 2
            ), exc
        else:
            assert not isinstance(cascade, (bool, np.bool_)), exc
        return
    # accepted: real speeds in the box, an integer cap, a boolean flag; same answer as plain floats
    v = np.atleast_1d(np.asarray(velocities, dtype=float))
    assert np.all((v > 0) & (v <= VELOCITY_MAX))
    if kw:
        assert isinstance(cascade, (bool, np.bool_)) and isinstance(max_collisions, (int, np.integer))
        assert not isinstance(max_collisions, (bool, np.bool_, np.timedelta64))
    ref = cradle.collide(
        c,
        "current",
        [float(x) for x in v],
        **{k: (bool(x) if k == "cascade_shortcut" else int(x)) for k, x in kw.items()},
    )
    assert np.array_equal(res.stokes, ref.stokes)


# --------------------------------------------------------------------------- velocity grids


@_settings("velocity_grids")
@given(
    lo=numbers(1e-6, VELOCITY_MAX),
    span=st.one_of(st.floats(0, 10), st.sampled_from([0.0, 2.2e-16, 4.4e-16, 1e-15])),
    count=st.integers(1, 60),
    spacing=st.sampled_from(["log", "linear"]),
)
# a subnormal speed: its Stokes number underflows, and the refusal must name the key as written
@example(lo=5e-324, span=0.0, count=1, spacing="log")
def test_velocity_grid_coordinates_are_distinct_and_accepted_by_the_api(lo, span, count, spacing):
    hi = lo * (1 + span) if math.isfinite(lo) else lo
    cfg = {
        "data_dir": str(DEFAULT_DATA_DIR),
        "studies": {
            "s": {
                "cases": ["lmu_cs_tn"],
                "models": ["current"],
                "velocity_m_s": {"min": lo, "max": hi, "count": count, "spacing": spacing},
            }
        },
    }
    try:
        study = load_studies(cfg)["s"]
    except CradleInputError as exc:
        assert exc.key.startswith("studies.s.velocity_m_s"), exc
        return
    v = np.array(study.velocity)
    assert v.size == count and np.all(np.diff(v) > 0)  # a unique, increasing coordinate
    assert v[0] == lo and v[-1] == hi
    # the same speeds through the API: accepted, one lane each
    assert cradle.collide(LIB.case("lmu_cs_tn"), "current", v).outcome.size == count

"""A config fuzzer: whole configs (studies, every other section, library edits, valid and
invalid values, odd YAML), each either accepted by :func:`cradle.config.validate` (and then
the first job of every study builds its spec and computes its first lanes in-process), or
refused with a CradleInputError that names a key path. Never another exception.

CI runs ``FUZZ_EXAMPLES`` (1,000) examples with a fixed seed (``HYPOTHESIS_PROFILE=ci``);
``HYPOTHESIS_PROFILE=fuzz`` (tests/conftest.py) runs more, randomised.
"""

from __future__ import annotations

import copy
import logging
import math
import os
import re

import yaml
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from workflow_support import REPO

from cradle.config import TOP_LEVEL_KEYS, validate
from cradle.config.study import load_yaml_strict, spec_digest
from cradle.errors import CradleInputError
from cradle.runner.study import run_part

FUZZ_EXAMPLES = max(1000, settings().max_examples)
DEFAULT = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
THREE = ["hmu_cs_tk", "hmu_cs_tn", "hmu_ss_tk", "lmu_cs_tn", "lmu_ss_tn"]
TWO = ["tb_hmu_ss", "tb_lmu_cs"]
# cheap models often, the time-integrated ones rarely (each lane costs about a second)
MODELS = ["current"] * 6 + ["drg2002"] * 4 + ["no-bridge"] * 3 + ["ennis1991"] * 3 + ["simultaneous", "kd2006"]
NAMES = ["s", "t2", "fig", "a.b", "x-y", "table2_extended", "reproduction", "bad/name", "", "table2", "fig07"]

JUNK = st.sampled_from(
    [
        None,
        True,
        False,
        "low",
        "5.5e8",
        "-1",
        -1,
        0,
        0.0,
        1e308,
        -1e308,
        math.nan,
        math.inf,
        -math.inf,
        [],
        {},
        [1, 2],
        {"x": 1},
        "",
        "x" * 5,
        2**70,
    ]
)


def maybe(valid, p_junk=True):
    """A valid value most of the time, junk some of the time."""
    return st.one_of(valid, valid, valid, JUNK) if p_junk else valid


pos = st.floats(min_value=1e-3, max_value=1e4, allow_nan=False)


@st.composite
def grids(draw, lo, hi, max_count=6):
    kind = draw(st.sampled_from(["range", "values", "list", "scalar"]))
    a = draw(st.floats(min_value=lo, max_value=hi))
    b = draw(st.floats(min_value=lo, max_value=hi))
    a, b = min(a, b), max(a, b)
    if kind == "range":
        n = draw(st.integers(min_value=0, max_value=max_count))
        d = {"min": draw(maybe(st.just(a))), "max": draw(maybe(st.just(b))), "count": draw(maybe(st.just(n)))}
        if draw(st.booleans()):
            d["spacing"] = draw(maybe(st.sampled_from(["log", "linear"])))
        return d
    vals = draw(st.lists(maybe(st.floats(min_value=lo, max_value=hi)), min_size=0, max_size=max_count))
    if kind == "values":
        return {"values": vals}
    if kind == "scalar":
        return a
    return vals


@st.composite
def studies(draw):
    two_body = draw(st.integers(0, 4)) == 0
    pool = TWO if two_body else THREE
    d = {
        "cases": draw(maybe(st.lists(st.sampled_from(pool + ["nosuch"]), min_size=1, max_size=2, unique=True))),
        "models": draw(maybe(st.lists(st.sampled_from(MODELS), min_size=1, max_size=2, unique=True))),
        "velocity_m_s": draw(grids(1e-3, 10.0)),
    }
    optional = {
        "p_gt_Pa": grids(5e4, 3e9),
        "x_f23_um": grids(1.0, 2000.0),
        "solver": maybe(st.sampled_from(["closed_form", "ode", "ehd", "simultaneous", "nosuch"])),
        "max_collisions": maybe(st.integers(0, 600)),
        "cascade_shortcut": maybe(st.booleans()),
        "ode": maybe(
            st.fixed_dictionaries(
                {},
                optional={
                    "method": maybe(st.sampled_from(["LSODA", "Radau", "BDF", "RK45", "nosuch"])),
                    "rtol": maybe(st.sampled_from([1e-3, 1e-4, 1e-6])),
                    "v_threshold": maybe(st.sampled_from([1e-9, 1e-6])),
                    "jacobian": maybe(st.booleans()),
                },
            )
        ),
        "p_gt_blocks": maybe(st.integers(0, 3)),
        "velocity_blocks": maybe(st.integers(0, 3)),
        "default": maybe(st.booleans()),
        "table": maybe(st.booleans()),
        "description": maybe(st.text(max_size=20)),
        "colour": st.just("red"),  # an unknown key
    }
    for key in draw(st.lists(st.sampled_from(sorted(optional)), max_size=5, unique=True)):
        if key == "colour" and draw(st.integers(0, 3)):
            continue
        d[key] = draw(optional[key])
    return d


@st.composite
def library_edits(draw):
    out = {}
    if draw(st.booleans()):
        key = draw(
            st.sampled_from(
                [
                    "radius_mm",
                    "density_kg_m3",
                    "youngs_modulus_GPa",
                    "roughness_um",
                    "dry_restitution",
                    "poisson_ratio",
                    "label",
                    "colour",
                ]
            )
        )
        out["materials"] = {draw(st.sampled_from(["chrome_steel_52100", "new_mat"])): {key: draw(maybe(pos))}}
    if draw(st.booleans()):
        key = draw(st.sampled_from(["viscosity_cP", "density_kg_m3", "surface_tension_N_m", "label"]))
        out["oils"] = {draw(st.sampled_from(["silicone_12000cP", "silicone_5120cP"])): {key: draw(maybe(pos))}}
    if draw(st.booleans()):
        key = draw(
            st.sampled_from(
                [
                    "x0_12_um",
                    "x0_23_um",
                    "x_excess_23_um",
                    "velocity_range_m_s",
                    "experimental_outcomes",
                    "material",
                    "oil",
                    "label",
                ]
            )
        )
        value = {
            "velocity_range_m_s": maybe(st.lists(pos, min_size=2, max_size=2).map(sorted)),
            "experimental_outcomes": maybe(st.lists(st.sampled_from(["FA", "NC", "RNC", "FS", "XX"]), max_size=3)),
            "material": maybe(st.sampled_from(["chrome_steel_52100", "stainless_steel_316", "brass"])),
            "oil": maybe(st.sampled_from(["silicone_12000cP", "nosuch"])),
        }.get(key, maybe(st.floats(min_value=0.5, max_value=3000)))
        out["cases"] = {"three_body": {draw(st.sampled_from(THREE)): {key: draw(value)}}}
    return out


def _mutate(draw, section):
    """The shipped section with one value replaced (or deleted, or an unknown key added)."""
    sec = copy.deepcopy(DEFAULT[section])
    paths = []

    def walk(node, path):
        if isinstance(node, dict):
            for k, v in node.items():
                paths.append(path + [k])
                walk(v, path + [k])

    walk(sec, [])
    what = draw(st.sampled_from(["keep", "replace", "delete", "unknown"]))
    if what == "keep" or not paths:
        return sec
    path = draw(st.sampled_from(paths))
    parent = sec
    for k in path[:-1]:
        parent = parent[k]
    if what == "replace":
        parent[path[-1]] = draw(JUNK)
    elif what == "delete":
        del parent[path[-1]]
    else:
        parent["nosuch_key"] = 1
    return sec


@st.composite
def configs(draw):
    cfg = {"studies": {}}
    for _ in range(draw(st.integers(0, 2))):
        name = draw(st.one_of(st.sampled_from(NAMES), st.integers(0, 5)))
        cfg["studies"][name] = draw(studies())
    cfg.update(draw(library_edits()))
    for section in ("figures", "uncertainty", "simultaneous", "work_precision", "regime_maps", "calibration"):
        if draw(st.integers(0, 5)) == 0:
            cfg[section] = _mutate(draw, section)
            if section in ("figures", "simultaneous"):  # they name the shipped studies
                for name in ("table2", "fig_threebody", "fig07", "fig07_kd_hmu", "fig07_kd_lmu", "simultaneous"):
                    cfg["studies"].setdefault(name, DEFAULT["studies"][name])
    if draw(st.integers(0, 9)) == 0:
        cfg[draw(st.sampled_from(["uncertainity", "studys", "limits"]))] = draw(
            st.sampled_from([{}, {"max_lanes": 10}, {"max_cpu_hours": "x"}])
        )
    return cfg


#: Odd YAML spellings of a number: what a person reads, and whether cradle refuses it.
ODD = [
    ("0412", None),
    ("010", None),
    ("1:30", None),
    ("5.5e8", 5.5e8),
    ("1e-3", 1e-3),
    ("0.5", 0.5),
    ("'2.0'", "2.0"),
    ("2", 2),
    ("+1.5", 1.5),
]


def _check_key_path(exc: CradleInputError) -> None:
    key = str(exc.key)
    head = re.split(r"[.\[]", key, maxsplit=1)[0]
    assert (
        head in TOP_LEVEL_KEYS
        or head in ("config", "uncertainity", "studys")
        or "/" in key
        or head.strip("'\"").isdigit()
    ), f"error does not name a key path: {exc}"


_DONE: set[str] = set()  # specs already computed (the shipped studies recur in many examples)


def _first_lanes(study) -> None:
    spec = study.job_spec(*study.jobs()[0])
    spec["velocity"] = spec["velocity"][:2]
    spec["p_gt"] = spec["p_gt"][:1]
    if spec["x_f23"] is not None:
        spec["x_f23"] = spec["x_f23"][:1]
    digest = spec_digest(spec)
    if digest in _DONE:
        return
    ds, log = run_part(spec)
    _DONE.add(digest)
    assert ds.sizes["velocity"] == len(spec["velocity"]) and log


_PHASES = [p for p in Phase if not (os.environ.get("FUZZ_NO_SHRINK") and p == Phase.shrink)]


@settings(
    max_examples=FUZZ_EXAMPLES,
    deadline=None,
    phases=_PHASES,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
)
@given(cfg=configs(), odd=st.one_of(st.none(), st.sampled_from(ODD)), data=st.data())
def test_config_is_accepted_and_runs_or_refused_naming_a_key(tmp_path_factory, cfg, odd, data):
    if odd is not None:  # through YAML text with an odd number spelling in a study's velocity
        text, reading = odd
        cfg.setdefault("studies", {})["odd"] = {"cases": ["hmu_cs_tk"], "models": ["current"], "velocity_m_s": "@@"}
        path = tmp_path_factory.mktemp("yaml") / "config.yaml"
        path.write_text(yaml.safe_dump(cfg, allow_unicode=True).replace("'@@'", f"[{text}]"))
        try:
            cfg = load_yaml_strict(path)
        except CradleInputError as exc:
            assert reading is None or not all(isinstance(k, str) for k in cfg.get("studies", {})), str(exc)
            return
        assert reading is not None, f"{text} was read as {cfg['studies']['odd']['velocity_m_s']}"
        assert cfg["studies"]["odd"]["velocity_m_s"] == [reading]
    try:
        valid = validate(cfg, base_dir=REPO)
    except CradleInputError as exc:
        _check_key_path(exc)
        return
    logging.disable(logging.WARNING)  # ODE marginal warnings: not what is tested here
    try:
        for name in valid.studies:
            _first_lanes(valid.studies[name])
    finally:
        logging.disable(logging.NOTSET)

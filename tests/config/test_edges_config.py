"""Config edges refused (or read correctly) at parse time, with the full key path: every
section, derived-product names, the lane budget, YAML 1.1 spellings, merge keys, aliases."""

from __future__ import annotations

import copy
import math

import pytest
import yaml
from workflow_support import REPO

from cradle.config import DERIVED_PRODUCTS, validate
from cradle.config.study import load_yaml_strict
from cradle.errors import CradleInputError

DEFAULT = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
GOOD = {"cases": ["hmu_cs_tk"], "models": ["current"], "velocity_m_s": {"min": 0.1, "max": 2.0, "count": 5}}


def _default(**edits):
    """The shipped config with dotted-path edits applied (a value of ... deletes the key)."""
    cfg = copy.deepcopy(DEFAULT)
    for path, value in edits.items():
        keys = path.split("__")
        d = cfg
        for k in keys[:-1]:
            d = d.setdefault(k, {})
        d[keys[-1]] = value
    return cfg


def _refused(cfg, key, text=""):
    with pytest.raises(CradleInputError) as exc:
        validate(cfg, base_dir=REPO)
    assert exc.value.key == key, str(exc.value)
    assert text in str(exc.value)
    return exc.value


BAD = [
    (
        "radius 1e308",
        dict(materials={"chrome_steel_52100": {"radius_mm": 1.0e308}}),
        "materials.chrome_steel_52100.radius_mm",
        "must lie in",
    ),
    ("threebody_study is two-body", dict(figures__threebody_study="fig07"), "figures.threebody_study", "two-body"),
    ("fig06 unknown model", dict(figures__fig06__model="nosuchmodel"), "figures.fig06.model", "nosuchmodel"),
    (
        "fig09 p_gt below atmospheric",
        dict(figures__fig09__p_gt_Pa={"min": 5.0e4, "max": 2e9, "count": 5}),
        "figures.fig09.p_gt_Pa.min",
        "atmospheric",
    ),
    (
        "critical n_grid 0",
        dict(figures__critical={"st_range": [0.05, 200], "n_grid": 0, "rtol": 1e-10}),
        "figures.critical.n_grid",
        "[2,",
    ),
    (
        "reversed fig06 stokes",
        dict(figures__fig06__stokes={"st_range": [100, 0.1], "n_grid": 120, "rtol": 1e-9}),
        "figures.fig06.stokes.st_range",
        "reversed",
    ),
    (
        "critical st_range text",
        dict(figures__critical={"st_range": ["low", 200], "n_grid": 5, "rtol": 1e-10}),
        "figures.critical.st_range[0]",
        "'low'",
    ),
    ("figures unknown key", dict(figures__fig10={"x": 1}), "figures.fig10", "unknown key"),
    ("fig06 unknown key", dict(figures__fig06__colour="red"), "figures.fig06.colour", "unknown key"),
    (
        "fig06 x_f23 below x0_23",
        dict(figures__fig06__x_f23_um={"min": 9.99999999999, "max": 100, "count": 5}),
        "figures.fig06.x_f23_um.min",
        "below x_0,2-3",
    ),
    (
        "experimental_outcomes 5",
        dict(cases={"three_body": {"hmu_cs_tk": {"experimental_outcomes": 5}}}),
        "cases.three_body.hmu_cs_tk.experimental_outcomes",
        "list of outcomes",
    ),
    ("misspelled section", dict(uncertainity={"table2": {}}), "uncertainity", "misspelled"),
    ("limits unknown key", dict(limits={"max_lane": 5}), "limits.max_lane", "unknown key"),
    (
        "work-precision name is a study",
        dict(work_precision__table2={"cases": ["hmu_cs_tk"]}),
        "work_precision.table2",
        "results/table2.nc",
    ),
    (
        "work-precision list is null",
        dict(work_precision__work_precision__three_body_cases=None),
        "work_precision.work_precision.three_body_cases",
        "must be a list, got None",
    ),
    (
        "work-precision rtols a number",
        dict(work_precision__work_precision__rtols=1e-3),
        "work_precision.work_precision.rtols",
        "must be a list",
    ),
    ("calibration model null", dict(calibration__model=None), "calibration.model", "must be a model name"),
    ("calibration model unknown", dict(calibration__model="nope"), "calibration.model", "unknown model 'nope'"),
    ("simultaneous rtol a bool", dict(simultaneous__rtol=True), "simultaneous.rtol", "must be a number"),
    ("piezoviscous rtol zero", dict(piezoviscous__rtol=0), "piezoviscous.rtol", "must be positive"),
    ("study jobs unknown", dict(studies__table2__jobs="many"), "studies.table2.jobs", "auto, single, split"),
]


@pytest.mark.parametrize("edits, key, text", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_config_is_refused_with_its_key_path(edits, key, text):
    _refused(_default(**edits), key, text)


def test_the_shipped_config_is_accepted():
    cfg = validate(DEFAULT, base_dir=REPO)
    assert "table2" in cfg.studies


def test_study_key_that_is_not_text():
    _refused({"studies": {123: GOOD}}, "studies.123", "must be text")


def test_x_f23_just_below_x0_23_is_refused_in_a_study():
    study = {**GOOD, "x_f23_um": [9.99999999999, 100]}  # hmu_cs_tk has x_0,2-3 = 10 um
    _refused({"studies": {"s": study}}, "studies.s.x_f23_um", "below x_0,2-3")
    validate({"studies": {"s": {**GOOD, "x_f23_um": [10, 100]}}}, base_dir=REPO)  # exactly x_0,2-3 is fine


@pytest.mark.parametrize("name", sorted(DERIVED_PRODUCTS))
def test_study_named_like_a_derived_product_is_refused_naming_both(name):
    err = _refused({"studies": {name: GOOD}}, f"studies.{name}", "collides with")
    assert DERIVED_PRODUCTS[name].split(" (")[0] in str(err)


def test_every_derived_product_of_the_rules_files_is_reserved():
    # file names the rules files write directly under results/ (not per study)
    import re

    names = set()
    for f in (REPO / "workflow" / "rules").glob("*.smk"):
        names |= set(re.findall(r'\{RESULTS\}/([A-Za-z][A-Za-z0-9_]*)\.(?:md|csv|nc)"', f.read_text()))
    names -= set(DEFAULT["studies"])  # a study's own table, read by a product (results/table2.csv)
    assert names, "no product names found"
    assert names <= set(DERIVED_PRODUCTS), names - set(DERIVED_PRODUCTS)


def test_lane_budget_is_refused_with_the_figure_before_the_grid_is_built():
    study = {**GOOD, "velocity_m_s": {"min": 0.1, "max": 2.0, "count": 100_000_000}}
    err = _refused({"studies": {"s": study}}, "studies.s.velocity_m_s", "100,000,000 points")
    assert "limits.max_lanes" in str(err)
    many = {**GOOD, "models": ["current", "drg2002"], "velocity_m_s": {"min": 0.1, "max": 2.0, "count": 6000}}
    err = _refused({"studies": {"s": many}, "limits": {"max_lanes": 10000}}, "studies.s", "12,000 lanes")
    slow = {**GOOD, "solver": "ode", "velocity_m_s": {"min": 0.1, "max": 2.0, "count": 1000}}
    _refused({"studies": {"s": slow}, "limits": {"max_cpu_hours": 1e-4}}, "studies.s", "CPU hours")


def test_job_memory_follows_the_lane_count():
    small = validate({"studies": {"s": GOOD}}, base_dir=REPO).studies["s"]
    big = {**GOOD, "velocity_m_s": {"min": 0.1, "max": 2.0, "count": 2_000_000}}
    large = validate({"studies": {"s": big}}, base_dir=REPO).studies["s"]
    assert large.job_mem_mb() - small.job_mem_mb() >= 2_000_000 * 1000 / 1e6  # >= 1 kB a lane
    blocked = validate({"studies": {"s": {**big, "velocity_blocks": 4}}}, base_dir=REPO).studies["s"]
    assert blocked.job_mem_mb() < large.job_mem_mb()


# ------------------------------------------------------------------ YAML


def _load(tmp_path, text):
    p = tmp_path / "c.yaml"
    p.write_text(text)
    return load_yaml_strict(p)


@pytest.mark.parametrize(
    "text, key, reading",
    [
        ("studies:\n  s:\n    x0_12_um: 0412\n", "studies.s.x0_12_um", "266"),
        ("a: 010\n", "a", "8"),
        ("s:\n  velocity_m_s: [1:30]\n", "s.velocity_m_s[0]", "90"),
        ("a: 0b11\n", "a", "3"),
    ],
)
def test_yaml11_number_spellings_are_refused_with_the_key(tmp_path, text, key, reading):
    with pytest.raises(CradleInputError) as exc:
        _load(tmp_path, text)
    assert exc.value.key == key and f"({reading})" in str(exc.value)


def test_numbers_read_as_written(tmp_path):
    d = _load(tmp_path, "a: 5.5e8\nb: 1e-3\nc: 412\nd: '0412'\ne: 1.0e+8\nf: 0.5\n")
    assert d == {"a": 5.5e8, "b": 1e-3, "c": 412, "d": "0412", "e": 1e8, "f": 0.5}
    assert isinstance(d["c"], int) and isinstance(d["a"], float)


def test_merge_key_with_an_override_is_accepted(tmp_path):
    d = _load(tmp_path, "base: &b {cases: [hmu_cs_tk], models: [current]}\ns:\n  <<: *b\n  models: [drg2002]\n")
    assert d["s"] == {"cases": ["hmu_cs_tk"], "models": ["drg2002"]}
    with pytest.raises(CradleInputError, match="duplicate key 'models'"):
        _load(tmp_path, "s:\n  models: [a]\n  models: [b]\n")


def test_alias_bomb_is_refused_quickly(tmp_path):
    import time

    text = "a: &a [x,x,x,x,x,x,x,x,x]\n" + "".join(
        f"{c}: &{c} [{','.join(['*' + p] * 9)}]\n" for p, c in zip("abcdefgh", "bcdefghi")
    )
    t0 = time.perf_counter()
    with pytest.raises(CradleInputError, match="alias"):
        _load(tmp_path, text)
    assert time.perf_counter() - t0 < 5  # a bound, not a benchmark: unbounded expansion takes minutes
    with pytest.raises(CradleInputError, match="aliases"):
        _load(tmp_path, "a: &a 1\n" + "".join(f"k{i}: *a\n" for i in range(300)))


def test_alias_bomb_in_a_label_is_refused_by_validate():
    a = ["x"] * 10
    for _ in range(8):
        a = [a] * 10  # shared lists, as YAML aliases load
    cfg = {"studies": {"s": GOOD}, "cases": {"three_body": {"hmu_cs_tk": {"label": a}}}}
    with pytest.raises(CradleInputError, match="expands to more than"):
        validate(cfg, base_dir=REPO)


def test_numeric_text_is_read_alike_in_studies_and_library():
    cfg = {"studies": {"s": {**GOOD, "p_gt_Pa": ["5.5e8"]}}, "oils": {"silicone_12000cP": {"viscosity_cP": "1.2e4"}}}
    c = validate(cfg, base_dir=REPO)
    assert c.studies["s"].p_gt == (5.5e8,)
    assert math.isclose(c.library.case("hmu_cs_tk").oil.viscosity, 12.0)

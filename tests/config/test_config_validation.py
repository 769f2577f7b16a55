"""Bad configs fail before any job: one message naming the key path and the value, non-zero
exit, nothing written under results/. In-process through cradle.config.study.load_studies for every
bad input, and through a real `snakemake` for a representative set (schema, duplicate keys
and cradle checks)."""

from __future__ import annotations

import pytest
import yaml
from workflow_support import REPO, make_workdir, run_snakemake

from cradle.config.study import load_studies, load_yaml_strict
from cradle.errors import CradleInputError

GOOD = {"cases": ["hmu_cs_tk"], "models": ["current"], "velocity_m_s": {"min": 0.1, "max": 2.0, "count": 5}}


def _cfg(study=None, **top):
    return {"studies": {"s": {**GOOD, **(study or {})}}, **top}


# (id, config, key path that the message must start with, text the message must contain)
BAD = [
    ("unknown case", _cfg({"cases": ["hmu_cs_tx"]}), "studies.s.cases[0]", "'hmu_cs_tx'"),
    ("unknown model", _cfg({"models": ["curent"]}), "studies.s.models[0]", "'curent'"),
    (
        "unknown material",
        _cfg(cases={"three_body": {"hmu_cs_tk": {"material": "brass"}}}),
        "cases.three_body.hmu_cs_tk.material",
        "'brass'",
    ),
    (
        "unknown oil",
        _cfg(cases={"three_body": {"hmu_cs_tk": {"oil": "olive"}}}),
        "cases.three_body.hmu_cs_tk.oil",
        "'olive'",
    ),
    (
        "negative viscosity",
        _cfg(oils={"silicone_12000cP": {"viscosity_cP": -12000}}),
        "oils.silicone_12000cP.viscosity_cP",
        "-12000",
    ),
    (
        "zero viscosity",
        _cfg(oils={"silicone_12000cP": {"viscosity_cP": 0}}),
        "oils.silicone_12000cP.viscosity_cP",
        "positive",
    ),
    (
        "zero density",
        _cfg(materials={"chrome_steel_52100": {"density_kg_m3": 0}}),
        "materials.chrome_steel_52100.density_kg_m3",
        "positive",
    ),
    (
        "negative radius",
        _cfg(materials={"chrome_steel_52100": {"radius_mm": -1}}),
        "materials.chrome_steel_52100.radius_mm",
        "-1",
    ),
    (
        "zero modulus",
        _cfg(materials={"chrome_steel_52100": {"youngs_modulus_GPa": 0}}),
        "materials.chrome_steel_52100.youngs_modulus_GPa",
        "positive",
    ),
    (
        "e_d zero",
        _cfg(materials={"chrome_steel_52100": {"dry_restitution": 0.0}}),
        "materials.chrome_steel_52100.dry_restitution",
        "(0, 1]",
    ),
    (
        "e_d above one",
        _cfg(materials={"chrome_steel_52100": {"dry_restitution": 1.2}}),
        "materials.chrome_steel_52100.dry_restitution",
        "1.2",
    ),
    (
        "nu at 0.5",
        _cfg(materials={"chrome_steel_52100": {"poisson_ratio": 0.5}}),
        "materials.chrome_steel_52100.poisson_ratio",
        "(-1, 0.5)",
    ),
    (
        "nu at -1",
        _cfg(materials={"chrome_steel_52100": {"poisson_ratio": -1.0}}),
        "materials.chrome_steel_52100.poisson_ratio",
        "-1",
    ),
    (
        "x0 equal to x_b",
        _cfg(cases={"three_body": {"hmu_cs_tk": {"x0_23_um": 1.0}}}),
        "cases.three_body.hmu_cs_tk.x0_23_um",
        "roughness",
    ),
    (
        "x0 below x_b",
        _cfg(cases={"three_body": {"hmu_cs_tk": {"x0_12_um": 0.5}}}),
        "cases.three_body.hmu_cs_tk.x0_12_um",
        "0.5",
    ),
    (
        "x_excess below x0_23",
        _cfg(cases={"three_body": {"hmu_cs_tk": {"x_excess_23_um": 5}}}),
        "cases.three_body.hmu_cs_tk.x_excess_23_um",
        "5 um",
    ),
    ("p_gt at p_atm", _cfg({"p_gt_Pa": [101325]}), "studies.s.p_gt_Pa[0]", "atmospheric"),
    (
        "p_gt range below p_atm",
        _cfg({"p_gt_Pa": {"min": 5e4, "max": 7e8, "count": 3}}),
        "studies.s.p_gt_Pa.min",
        "50000 Pa",
    ),
    ("empty velocity list", _cfg({"velocity_m_s": []}), "studies.s.velocity_m_s", "non-empty"),
    ("empty velocity values", _cfg({"velocity_m_s": {"values": []}}), "studies.s.velocity_m_s.values", "non-empty"),
    (
        "empty velocity range",
        _cfg({"velocity_m_s": {"min": 1.0, "max": 1.0, "count": 5}}),
        "studies.s.velocity_m_s.max",
        "empty or reversed",
    ),
    (
        "reversed velocity range",
        _cfg({"velocity_m_s": {"min": 2.0, "max": 0.1, "count": 5}}),
        "studies.s.velocity_m_s.max",
        "0.1",
    ),
    (
        "zero velocity count",
        _cfg({"velocity_m_s": {"min": 0.1, "max": 2.0, "count": 0}}),
        "studies.s.velocity_m_s.count",
        ">= 1",
    ),
    (
        "non-numeric velocity",
        _cfg({"velocity_m_s": {"min": "fast", "max": 2.0, "count": 5}}),
        "studies.s.velocity_m_s.min",
        "'fast'",
    ),
    ("non-numeric velocity value", _cfg({"velocity_m_s": [0.1, "slow"]}), "studies.s.velocity_m_s[1]", "'slow'"),
    (
        "negative velocity",
        _cfg({"velocity_m_s": {"min": -0.1, "max": 2.0, "count": 5}}),
        "studies.s.velocity_m_s.min",
        "-0.1",
    ),
    ("unsorted velocity values", _cfg({"velocity_m_s": [0.1, 0.3, 0.2]}), "studies.s.velocity_m_s", "increasing"),
    ("too many velocity blocks", _cfg({"velocity_blocks": 6}), "studies.s.velocity_blocks", "6 blocks"),
    ("too many p_gt blocks", _cfg({"p_gt_blocks": 2}), "studies.s.p_gt_blocks", "2 blocks"),
    ("unknown study key", _cfg({"velocty": [1.0]}), "studies.s.velocty", "unknown key"),
    (
        "missing velocity",
        {"studies": {"s": {"cases": ["hmu_cs_tk"], "models": ["current"]}}},
        "studies.s.velocity_m_s",
        "required",
    ),
    ("mixed two- and three-body", _cfg({"cases": ["hmu_cs_tk", "tb_hmu_ss"]}), "studies.s.cases", "mixes"),
    ("two-body model on three-body case", _cfg({"models": ["kd2006"]}), "studies.s.models[0]", "two-body"),
    (
        "solver not allowed for model",
        {"studies": {"s": {**GOOD, "cases": ["tb_hmu_ss"], "models": ["kd2006"], "solver": "ode"}}},
        "studies.s.solver",
        "'ode'",
    ),
    ("x_f23 below x0_23", _cfg({"x_f23_um": [5, 100]}), "studies.s.x_f23_um", "below x_0,2-3"),
    (
        "x_f23 on two-body",
        {"studies": {"s": {**GOOD, "cases": ["tb_hmu_ss"], "x_f23_um": [100]}}},
        "studies.s.x_f23_um",
        "two-body",
    ),
    ("unknown ode option", _cfg({"ode": {"metod": "Radau"}}), "studies.s.ode.metod", "unknown key"),
    ("bad ode rtol", _cfg({"ode": {"rtol": 2.0}}), "studies.s.ode.rtol", "[2.22e-14, 0.1]"),
    ("max_collisions too small", _cfg({"max_collisions": 1}), "studies.s.max_collisions", ">= 2"),
    ("study name with a slash", {"studies": {"a/b": GOOD}}, "studies.a/b", "names files"),
    (
        "table on two-body",
        {"studies": {"s": {**GOOD, "cases": ["tb_hmu_ss"], "table": True}}},
        "studies.s.table",
        "three-body",
    ),
    ("missing data file", _cfg(data_dir="no_such_dir"), "data_dir", "file not found"),
]


@pytest.mark.parametrize("config,key,text", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_config_names_key_and_value(config, key, text):
    with pytest.raises(CradleInputError) as info:
        load_studies(config, base_dir=REPO)
    msg = str(info.value)
    assert info.value.key == key, msg
    assert msg.startswith(key + ": ") and text in msg, msg


def test_good_config_and_numeric_strings():
    st = load_studies(
        _cfg({"p_gt_Pa": ["5.5e8"], "velocity_m_s": {"min": "1e-1", "max": 2, "count": 3}}), base_dir=REPO
    )["s"]
    assert st.p_gt == (5.5e8,) and st.velocity[0] == 0.1 and st.velocity[-1] == 2.0


def test_repository_config_is_valid():
    studies = load_studies(load_yaml_strict(REPO / "config/config.yaml"), base_dir=REPO)
    t2 = studies["table2"]
    assert t2.table and len(t2.cases) == 8 and t2.models == ("current",) and t2.p_gt == (5.5e8,)
    assert len(t2.velocity) >= 1000 and t2.velocity[0] <= 0.1 and t2.velocity[-1] >= 3.0


def test_duplicate_study_names_are_rejected(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text("studies:\n  a: {cases: [hmu_cs_tk]}\n  a: {cases: [hmu_cs_tn]}\n")
    assert yaml.safe_load(p.read_text())["studies"]["a"]["cases"] == ["hmu_cs_tn"]  # silently merged
    with pytest.raises(CradleInputError, match="duplicate key 'a'"):
        load_yaml_strict(p)


# Real snakemake runs: the message reaches the terminal, the exit is non-zero, and no job ran.
GOOD_YAML = "cases: [hmu_cs_tk]\n    models: [current]\n    velocity_m_s: {min: 0.1, max: 2.0, count: 5}\n"
SNAKEMAKE_BAD = [
    ("unknown case", "studies:\n  s:\n    " + GOOD_YAML.replace("hmu_cs_tk", "nope"), "studies.s.cases[0]"),
    (
        "negative viscosity",
        "oils:\n  silicone_12000cP: {viscosity_cP: -5}\nstudies:\n  s:\n    " + GOOD_YAML,
        "oils.silicone_12000cP.viscosity_cP",
    ),
    (
        "empty velocity range",
        "studies:\n  s:\n    " + GOOD_YAML.replace("min: 0.1, max: 2.0", "min: 2.0, max: 2.0"),
        "studies.s.velocity_m_s.max",
    ),
    ("unknown model", "studies:\n  s:\n    " + GOOD_YAML.replace("[current]", "[nomodel]"), "studies.s.models[0]"),
    ("unknown key (schema)", "studies:\n  s:\n    " + GOOD_YAML + "    velocty: 3\n", "studies.s"),
    ("duplicate study", "studies:\n  s:\n    " + GOOD_YAML + "  s:\n    " + GOOD_YAML, "duplicate key 's'"),
]


@pytest.mark.parametrize("text,key", [b[1:] for b in SNAKEMAKE_BAD], ids=[b[0] for b in SNAKEMAKE_BAD])
def test_snakemake_refuses_bad_config_before_any_job(tmp_path, text, key):
    root = make_workdir(tmp_path / "w", text)
    proc = run_snakemake(root)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "invalid config: " in out and key in out, out
    assert "rule sweep" not in out
    assert not (root / "results").exists()


def test_a_chain_case_in_a_study_makes_a_chain_study():
    import cradle

    chain = next(n for n, c in cradle.load_library().cases.items() if c.kind == "chain")
    study = load_studies({"studies": {"s": {"cases": [chain], "models": ["current"], "velocity_m_s": [1.0]}}})["s"]
    assert study.kind == "chain" and study.cases == (chain,)
    with pytest.raises(CradleInputError, match=r"studies\.s\.cases: mixes three-body and chain cases"):
        load_studies({"studies": {"s": {"cases": [chain, "hmu_cs_tk"], "models": ["current"], "velocity_m_s": [1.0]}}})

"""Chain cases in `studies:`: what the config accepts, and what it refuses before any job, alike
through the config (the workflow's validation), the API (`cradle.collide`) and the command line."""

from __future__ import annotations

import pytest

import cradle
from cradle.cli import main
from cradle.config import validate
from cradle.config.study import load_studies
from cradle.errors import CradleInputError

LIB = cradle.load_library()


def _config(**study) -> dict:
    return {"studies": {"ch": {"models": ["current"], "velocity_m_s": [0.5, 1.0, 2.0], **study}}}


#: three chrome-steel spheres, the 1-2 contact dry, the 2-3 contact wetted
DRY_CHAIN = {
    "bodies": [{"material": "chrome_steel_52100"}] * 3,
    "contacts": [
        {"between": ["1", "2"], "dry": True},
        {"between": ["2", "3"], "oil": "silicone_12000cP", "x0_um": 100},
    ],
}


def _refusal(config: dict) -> CradleInputError:
    with pytest.raises(CradleInputError) as exc:
        load_studies(config)
    return exc.value


def test_a_chain_study_is_accepted_with_the_chain_defaults():
    st = load_studies(_config(cases=["wall_tb_hmu_ss", "cradle5_hmu_cs_tk"], models=["current", "no-bridge"]))["ch"]
    assert st.kind == "chain"
    assert st.max_collisions is None  # each chain's own cap (per contact)
    assert "chains" in st.kernel_groups() and "closed_form" in st.kernel_groups()
    # the job's library holds the chain, its bodies' materials and its contacts' oils only
    lib = st.job_spec("cradle5_hmu_cs_tk", 0, 0)["library"]
    assert list(lib["cases"]["chains"]) == ["cradle5_hmu_cs_tk"]
    assert set(lib["materials"]) == {"chrome_steel_52100"} and set(lib["oils"]) == {"silicone_12000cP"}
    # a chain lane costs about one pair collision per contact: 1 + 4 contacts
    assert st.estimated_cpu_s == pytest.approx(5 * 2 * 3 * 2e-5)


def test_the_repository_config_has_a_chain_study_outside_the_default_run():
    import yaml
    from workflow_support import REPO

    cfg = validate(yaml.safe_load((REPO / "config/config.yaml").read_text()), base_dir=REPO)
    chain = [n for n in cfg.studies if cfg.studies[n].kind == "chain"]
    assert chain and all(not cfg.studies[n].default for n in chain)


def test_a_one_contact_model_is_refused_on_a_longer_chain_naming_the_key_value_and_allowed():
    err = _refusal(_config(cases=["wall_tb_hmu_ss", "cradle5_hmu_cs_tk"], models=["current", "kd2006"]))
    assert err.key == "studies.ch.models[1]"
    text = str(err)
    assert "'kd2006'" in text and "at most 1 contact(s), not 4" in text and "studies.ch.cases[1]" in text
    assert "models that run it: current" in text and "kd2006" not in text.split("models that run it:")[1]


def test_a_one_contact_model_is_accepted_on_a_sphere_on_a_wall():
    assert load_studies(_config(cases=["wall_tb_hmu_ss"], models=["kd2006"]))["ch"].solvers == ("ehd",)


def test_a_model_that_needs_films_is_refused_on_a_dry_contact():
    cfg = {"cases": {"chains": {"dry3": DRY_CHAIN}}, **_config(cases=["dry3"], models=["simultaneous"])}
    err = _refusal(cfg)
    assert err.key == "studies.ch.models[0]" and "contact 1-2 is dry" in str(err)
    assert "simultaneous" not in str(err).split("models that run it:")[1]
    cfg["studies"]["ch"]["models"] = ["current"]  # the series model runs dry contacts
    assert load_studies(cfg)["ch"].kind == "chain"


def test_a_chain_case_with_an_unknown_body_is_refused_naming_the_contact():
    bad = {**DRY_CHAIN, "contacts": [DRY_CHAIN["contacts"][0], {**DRY_CHAIN["contacts"][1], "between": ["2", "4"]}]}
    err = _refusal({"cases": {"chains": {"bad": bad}}, **_config(cases=["bad"])})
    assert err.key == "cases.chains.bad.contacts[1].between" and "missing body '4'" in str(err)


@pytest.mark.parametrize(
    ("study", "key", "words"),
    [
        ({"cases": ["wall_tb_hmu_ss", "hmu_cs_tk"]}, "studies.ch.cases", "mixes three-body and chain cases"),
        ({"cases": ["tb_hmu_ss", "wall_tb_hmu_ss"]}, "studies.ch.cases", "mixes two-body and chain cases"),
        ({"cases": ["cradle5_hmu_cs_tk"], "x_f23_um": [20]}, "studies.ch.x_f23_um", "this study is a chain study"),
        ({"cases": ["cradle5_hmu_cs_tk"], "max_collisions": 1}, "studies.ch.max_collisions", ">= 2"),
        ({"cases": ["no_such_chain"]}, "studies.ch.cases[0]", "unknown case 'no_such_chain'"),
        ({"cases": ["wall_tb_hmu_ss"], "models": ["ehd-pv", "nope"]}, "studies.ch.models[1]", "unknown model 'nope'"),
    ],
)
def test_bad_chain_studies_are_refused(study, key, words):
    err = _refusal(_config(**study))
    assert err.key == key and words in str(err)


def test_the_api_and_the_command_line_refuse_with_the_configs_reason(capsys):
    config_text = str(_refusal(_config(cases=["cradle5_hmu_cs_tk"], models=["kd2006"])))
    reason = "runs on chains of at most 1 contact(s), not 4"
    assert reason in config_text
    with pytest.raises(CradleInputError) as exc:
        cradle.collide(LIB.case("cradle5_hmu_cs_tk"), "kd2006", [1.0])
    assert exc.value.key == "model" and reason in str(exc.value)
    rc = main(["collide", "--case", "cradle5_hmu_cs_tk", "--model", "kd2006", "--velocity", "1"])
    assert rc == 2 and reason in capsys.readouterr().err

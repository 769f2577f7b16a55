"""The command line and every bad-input path of the core package."""

import json
import subprocess
import sys

import pytest

import cradle
from cradle.cli import main
from cradle.errors import CradleInputError
from cradle.io.library import build_library, load_library

LIB = load_library()


def run_cli(capsys, *args):
    rc = main(list(args))
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_cases_lists_every_case(capsys):
    rc, out, _ = run_cli(capsys, "cases")
    assert rc == 0
    for name in LIB.cases:
        assert name in out


def test_collide_three_body_json(capsys):
    rc, out, _ = run_cli(capsys, "collide", "--case", "hmu_cs_tk", "--velocity", "0.3", "2.0", "--json")
    assert rc == 0
    rows = json.loads(out)
    assert len(rows) == 2
    for key in ("case", "model", "solver", "velocity", "p_gt", "stokes", "outcome", "n_collisions", "e_w12", "e_w23"):
        assert key in rows[0]
    direct = cradle.collide(LIB.case("hmu_cs_tk"), "current", [0.3, 2.0])
    assert [r["outcome"] for r in rows] == direct.outcome_names
    assert rows[1]["e_w23"] == pytest.approx(direct.e_w23[1], rel=1e-15)


def test_collide_two_body_json(capsys):
    rc, out, _ = run_cli(
        capsys, "collide", "--case", "tb_lmu_cs", "--velocity", "0.1", "3", "--json", "--model", "drg2002"
    )
    rows = json.loads(out)
    assert rc == 0 and [r["outcome"] for r in rows] == ["agglomerate", "rebound"]
    assert "e_w" in rows[0] and rows[0]["e_w"] == 0.0 and rows[1]["e_w"] > 0


def test_collide_ode_solver(capsys):
    rc, out, _ = run_cli(capsys, "collide", "--case", "tb_lmu_cs", "--velocity", "3", "--solver", "ode", "--json")
    ode = json.loads(out)[0]
    rc2, out2, _ = run_cli(capsys, "collide", "--case", "tb_lmu_cs", "--velocity", "3", "--json")
    assert ode["e_w"] == pytest.approx(json.loads(out2)[0]["e_w"], abs=1e-6)


@pytest.mark.parametrize(
    "args, needle",
    [
        (["collide", "--case", "nope", "--velocity", "1"], "hmu_cs_tk"),
        (["collide", "--case", "hmu_cs_tk", "--velocity", "1", "--model", "bogus"], "drg2002"),
        (["collide", "--case", "hmu_cs_tk", "--velocity", "-1"], "--velocity"),
        (["collide", "--case", "hmu_cs_tk", "--velocity", "0"], "--velocity"),
        (["collide", "--case", "hmu_cs_tk", "--velocity", "1", "--p-gt", "5e4"], "--p-gt"),
        (["collide", "--case", "hmu_cs_tk", "--velocity", "1", "--solver", "magic"], "solver"),
        (["collide", "--case", "hmu_cs_tk", "--velocity", "1", "--solver", "ode", "--method", "Euler"], "method"),
        (["collide", "--case", "hmu_cs_tk", "--velocity", "1", "--model", "kd2006"], "kd2006"),
    ],
)
def test_bad_cli_input_exits_nonzero_with_one_line(capsys, args, needle):
    rc, out, err = run_cli(capsys, *args)
    assert rc != 0
    assert needle in err and len(err.strip().splitlines()) == 1


def test_python_dash_m_entry_point():
    res = subprocess.run(
        [sys.executable, "-m", "cradle", "collide", "--case", "nope", "--velocity", "1"], capture_output=True, text=True
    )
    assert res.returncode == 2 and "available" in res.stderr


def _lib(**overrides):
    mats = {
        "m": {
            "dry_restitution": 0.9,
            "youngs_modulus_GPa": 200,
            "poisson_ratio": 0.3,
            "density_kg_m3": 7800,
            "radius_mm": 12.7,
        }
    }
    oils = {"o": {"viscosity_cP": 1000, "density_kg_m3": 970}}
    case = {"material": "m", "oil": "o", "x0_12_um": 300, "x0_23_um": 10, "x_excess_23_um": 1000}
    for k, v in overrides.items():
        where, key = k.split("__")
        {"mat": mats["m"], "oil": oils["o"], "case": case}[where][key] = v
    return build_library(mats, oils, {"three_body": {"c": case}})


@pytest.mark.parametrize(
    "overrides, key",
    [
        ({"mat__dry_restitution": 0.0}, "materials.m.dry_restitution"),
        ({"mat__dry_restitution": 1.2}, "materials.m.dry_restitution"),
        ({"mat__poisson_ratio": 0.5}, "materials.m.poisson_ratio"),
        ({"mat__poisson_ratio": -1.0}, "materials.m.poisson_ratio"),
        ({"mat__density_kg_m3": -5}, "materials.m.density_kg_m3"),
        ({"mat__radius_mm": 0}, "materials.m.radius_mm"),
        ({"mat__youngs_modulus_GPa": -1}, "materials.m.youngs_modulus_GPa"),
        ({"mat__colour": "red"}, "materials.m.colour"),
        ({"oil__viscosity_cP": -1}, "oils.o.viscosity_cP"),
        ({"oil__viscosity_cP": 0}, "oils.o.viscosity_cP"),
        ({"oil__viscosity_cP": "thick"}, "oils.o.viscosity_cP"),
        ({"case__x0_12_um": 0.5}, "cases.three_body.c.x0_12_um"),
        ({"case__x0_23_um": 1.0}, "cases.three_body.c.x0_23_um"),
        ({"case__x_excess_23_um": 5}, "cases.three_body.c.x_excess_23_um"),
        ({"case__material": "gold"}, "cases.three_body.c.material"),
        ({"case__oil": "honey"}, "cases.three_body.c.oil"),
        ({"case__bridge_height_um": 5000}, "cases.three_body.c"),
        ({"case__velocity_range_m_s": [0.5, 0.1]}, "cases.three_body.c.velocity_range_m_s"),
        ({"case__experimental_outcomes": ["FA", "XX"]}, "cases.three_body.c.experimental_outcomes"),
    ],
)
def test_bad_physical_data_names_the_key(overrides, key):
    with pytest.raises(CradleInputError) as err:
        _lib(**overrides)
    assert err.value.key == key
    assert key in str(err.value)


def test_good_library_builds():
    assert _lib().case("c").x_excess_23 == pytest.approx(1e-3)


def test_unknown_case_lists_available():
    with pytest.raises(CradleInputError, match="hmu_cs_tk"):
        LIB.case("hmu_cs_tx")


def test_p_gt_at_or_below_atmosphere_rejected():
    with pytest.raises(CradleInputError, match="atmospheric"):
        cradle.collide(LIB.case("hmu_cs_tk"), "current", [1.0], p_gt=101325.0)


def test_x_f23_below_x0_23_rejected():
    with pytest.raises(CradleInputError, match="x_f23"):
        cradle.collide(LIB.case("hmu_cs_tk"), "current", [1.0], x_f23=5e-6)


@pytest.mark.parametrize(
    "args, option",
    [
        (["collide", "--case", "nope", "--velocity", "1"], "--case"),
        (["collide", "--case", "hmu_cs_tk", "--velocity", "1", "--model", "bogus"], "--model"),
        (["collide", "--case", "hmu_cs_tk", "--velocity", "1", "--solver", "magic"], "--solver"),
        (["critical", "--case", "nope"], "--case"),
    ],
)
def test_cli_errors_name_the_option(capsys, args, option):
    rc, _, err = run_cli(capsys, *args)
    assert rc == 2 and err.startswith(f"cradle: error: {option}: ")

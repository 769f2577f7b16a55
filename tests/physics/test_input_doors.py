"""Bad or extreme input gets the same refusal at every door: the data files read by
``load_library`` and ``--config-dir``, the workflow config, ``cradle uncertainty --config``,
the ``cradle`` command line and the Python API. One test per reproduced failure."""

import datetime
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import cradle
from cradle.cli import json_row, main, uncertainty_inputs
from cradle.config import RULE_NAMES, validate
from cradle.errors import CradleInputError
from cradle.io.library import DEFAULT_DATA_DIR
from cradle.io.yaml_strict import load_yaml_strict
from cradle.physics.inputs import P_GT_MAX, VELOCITY_MAX
from cradle.solvers.ode.solver import ODEOptions

REPO = Path(__file__).resolve().parents[2]
LIB = cradle.load_library()
LMU = LIB.case("lmu_cs_tn")
TWO = LIB.case(LIB.two_body_cases[0])


def data_dir(tmp_path, edit=None, name="cases.yaml"):
    """A copy of the packaged data files, ``name`` rewritten by ``edit(text) -> text``."""
    d = tmp_path / "data"
    shutil.copytree(DEFAULT_DATA_DIR, d, ignore=shutil.ignore_patterns("__*", "*.py"))
    if edit is not None:
        (d / name).write_text(edit((d / name).read_text(encoding="utf-8")), encoding="utf-8")
    return d


def workflow_config(**sections):
    cfg = {"data_dir": str(DEFAULT_DATA_DIR)}
    cfg.update(sections)
    return cfg


def refusal(fn, *a, **k) -> CradleInputError:
    with pytest.raises(CradleInputError) as exc:
        fn(*a, **k)
    return exc.value


# --------------------------------------------------------------------------- loose YAML (5)


OCTAL = ("x0_12_um: 412", "x0_12_um: 0412")
DUPLICATE = ("    x0_12_um: 412\n", "    x0_12_um: 412\n    x0_12_um: 500\n")


@pytest.mark.parametrize(
    "old, new, what", [OCTAL + ("YAML 1.1 number",), DUPLICATE + ("duplicate key",)], ids=["octal", "duplicate"]
)
def test_data_files_read_strictly_by_load_library_and_config_dir(tmp_path, capsys, old, new, what):
    d = data_dir(tmp_path, lambda t: t.replace(old, new, 1))
    exc = refusal(cradle.load_library, d)
    assert what in str(exc)
    assert main(["--config-dir", str(d), "cases"]) == 2
    assert what in capsys.readouterr().err
    # the workflow reads the same file the same way
    assert what in str(refusal(validate, {"data_dir": str(d)}))


@pytest.mark.parametrize(
    "text, what",
    [
        ("uncertainty:\n  u:\n    n_stokes: 020\n", "YAML 1.1 number (16)"),
        ("uncertainty:\n  u:\n    n_stokes: 20\n    n_stokes: 30\n", "duplicate key"),
    ],
)
def test_uncertainty_config_read_strictly(tmp_path, text, what):
    (tmp_path / "c.yaml").write_text(text)
    assert what in str(refusal(uncertainty_inputs, str(tmp_path / "c.yaml"), "u"))


@pytest.mark.parametrize("text, reads", [("0:0", "0:0"), ("1:2:x", "1:2:x"), ("0.5", 0.5), ("5.5e8", 5.5e8)])
def test_plain_scalars_that_are_no_yaml11_number_read_as_written(tmp_path, text, reads):
    (tmp_path / "f.yaml").write_text(f"a: {text}\n")
    assert load_yaml_strict(tmp_path / "f.yaml") == {"a": reads}


@pytest.mark.parametrize(
    "text, what", [("08", "text in YAML 1.1; YAML 1.2 reads 8"), ("00", "(0)"), ("1:30", "(90)"), ("0b101", "(5)")]
)
def test_ambiguous_plain_scalars_refused(tmp_path, text, what):
    (tmp_path / "f.yaml").write_text(f"a: {text}\n")
    exc = refusal(load_yaml_strict, tmp_path / "f.yaml")
    assert exc.key == "a" and what in str(exc)


# --------------------------------------------------------------------------- uncertainty --config (4)


def test_uncertainty_config_reads_inline_library(tmp_path):
    (tmp_path / "c.yaml").write_text(
        "oils:\n  thin: {viscosity_cP: 100, density_kg_m3: 960}\n"
        "cases:\n  three_body:\n    mine: {material: chrome_steel_52100, oil: thin, x0_12_um: 50, x0_23_um: 50,"
        " x_excess_23_um: 60}\n"
        "uncertainty:\n  u:\n    cases: [mine]\n    inputs:\n      x0_23_um: {lower: roughness, plus: 5}\n"
    )
    study, entry, raw = uncertainty_inputs(str(tmp_path / "c.yaml"), "u")
    assert [c.name for c in study.cases] == ["mine"]
    assert study.cases[0].oil.viscosity == pytest.approx(0.1)  # 100 cP, not the packaged 12000 cP
    assert raw["oils"]["thin"]["viscosity_cP"] == 100  # and it is what the dataset records


def test_uncertainty_config_data_dir_is_read(tmp_path):
    d = data_dir(tmp_path, lambda t: t.replace("viscosity_cP: 12000", "viscosity_cP: 11000"), "oils.yaml")
    (tmp_path / "c.yaml").write_text(f"data_dir: {d}\nuncertainty:\n  u:\n    cases: [hmu_cs_tk]\n")
    study, _, _ = uncertainty_inputs(str(tmp_path / "c.yaml"), "u")
    assert study.cases[0].oil.viscosity == pytest.approx(11.0)


def test_uncertainty_config_warns_of_ignored_sections(tmp_path, caplog):
    (tmp_path / "c.yaml").write_text("figures: {}\nuncertainty:\n  u:\n    cases: [hmu_cs_tk]\n")
    uncertainty_inputs(str(tmp_path / "c.yaml"), "u")
    assert "ignored: figures" in caplog.text


def test_uncertainty_config_refuses_unknown_sections(tmp_path):
    (tmp_path / "c.yaml").write_text("uncertanity: {}\n")
    assert refusal(uncertainty_inputs, str(tmp_path / "c.yaml"), "u").key == "uncertanity"


def test_config_dir_before_uncertainty_is_honoured(tmp_path, capsys):
    assert main(["--config-dir", str(tmp_path / "none"), "uncertainty"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("cradle: error: --config-dir:") and "materials.yaml" in err
    d = data_dir(tmp_path, lambda t: t.replace("viscosity_cP: 12000", "viscosity_cP: 11000"), "oils.yaml")
    study, _, _ = uncertainty_inputs(None, "default", str(d))
    assert {c.oil.viscosity for c in study.cases if c.oil.name == "silicone_12000cP"} == {11.0}


# --------------------------------------------------------------------------- speeds (6, 17, 19)


@pytest.mark.parametrize("v", [5e-324, 2e-323, 1e-320])
def test_subnormal_stokes_speeds_refused_by_api_cli_and_workflow(capsys, v):
    for case in (LMU, TWO):
        assert refusal(cradle.collide, case, "current", [v]).key == "velocities"
    assert refusal(cradle.collide, TWO, "current", [v], solver="ode").key == "velocities"
    assert main(["collide", "--case", "lmu_cs_tn", "--velocity", repr(v)]) == 2
    assert capsys.readouterr().err.startswith("cradle: error: --velocity:")
    cfg = workflow_config(studies={"s": {"cases": ["lmu_cs_tn"], "models": ["current"], "velocity_m_s": [v]}})
    assert refusal(validate, cfg).key.startswith("studies.s")


@pytest.mark.parametrize("v", [VELOCITY_MAX * (1 + 1e-15), 1e308])
def test_speed_upper_bound_same_everywhere(capsys, v):
    assert refusal(cradle.collide, LMU, "current", [v]).key == "velocities"
    assert main(["collide", "--case", "lmu_cs_tn", "--velocity", repr(v), "--json"]) == 2
    out = capsys.readouterr()
    assert out.out == "" and out.err.startswith("cradle: error: --velocity:")
    cfg = workflow_config(studies={"s": {"cases": ["lmu_cs_tn"], "models": ["current"], "velocity_m_s": [v]}})
    assert refusal(validate, cfg).key == "studies.s.velocity_m_s[0]"
    # the bound itself is accepted at every door
    assert cradle.collide(LMU, "current", [VELOCITY_MAX]).velocity[0] == VELOCITY_MAX


def test_p_gt_bound_same_everywhere(capsys):
    assert main(["collide", "--case", "lmu_cs_tn", "--velocity", "0.5", "--p-gt", "1e300"]) == 2
    assert capsys.readouterr().err.startswith("cradle: error: --p-gt:")
    assert main(["critical", "--case", "lmu_cs_tn", "--p-gt", "1e300"]) == 2
    assert refusal(cradle.collide, LMU, "current", [0.5], p_gt=1e300).key == "p_gt"
    cfg = workflow_config(
        studies={"s": {"cases": ["lmu_cs_tn"], "models": ["current"], "velocity_m_s": [0.5], "p_gt_Pa": [1e300]}}
    )
    assert refusal(validate, cfg).key == "studies.s.p_gt_Pa[0]"
    assert cradle.collide(LMU, "current", [0.5], p_gt=P_GT_MAX).outcome.size == 1


def test_p_gt_array_of_another_length_refused():
    exc = refusal(cradle.collide, LMU, "current", [0.5, 0.6], p_gt=[5e8, 6e8, 7e8])
    assert exc.key == "p_gt" and "3 values" in str(exc)
    per_lane = cradle.collide(LMU, "current", [0.5, 0.6], p_gt=[5e8, 6e8])
    assert per_lane.outcome.size == 2


# --------------------------------------------------------------------------- types (8, 19)


@pytest.mark.parametrize(
    "velocities, why",
    [
        (np.array([0.5 + 0.1j]), "complex"),
        (np.array([0.5 + 0j]), "complex"),
        (np.ma.array([0.5, 0.6], mask=[False, True]), "masked"),
        (True, "boolean"),
        ([0.5, True], "boolean"),
        (np.array([True]), "booleans"),
        (datetime.timedelta(seconds=1), "duration"),
        (np.array([1], dtype="m8[s]"), "durations"),
        ("0.5", "text"),
    ],
)
def test_api_refuses_non_real_speeds(velocities, why):
    exc = refusal(cradle.collide, LMU, "current", velocities)
    assert exc.key == "velocities" and why in str(exc)


@pytest.mark.parametrize(
    "kwargs, key",
    [
        (dict(max_collisions=2.5), "max_collisions"),
        (dict(max_collisions=True), "max_collisions"),
        (dict(max_collisions=np.timedelta64(500, "s")), "max_collisions"),  # NumPy counts it an integer
        (dict(cascade_shortcut="no"), "cascade_shortcut"),
        (dict(cascade_shortcut=0), "cascade_shortcut"),
        (dict(continuous_gaps="yes"), "continuous_gaps"),
        (dict(options="fast"), "options"),
        (dict(options=ODEOptions()), "options"),
        (dict(p_gt=True), "p_gt"),
        (dict(p_gt=5.5e8 + 0j), "p_gt"),
    ],
)
def test_api_refuses_options_of_the_wrong_type(kwargs, key):
    assert refusal(cradle.collide, LMU, "current", [0.5], **kwargs).key == key


def test_api_refuses_options_of_another_solver():
    assert refusal(cradle.collide, TWO, "current", [0.5], options="fast").key == "options"
    assert refusal(cradle.collide, TWO, "current", [0.5], solver="ode", options="fast").key == "options"


def test_numpy_integers_and_floats_are_numbers():
    a = cradle.collide(LMU, "current", np.float32(0.5), max_collisions=np.int64(500))
    b = cradle.collide(LMU, "current", [0.5], max_collisions=500)
    assert a.outcome[0] == b.outcome[0] and a.e_w23[0] == pytest.approx(b.e_w23[0], rel=1e-6)


# --------------------------------------------------------------------------- grids, names (10, 11)


def test_velocity_grid_of_non_distinct_points_refused():
    cfg = workflow_config(
        studies={
            "s": {
                "cases": ["lmu_cs_tn"],
                "models": ["current"],
                "velocity_m_s": {"min": 1.0, "max": 1.0000000000000002, "count": 5, "spacing": "linear"},
            }
        }
    )
    exc = refusal(validate, cfg)
    assert exc.key == "studies.s.velocity_m_s.count" and "not distinct" in str(exc)


def test_nul_in_a_label_refused_in_data_files_and_inline(tmp_path):
    d = data_dir(tmp_path, lambda t: t.replace('label: "hµ_cs_tk"', 'label: "h\\0mu"', 1))
    exc = refusal(cradle.load_library, d)
    assert exc.key == "cases.three_body.hmu_cs_tk.label" and "control character" in str(exc)
    cfg = workflow_config(oils={"silicone_12000cP": {"label": "a\nb"}})
    assert refusal(validate, cfg).key == "oils.silicone_12000cP.label"


@pytest.mark.parametrize("section", ["work_precision", "regime_maps"])
def test_named_sections_take_no_rule_or_figure_name(section):
    base = load_yaml_strict(REPO / "config/config.yaml")
    entry = next(iter(base[section].values()))
    for name in ("all", "fig10", "bad\n", "a b"):
        cfg = dict(base, **{section: {name: entry}})
        assert refusal(validate, cfg, base_dir=REPO).key == f"{section}.{name}"


def test_rule_names_are_the_workflow_rules():
    import re

    found = set()
    for f in [REPO / "Snakefile", *(REPO / "workflow").rglob("*.smk")]:
        found |= set(re.findall(r"^\s*rule (\w+):", f.read_text(), re.M))
    assert found == set(RULE_NAMES)


# --------------------------------------------------------------------------- size guard (13)


def test_uncertainty_samples_times_inputs_refused_before_work():
    inputs = {k: {"relative": 0.1, "samples": 1000} for k in ("dry_restitution", "viscosity_cP", "x0_12_um")}
    inputs["p_gt_Pa"] = {"lower": 4e8, "upper": 7e8, "samples": 1000}
    cfg = workflow_config(uncertainty={"u": {"cases": ["lmu_cs_tn"], "inputs": inputs}})
    exc = refusal(validate, cfg)
    assert exc.key == "uncertainty.u.inputs" and "limits.max_lanes" in str(exc)


def test_calibration_grid_refused_before_work():
    exc = refusal(validate, workflow_config(calibration={"x0_23_um": {"step": 1e-9}}))
    assert exc.key == "calibration.x0_23_um.step" and "limits.max_lanes" in str(exc)


def test_work_precision_repeats_refused_before_work():
    exc = refusal(validate, workflow_config(work_precision={"wp": {"repeats": 10**9}}))
    assert exc.key == "work_precision.wp.repeats"
    assert (
        refusal(validate, workflow_config(work_precision={"wp": {"repeats": 2.5}})).key == "work_precision.wp.repeats"
    )


def test_the_default_config_fits_every_size_guard():
    cfg = validate(load_yaml_strict(REPO / "config/config.yaml"), base_dir=REPO)
    assert cfg.uncertainty and cfg.calibration is not None and cfg.work_precision


# --------------------------------------------------------------------------- figures (15)


def test_figure_study_lacking_a_drawn_case_refused():
    base = load_yaml_strict(REPO / "config/config.yaml")
    study = dict(base["studies"]["fig_threebody"])
    study["cases"] = [c for c in study["cases"] if c != "lmu_cs_tk"]
    cfg = dict(base, studies=dict(base["studies"], fig_threebody=study))
    exc = refusal(validate, cfg, base_dir=REPO)
    assert exc.key == "figures.threebody_study" and "'lmu_cs_tk'" in str(exc) and "fig10" in str(exc)


# --------------------------------------------------------------------------- files (16)


def test_data_file_that_is_a_directory_refused(tmp_path):
    (tmp_path / "dir").mkdir()
    exc = refusal(validate, workflow_config(materials_file=str(tmp_path / "dir")))
    assert exc.key == "materials_file" and "directory" in str(exc)
    assert refusal(cradle.load_library, materials_file=tmp_path / "dir").key == "materials_file"


def test_data_file_not_utf8_refused(tmp_path):
    d = data_dir(tmp_path)
    (d / "oils.yaml").write_bytes((d / "oils.yaml").read_bytes() + "# \xe9\n".encode("latin-1"))
    exc = refusal(cradle.load_library, d)
    assert exc.key == "config_dir" and "UTF-8" in str(exc)
    assert refusal(validate, {"data_dir": str(d)}).key == "data_dir"


# --------------------------------------------------------------------------- command line (18)


def test_json_row_is_strict_json():
    row = json_row({"velocity": 1.0, "e_w": float("nan"), "stokes": float("inf"), "status": "ok"})
    text = json.dumps(row, allow_nan=False)
    back = json.loads(text)
    assert back["e_w"] is None and back["stokes"] is None
    assert back["status"] == "nonfinite" and back["nonfinite"] == {"e_w": "nan", "stokes": "inf"}


def test_collide_json_output_parses(capsys):
    assert main(["collide", "--case", "lmu_cs_tn", "--velocity", "0.5", "1000", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["velocity"] for r in rows] == [0.5, 1000.0]


def _cradle(args, **kw):
    env = dict(os.environ, PYTHONPATH=str(REPO))
    return subprocess.run([sys.executable, "-m", "cradle", *args], env=env, capture_output=True, **kw)


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_full_disk_is_a_one_line_error():
    with open("/dev/full", "w") as full:
        proc = subprocess.run(
            [sys.executable, "-m", "cradle", "collide", "--case", "lmu_cs_tn", "--velocity", "0.5"],
            env=dict(os.environ, PYTHONPATH=str(REPO)),
            stdout=full,
            stderr=subprocess.PIPE,
        )
    err = proc.stderr.decode()
    assert proc.returncode == 74
    assert err.count("\n") == 1 and "No space left on device" in err and "Traceback" not in err


def test_broken_pipe_ends_quietly():
    speeds = [str(0.1 + 0.001 * i) for i in range(3000)]
    proc = subprocess.Popen(
        [sys.executable, "-m", "cradle", "collide", "--case", "lmu_cs_tn", "--velocity", *speeds],
        env=dict(os.environ, PYTHONPATH=str(REPO)),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    proc.stdout.read(10)
    proc.stdout.close()  # the reader goes away, as `| head -c 10` does
    err = proc.stderr.read().decode()
    assert proc.wait() == 141
    assert err == ""


def test_a_misspelled_section_is_refused_by_the_one_validator():
    cfg = dict(load_yaml_strict(REPO / "config/config.yaml"))
    validate(cfg, base_dir=REPO)  # the shipped config passes
    cfg["figurs"] = cfg.pop("figures")
    assert refusal(validate, cfg, base_dir=REPO).key == "figurs"

"""The solver registry is the one place that knows solvers by name: callers ask an entry for its
capabilities, and a solver registered from outside plugs into every door unchanged."""

import ast
import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

import cradle
from cradle.analysis.transitions import critical_stokes
from cradle.config.study import load_studies
from cradle.errors import CradleInputError
from cradle.physics import models as physics_models
from cradle.runner.study import run_part
from cradle.solvers import registry
from cradle.solvers.compiled.groups import GROUP_FILES
from cradle.solvers.registry import SOLVERS, SolverEntry, get_solver, kernel_groups_of, register_solver

ROOT = Path(__file__).resolve().parents[2]
REGISTRY = ROOT / "cradle" / "solvers" / "registry.py"


def _literals(node: ast.AST) -> list[str]:
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return [node.value]
    if isinstance(node, (ast.Tuple, ast.List, ast.Set)):
        return [v for e in node.elts for v in _literals(e)]
    return []


def solver_name_checks(path: Path) -> list[str]:
    """Comparisons of something named like a solver with a registered solver's name."""
    tree = ast.parse(path.read_text())
    out = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Compare):
            continue
        operands = [node.left, *node.comparators]
        names = [v for o in operands for v in _literals(o)]
        others = [ast.unparse(o) for o in operands if not _literals(o)]
        if any(n in SOLVERS for n in names) and any(re.search(r"solver", t) for t in others):
            out.append(f"{path.relative_to(ROOT)}:{node.lineno}: {ast.unparse(node)}")
    return out


RULE_CHECK = re.compile(r"solver\w*\s*(==|!=|\bin\b|\bnot in\b)\s*[(\[\"']")


def test_no_solver_is_tested_by_name_outside_the_registry():
    found = []
    for path in sorted((ROOT / "cradle").rglob("*.py")) + sorted((ROOT / "workflow").rglob("*.py")):
        if path != REGISTRY:
            found += solver_name_checks(path)
    for path in sorted((ROOT / "workflow").rglob("*.smk")) + [ROOT / "Snakefile"]:
        for i, line in enumerate(path.read_text().splitlines(), 1):
            if RULE_CHECK.search(line):
                found.append(f"{path.relative_to(ROOT)}:{i}: {line.strip()}")
    assert found == []


def test_the_check_counter_finds_a_check(tmp_path):
    """The counter above is no test that cannot fail: it finds the forms it forbids."""
    src = tmp_path / "m.py"
    src.write_text(
        'def f(model, s):\n    if model.solver == "ehd":\n        pass\n    return s.solver in ("ode", "closed_form")\n'
    )
    global ROOT
    root, ROOT = ROOT, tmp_path
    try:
        assert len(solver_name_checks(src)) == 2
    finally:
        ROOT = root
    assert RULE_CHECK.search('    if study.solver == "ehd":')


def test_every_entry_declares_what_callers_ask():
    for name, entry in SOLVERS.items():
        assert entry.name == name
        assert entry.lane_seconds > 0
        assert set(entry.groups()) <= set(GROUP_FILES)
        if entry.options is not None:
            kind = entry.options_type
            assert dataclasses.is_dataclass(kind) and kind.__dataclass_params__.frozen, name
            kind()  # the defaults are valid
        for method in entry.accepted_methods:
            assert isinstance(method, str)
        if entry.three_body_evaluator is not None:
            assert entry.solves_three_body
    assert [n for n, e in SOLVERS.items() if e.exact] == ["closed_form"]
    assert [n for n, e in SOLVERS.items() if e.grid_discretised] == ["ehd", "ehd-pv"]
    for name, entry in SOLVERS.items():  # the grid study refines through the options
        if entry.grid_discretised:
            opts = entry.options_type()
            assert opts.with_radial_cells(2 * opts.radial_cells).radial_cells == 2 * opts.radial_cells, name


def test_an_entry_refuses_options_of_another_solver():
    ode = get_solver("ode")
    assert ode.check_options(None) is None
    assert ode.check_options(ode.options_type()) == ode.options_type()
    with pytest.raises(CradleInputError, match="solver 'ode' takes ODEOptions, got SimultaneousOptions"):
        ode.check_options(get_solver("simultaneous").options_type())
    with pytest.raises(CradleInputError, match="solver 'closed_form' takes no options"):
        get_solver("closed_form").check_options(ode.options_type())


def test_a_bad_entry_is_refused():
    with pytest.raises(CradleInputError, match="solves neither"):
        SolverEntry("nothing", "no functions")
    with pytest.raises(CradleInputError, match="must be 'module:name'"):
        SolverEntry("bad", "bad target", two_body="cradle.solvers.closed_form.solver.solve_closed_form")
    with pytest.raises(CradleInputError, match="lane_seconds: solver 'free'"):
        SolverEntry("free", "costs nothing", two_body="m:f", lane_seconds=0.0)
    with pytest.raises(CradleInputError, match="registered already"):
        register_solver(SOLVERS["ode"])


@pytest.fixture
def exact_copy(monkeypatch):
    """A new exact solver (the closed form under another name) and a model that runs on it,
    registered the way a plug-in registers them: no file of the package edited."""
    cf = SOLVERS["closed_form"]
    entry = SolverEntry(
        "exact_copy",
        "the closed form, registered as a plug-in",
        two_body=cf.two_body,
        three_body=cf.three_body,
        series=cf.series,
        exact=True,
        kernel_groups=("closed_form",),
        lane_seconds=3e-5,
    )
    monkeypatch.setattr(registry, "SOLVERS", dict(SOLVERS))
    register_solver(entry)
    model = dataclasses.replace(
        physics_models.MODELS["current"], name="current_copy", solver="exact_copy", solvers=("exact_copy",)
    )
    monkeypatch.setitem(physics_models.MODELS, "current_copy", model)
    return entry


def test_a_registered_solver_plugs_into_the_api(exact_copy):
    lib = cradle.load_library()
    v = np.array([0.3, 1.0, 3.0])
    for case in ("hmu_cs_tk", "tb_hmu_ss"):
        got = cradle.collide(lib.case(case), "current_copy", v)
        ref = cradle.collide(lib.case(case), "current", v)
        e_w = ("e_w12", "e_w23") if case == "hmu_cs_tk" else ("e_w",)
        for name in e_w:
            np.testing.assert_array_equal(getattr(got, name), getattr(ref, name))
    assert kernel_groups_of(["exact_copy"]) == ["closed_form"]
    a = critical_stokes(lib.case("hmu_cs_tk"), "current_copy", n_grid=60)
    b = critical_stokes(lib.case("hmu_cs_tk"), "current", n_grid=60)
    assert (a["st_c12"], a["st_c23"]) == (b["st_c12"], b["st_c23"])


def test_a_registered_solver_plugs_into_a_study(exact_copy):
    studies = load_studies(
        {
            "data_dir": "config",
            "studies": {
                "copy": {"cases": ["hmu_cs_tk"], "models": ["current_copy"], "velocity_m_s": {"values": [0.5, 2.0]}},
                "ref": {"cases": ["hmu_cs_tk"], "models": ["current"], "velocity_m_s": {"values": [0.5, 2.0]}},
            },
        },
        base_dir=str(ROOT),
    )
    assert studies["copy"].estimated_cpu_s == pytest.approx(2 * exact_copy.lane_seconds)
    got, _ = run_part(studies["copy"].job_spec("hmu_cs_tk", 0, 0))
    ref, _ = run_part(studies["ref"].job_spec("hmu_cs_tk", 0, 0))
    for name in ("e_w12", "e_w23", "outcome", "marginal"):
        np.testing.assert_array_equal(got[name].values, ref[name].values)


def test_one_method_vocabulary():
    """Compiled methods are named compiled_*; every other name is one of scipy's solve_ivp methods."""
    from scipy.integrate._ivp.ivp import METHODS as SCIPY_METHODS

    for entry in SOLVERS.values():
        for method in entry.accepted_methods:
            assert method.startswith("compiled_") or method in SCIPY_METHODS, (entry.name, method)
        for method, _ in entry.method_kernel_groups:
            assert method.startswith("compiled_") and method in entry.accepted_methods, (entry.name, method)


def test_a_former_method_spelling_names_the_new_one():
    from cradle.solvers.ehd.collision import EHDSettings
    from cradle.solvers.ode.solver import ODEOptions

    with pytest.raises(CradleInputError, match="'DOPRI5' is now spelled 'compiled_dopri5'"):
        ODEOptions(method="DOPRI5")
    with pytest.raises(ValueError, match="EHDSettings.method = 'scipy_BDF': is now spelled 'BDF'"):
        EHDSettings(method="scipy_BDF")
    with pytest.raises(CradleInputError, match="studies.s.ode.method: 'DOPRI5' is now spelled 'compiled_dopri5'"):
        load_studies(
            {
                "data_dir": "config",
                "studies": {
                    "s": {
                        "cases": ["hmu_cs_tk"],
                        "models": ["current"],
                        "solver": "ode",
                        "ode": {"method": "DOPRI5"},
                        "velocity_m_s": {"values": [1.0]},
                    }
                },
            },
            base_dir=str(ROOT),
        )
    assert EHDSettings().method == "compiled_bdf"

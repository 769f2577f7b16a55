"""Command line and API edges: undecided critical St exits non-zero, options that do not apply
are refused, bad collide arguments are CradleInputError."""

import numpy as np
import pytest

import cradle
from cradle.cli import main

HK = cradle.load_library().case("hmu_cs_tk")


def test_critical_below_the_default_range_prints_the_true_value(capsys):
    assert main(["critical", "--case", "hmu_cs_tk", "--p-gt", "101326"]) == 0
    out = capsys.readouterr().out
    st12 = float(out.split("St_c,1-2 = ")[1].split()[0])
    assert st12 < 1e-2  # below the default range's lower end, 0.01, which was printed before
    ref = cradle.analysis.transitions.critical_stokes(HK, "current", 101326.0, st_range=(st12 / 3, st12 * 3))
    assert st12 == pytest.approx(ref["st_c12"], rel=1e-8)


def test_critical_never_prints_nan_with_status_0(capsys, monkeypatch):
    import cradle.cli as cli

    real = cli.critical_stokes
    monkeypatch.setattr(cli, "critical_stokes", lambda *a, **k: real(*a, **k, st_limits=(1e-2, 1e3)))
    rc = main(["critical", "--case", "hmu_cs_tk", "--model", "ennis1991"])
    out = capsys.readouterr().out
    assert "nan" not in out.lower()
    assert "above the searched range" in out and rc == 1


@pytest.mark.parametrize(
    "argv, key",
    [
        (["--rtol", "1e-3"], "--rtol"),
        (["--method", "LSODA"], "--method"),
        (["--solver", "ode", "--method", "nosuch"], "--method"),
        (["--solver", "ode", "--rtol", "2"], "--rtol"),
        (["--solver", "ode", "--rtol", "nan"], "--rtol"),
    ],
)
def test_collide_options_that_do_not_apply_are_refused(capsys, argv, key):
    assert main(["collide", "--case", "hmu_cs_tk", "--velocity", "1", *argv]) == 2
    assert capsys.readouterr().err.startswith(f"cradle: error: {key}:")


@pytest.mark.parametrize(
    "kwargs, key",
    [
        (dict(model="current", velocities=np.ones((2, 2))), "velocities"),
        (dict(model=42, velocities=[1.0]), "model"),
        (dict(model=None, velocities=[1.0]), "model"),
        (dict(model="current", velocities=["fast"]), "velocities"),
        (dict(model="current", velocities=[]), "velocities"),
        (dict(model="current", velocities=[np.inf]), "velocities"),
    ],
)
def test_collide_bad_arguments_are_input_errors(kwargs, key):
    with pytest.raises(cradle.CradleInputError) as exc:
        cradle.collide(HK, **kwargs)
    assert exc.value.key == key


def test_ode_options_refuse_non_finite_values():
    for kw in (dict(t_max=float("inf")), dict(atol=-1.0), dict(rtol="1e-3"), dict(jacobian="yes")):
        with pytest.raises(cradle.CradleInputError):
            cradle.ODEOptions(**kw)

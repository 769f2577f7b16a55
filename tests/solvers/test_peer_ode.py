"""The peer integrators (SUNDIALS CVODE by scikit-sundae, LSODA compiled by numbalsoda) as ODE
methods of the two-body collision: the closed form's outcome, criterion and e_w, the events at
the closed form's gaps, the time limit reported; and their handling where a package is absent."""

import numpy as np
import pytest

import cradle
from cradle.analysis.workprecision import WorkPrecisionSpec, pair_critical_stokes, run_work_precision
from cradle.errors import CradleInputError
from cradle.io.analysis_datasets import dataset_from_parts
from cradle.physics.models import build_pairs, criteria_for, get_model
from cradle.solvers.base import STATUS_CODE
from cradle.solvers.ode import solver as ode_module
from cradle.solvers.ode.solver import ODEOptions
from cradle.solvers.registry import solve_pair

LIB = cradle.load_library()
MODEL = get_model("current")
PACKAGE = {"cvode_bdf": "sksundae", "cvode_adams": "sksundae", "numbalsoda_lsoda": "numbalsoda"}


def _pairs():
    out = []
    for name in ("lmu_cs_tn", "hmu_cs_tk"):
        for pair in build_pairs(LIB.case(name), MODEL):
            crit = criteria_for(pair, MODEL, 5.5e8)
            out.append((pair, crit, pair_critical_stokes(pair, crit)))
    return out


@pytest.mark.parametrize("method", ["cvode_bdf", "cvode_adams", "numbalsoda_lsoda"])
def test_peer_matches_the_closed_form(method):
    pytest.importorskip(PACKAGE[method])
    for pair, crit, st_c in _pairs():
        # agglomerated far below, just below and above St_c, rebounding far above
        v = np.array([0.3, 0.99, 1.01, 3.0, 30.0]) * st_c * pair.stokes_velocity
        ref = solve_pair(pair, crit, v)
        res = solve_pair(pair, crit, v, solver="ode", options=ODEOptions(method=method, rtol=1e-9))
        assert np.all(res.status == STATUS_CODE["ok"]), res.messages
        np.testing.assert_array_equal(res.agglomerated, ref.agglomerated)
        np.testing.assert_array_equal(res.criterion, ref.criterion)
        np.testing.assert_allclose(res.e_w, ref.e_w, atol=2e-6)
        # the rebound event is located where the closed form's gap criterion holds
        reb = np.isfinite(ref.rebound_gap)
        np.testing.assert_allclose(res.rebound_gap[reb], ref.rebound_gap[reb], rtol=1e-5)
        assert np.all(res.nfev > 10)
        assert res.solver == f"ode:{method}"


@pytest.mark.parametrize("method", ["cvode_bdf", "numbalsoda_lsoda"])
def test_peer_error_falls_with_rtol(method):
    pytest.importorskip(PACKAGE[method])
    pair, crit, st_c = _pairs()[0]
    v = np.array([3.0]) * st_c * pair.stokes_velocity
    ref = solve_pair(pair, crit, v)
    err = [
        abs(solve_pair(pair, crit, v, solver="ode", options=ODEOptions(method=method, rtol=r)).e_w[0] - ref.e_w[0])
        for r in (1e-5, 1e-9)
    ]
    assert err[1] < err[0] / 30


@pytest.mark.parametrize("method", ["cvode_adams", "numbalsoda_lsoda"])
def test_peer_reports_the_time_limit(method):
    pytest.importorskip(PACKAGE[method])
    pair, crit, st_c = _pairs()[0]
    res = solve_pair(
        pair,
        crit,
        [0.3 * st_c * pair.stokes_velocity],
        solver="ode",
        options=ODEOptions(method=method, rtol=1e-8, t_max=1e-3),
    )
    assert res.status[0] == STATUS_CODE["time_limit"] and "time_limit" in res.messages[0]


def test_absent_peer_is_a_clear_error_and_an_optional_method_is_left_out(monkeypatch):
    monkeypatch.setattr(ode_module, "peer_installed", lambda m: False)
    import cradle.analysis.workprecision as wp

    monkeypatch.setattr(wp, "peer_installed", lambda m: False)
    with pytest.raises(CradleInputError, match=r"method.*'cvode_bdf'.*scikit-sundae.*not installed"):
        ODEOptions(method="cvode_bdf")
    with pytest.raises(CradleInputError, match="not installed.*optional_methods"):
        WorkPrecisionSpec(methods=("compiled_dopri5", "cvode_bdf"))
    spec = WorkPrecisionSpec(
        cases=("lmu_cs_tn",),
        stokes_factors=(3.0,),
        three_body_cases=(),
        methods=("compiled_dopri5",),
        optional_methods=("numbalsoda_lsoda",),
        rtols=(1e-6,),
        repeats=1,
    )
    ds = dataset_from_parts(run_work_precision(spec, library=LIB))
    assert list(ds.method.values) == ["compiled_dopri5"] and ds.attrs["methods_not_installed"] == "numbalsoda_lsoda"
    with pytest.raises(CradleInputError, match="optional_methods"):
        WorkPrecisionSpec(methods=("compiled_dopri5",), optional_methods=("RK45",))
    with pytest.raises(CradleInputError, match="optional_methods"):
        WorkPrecisionSpec(methods=("compiled_dopri5",), optional_methods=("Euler",))


def test_the_lsoda_peer_uses_numbalsodas_own_driver_without_its_eagerly_compiled_ones():
    """numbalsoda's package __init__ also imports its solve_ivp driver, compiled eagerly at
    import (seconds of CPU): the peer loads the LSODA driver module alone, the package's own file."""
    pytest.importorskip("numbalsoda")
    import importlib.util
    import subprocess
    import sys
    from pathlib import Path

    driver = Path(importlib.util.find_spec("numbalsoda").submodule_search_locations[0]) / "driver.py"
    code = (
        "import sys\n"
        "from cradle.solvers.ode import peer_lsoda\n"
        "assert 'numbalsoda.driver_solve_ivp' not in sys.modules and 'numbalsoda.driver_dop853' not in sys.modules\n"
        "print(peer_lsoda.lsoda.py_func.__code__.co_filename)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]
    assert Path(out.stdout.strip()).resolve() == driver.resolve()

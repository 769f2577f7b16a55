"""The machine-reference workload of cradle.machine_reference: the same workload as the tool the
performance targets were set with, so that both print the same figure on one machine."""

import ast
import inspect
import math
import os
from pathlib import Path

import pytest

ENV_AT_START = dict(os.environ)

from cradle import machine_reference as reference  # noqa: E402

#: the shared machine-reference tool, where this checkout sits beside it
SHARED_TOOL = Path(__file__).resolve().parents[4] / "shared" / "tools" / "machine_reference.py"


def test_workload_checksum():
    # The loop part in closed form: 1.5e6 = 7 * 214285 + 5, so sum(i % 7) = 214285 * 21 + (0+1+2+3+4).
    loop = 0.5 * (214_285 * 21 + 10)
    # exp(-x) and log(x) summed over 2e6 points of [0.1, 10]: the integrals times the density, to
    # the trapezoid rule's error; the LU part adds 20 solution entries of a diagonally dominant
    # system, each ~1/300.
    n, a, b = 2_000_000, 0.1, 10.0
    density = (n - 1) / (b - a)
    integrals = (math.exp(-a) - math.exp(-b)) + ((b * math.log(b) - b) - (a * math.log(a) - a))
    ends = 0.5 * (math.exp(-a) + math.exp(-b) + math.log(a) + math.log(b))
    expected = loop + density * integrals + ends
    s = reference.workload()
    assert s == pytest.approx(expected + 20 / 300, abs=0.02)
    # and the value the shared tool printed for this workload (numpy's pairwise sums are deterministic)
    assert s == pytest.approx(5130986.774683761, rel=1e-12)


def _function_source(tree: ast.Module, name: str) -> str:
    node = next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == name)
    return ast.dump(node)


@pytest.mark.skipif(not SHARED_TOOL.is_file(), reason="the shared machine-reference tool is not beside this checkout")
def test_same_workload_as_the_shared_tool():
    shared = ast.parse(SHARED_TOOL.read_text())
    ours = ast.parse(inspect.getsource(reference))
    for name in ("workload", "seconds"):
        assert _function_source(ours, name) == _function_source(shared, name), name


def test_measure_runs_the_workload_in_a_fresh_interpreter():
    # importing the module changed no thread setting of this process (numba reads OMP_NUM_THREADS)
    assert all(os.environ.get(k) == ENV_AT_START.get(k) for k in reference.ONE_THREAD)
    t = reference.measure()
    assert 0.01 < t < 30.0
    assert reference.on_reference_machine(2.0, 2 * reference.REFERENCE_MACHINE_S) == pytest.approx(1.0)

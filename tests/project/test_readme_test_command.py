"""The README's test command is what CI runs, verbatim, and the fast/slow split covers the suite."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _readme_test_command() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    m = re.search(r"The tests[^\n]*\n(?:[^\n]*\n)*?```bash\n([^\n]+)\n```", text)
    assert m, "README: no 'The tests' code block"
    return m.group(1)


def test_ci_runs_the_readme_test_command_verbatim():
    command = _readme_test_command()
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    i = ci.index("# the README's test command, verbatim")
    assert ci[i + 1] == command


def test_the_readme_runs_the_fast_tests_in_parallel_and_ci_runs_the_slow_ones():
    command = _readme_test_command()
    assert '-m "not slow"' in command and "-n 2" in command
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert "python -m pytest -q -m slow" in ci  # the rest of the suite, in a step of its own
    pyproject = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    test_extra = re.search(r"^test = \[(.*)\]$", pyproject, re.M).group(1)
    assert '"pytest-xdist' in test_extra  # -n needs it
    lock = (ROOT / "requirements" / "lock.txt").read_text(encoding="utf-8")
    assert re.search(r"^pytest-xdist==\S+$", lock, re.M)

"""Every variable's CF metadata (``units``, ``long_name``, ``standard_name``) is written in one
table, :mod:`cradle.io.variables` (its chain datasets' part in :mod:`cradle.io.variables_chains`,
re-exported by it: one module would pass the length cap); a Dataset builder elsewhere takes its
attributes from there.

The scan (AST, so strings and comments do not count) finds the three ways an attribute is written
inline: a dict literal with one of the keys, ``dict(..., long_name=...)`` and
``<...>.attrs["units"] = ...``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "cradle"
KEYS = {"units", "long_name", "standard_name"}
#: the one table, in two modules
TABLE = ("io/variables.py", "io/variables_chains.py")

#: modules that still describe their variables inline (none now; the list only shrinks)
ALLOWED: set[str] = set()


def inline_metadata(source: str) -> list[tuple[int, str]]:
    """(line, key) of every place ``source`` writes one of :data:`KEYS` as an attribute."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Dict):
            found += [(k.lineno, k.value) for k in node.keys if isinstance(k, ast.Constant) and k.value in KEYS]
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "dict":
            found += [(node.lineno, kw.arg) for kw in node.keywords if kw.arg in KEYS]
        elif isinstance(node, ast.Assign | ast.AugAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            for t in targets:
                if (
                    isinstance(t, ast.Subscript)
                    and isinstance(t.value, ast.Attribute)
                    and t.value.attr == "attrs"
                    and isinstance(t.slice, ast.Constant)
                    and t.slice.value in KEYS
                ):
                    found.append((node.lineno, t.slice.value))
    return sorted(found)


def _modules() -> list[str]:
    return sorted(p.relative_to(PACKAGE).as_posix() for p in PACKAGE.rglob("*.py"))


@pytest.mark.parametrize("module", _modules())
def test_no_module_but_the_table_writes_variable_metadata(module):
    if module in TABLE or module in ALLOWED:
        return
    found = inline_metadata((PACKAGE / module).read_text())
    assert not found, f"cradle/{module} writes CF metadata inline (take it from cradle.io.variables): {found}"


def test_the_scan_finds_each_inline_form_and_the_table_is_seen():
    src = 'a = {"units": "m"}\nb = dict(flag, long_name="x")\nds.x.attrs["standard_name"] = "y"\nc = {"title": 1}\n'
    assert inline_metadata(src) == [(1, "units"), (2, "long_name"), (3, "standard_name")]
    # the table itself is what the scan would find everywhere else
    assert all(len(inline_metadata((PACKAGE / table).read_text())) > 30 for table in TABLE)
    assert sum(len(inline_metadata((PACKAGE / table).read_text())) for table in TABLE) > 100


def stale_allowances(allowed) -> list[str]:
    """The modules of ``allowed`` that do not need their place: missing, or writing no metadata inline."""
    return sorted(m for m in allowed if not (PACKAGE / m).is_file() or not inline_metadata((PACKAGE / m).read_text()))


def test_allow_list_names_only_modules_that_still_need_it():
    """An allowed module that no longer writes metadata inline leaves the list."""
    assert stale_allowances(ALLOWED) == [], "remove these from ALLOWED"


def test_a_clean_or_missing_module_is_a_stale_allowance():
    # the table writes metadata inline, the piezoviscous report modules no longer do
    clean = ["report/piezoviscous.py", "report/piezoviscous_alpha.py"]
    assert stale_allowances({*TABLE, *clean, "no/such_module.py"}) == ["no/such_module.py", *clean]
    assert stale_allowances(set(TABLE)) == []

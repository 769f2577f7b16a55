"""numba's disk cache keyed on a kernel group's sources (cradle.solvers.compiled.cache).

The premise: numba stamps a cached function with its own file only, so a kernel calling a kernel
of another file keeps running the old machine code after that file changes. A group of files
shares one stamp; an edit anywhere in the group recompiles all of it.
"""

import importlib
import os
import subprocess
import sys
from pathlib import Path

import pytest

from cradle.solvers.compiled import cache as cc

BASE = "from numba import njit\n\n\n@njit(cache=True)\ndef base():\n    return {value}\n"
TOP = (
    "from numba import njit\n\nfrom {pkg}.base import base\n\n\n"
    "@njit(cache=True)\ndef top():\n    return base() + 1.0\n"
)


def _make_package(root: Path, name: str, grouped: bool) -> None:
    pkg = root / name
    pkg.mkdir()
    init = "from cradle.solvers.compiled.cache import package_group\n\npackage_group(__file__)\n" if grouped else ""
    (pkg / "__init__.py").write_text(init)
    (pkg / "base.py").write_text(BASE.format(value="1.0"))
    (pkg / "top.py").write_text(TOP.format(pkg=name))


def _run_top(root: Path, name: str, cache_home: Path | None = None) -> float:
    return _run_top_stats(root, name, cache_home)[0]


def _run_top_stats(root: Path, name: str, cache_home: Path | None = None) -> tuple[float, int, int]:
    """top() in a fresh process, and its cache hits and misses; the user-wide cache directory
    is ``cache_home`` (default: a folder beside the package, so tests never share one)."""
    code = (
        f"import sys; sys.path.insert(0, {str(root)!r}); from {name}.top import top; v = top(); "
        "s = top.stats; print(v, sum(s.cache_hits.values()), sum(s.cache_misses.values()))"
    )
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_CACHE")}
    env["XDG_CACHE_HOME"] = str(cache_home or root / "user-cache")
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300, check=False
    )
    assert out.returncode == 0, out.stderr[-2000:]
    value, hits, misses = out.stdout.split()[-3:]
    return float(value), int(hits), int(misses)


def _edit_base(root: Path, name: str, value: str) -> None:
    path = root / name / "base.py"
    st = path.stat()
    path.write_text(BASE.format(value=value))  # same size: numba's own mtime/size check could miss it too
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))


def test_an_edit_to_a_called_file_recompiles_the_caller(tmp_path):
    _make_package(tmp_path, "grouped_kernels", grouped=True)
    assert _run_top(tmp_path, "grouped_kernels") == 2.0
    assert _run_top(tmp_path, "grouped_kernels") == 2.0  # from the cache
    # in the user-wide cache, in a folder named after the group's stamp, not beside the source
    assert list((tmp_path / "user-cache" / "numba").glob("cradle-*/top.top-*.nbi"))
    assert not list((tmp_path / "grouped_kernels").glob("__pycache__/*.nbi"))
    _edit_base(tmp_path, "grouped_kernels", "5.0")
    assert _run_top(tmp_path, "grouped_kernels") == 6.0


def test_without_a_group_numba_serves_the_stale_caller(tmp_path):
    """The reason for the group: plain numba keeps the caller's old compiled copy. If this starts
    failing, numba tracks dependencies itself and the group is no longer needed."""
    _make_package(tmp_path, "plain_kernels", grouped=False)
    assert _run_top(tmp_path, "plain_kernels") == 2.0
    _edit_base(tmp_path, "plain_kernels", "5.0")
    assert _run_top(tmp_path, "plain_kernels") == 2.0


def _make_dependent_package(root: Path, name: str) -> None:
    pkg = root / name
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "base.py").write_text(BASE.format(value="1.0"))
    (pkg / "top.py").write_text(
        "from cradle.solvers.compiled.cache import cache_with_dependencies\n\nfrom " + name + " import base as _b\n\n"
        "cache_with_dependencies(__file__, _b.__file__)\n\n" + TOP.format(pkg=name)
    )


def test_a_module_keyed_on_its_dependencies_recompiles_when_one_changes(tmp_path):
    _make_dependent_package(tmp_path, "dependent_kernels")
    assert _run_top(tmp_path, "dependent_kernels") == 2.0
    _edit_base(tmp_path, "dependent_kernels", "7.0")
    assert _run_top(tmp_path, "dependent_kernels") == 8.0


def test_simultaneous_model_modules_use_the_one_implementation():
    from cradle.solvers.compiled import linalg, roots
    from cradle.solvers.compiled.groups import GROUP_FILES
    from cradle.solvers.simultaneous import equations, events, integrator, lane

    assert lane.cache_with_dependencies is cc.cache_with_dependencies
    # the one shared LU, inlined: the per-step solves of the compiled lane and the contact matrices
    assert lane.lu_factor_inlined is linalg.lu_factor_inlined
    assert lane.lu_solve_into_inlined is linalg.lu_solve_into_inlined
    assert equations.lu_factor_inlined is linalg.lu_factor_inlined
    assert equations.lu_solve_into_inlined is linalg.lu_solve_into_inlined
    for mod in (events, integrator, lane):
        assert os.path.realpath(mod.__file__) in cc._GROUP_OF
        assert os.path.realpath(equations.__file__) in cc._GROUP_OF[os.path.realpath(mod.__file__)]
    # the lane's stamp covers the step helpers and the event logic it calls
    for mod in (events, integrator):
        assert os.path.realpath(mod.__file__) in cc._GROUP_OF[os.path.realpath(lane.__file__)]
    # the shared kernels they call are in their stamps: an edit there refreshes their cache
    for mod in (equations, events, integrator, lane):
        assert os.path.realpath(linalg.__file__) in cc._GROUP_OF[os.path.realpath(mod.__file__)]
    for mod in (events, integrator, lane):
        assert os.path.realpath(roots.__file__) in cc._GROUP_OF[os.path.realpath(mod.__file__)]
    # and the group's sources (the warm-up marker's stamp) name every compiled module
    names = {p.name for p in GROUP_FILES["simultaneous"]}
    assert {"equations.py", "integrator.py", "events.py", "lane.py"} <= names


def test_group_stamp_follows_every_file_and_not_their_order(tmp_path):
    a, b = tmp_path / "a.py", tmp_path / "b.py"
    a.write_text("x = 1\n")
    b.write_text("y = 2\n")
    s = cc.group_stamp([a, b])
    assert cc.group_stamp([b, a]) == s
    b.write_text("y = 3\n")
    assert cc.group_stamp([a, b]) != s
    b.write_text("y = 2\n")
    assert cc.group_stamp([a, b]) == s


def test_empty_group_is_refused():
    with pytest.raises(ValueError):
        cc.cache_as_group([])


def test_every_compiled_ehd_kernel_is_cached_under_its_group_stamp():
    from cradle.solvers.compiled import linalg as shared_linalg
    from cradle.solvers.compiled import roots as shared_roots
    from cradle.solvers.ehd import films as ehd_films

    pkg_dir = Path(ehd_films.__file__).parent
    assert set(ehd_films.KERNEL_FILES) == {os.path.realpath(p) for p in pkg_dir.glob("*.py")}
    # the films call the shared LU and root finder: their sources are in the films' stamp
    stamp = cc.group_stamp(ehd_films.KERNEL_FILES + (shared_linalg.__file__, shared_roots.__file__))
    seen = set()
    for module in sorted(pkg_dir.glob("*.py")):
        mod = importlib.import_module(f"cradle.solvers.ehd.films.{module.stem}")
        for name, obj in vars(mod).items():
            cache = getattr(obj, "_cache", None)
            if getattr(obj, "__module__", None) != mod.__name__ or not hasattr(cache, "_impl"):
                continue
            locator = cache._impl.locator
            assert getattr(type(locator), "_cradle_group_locator", False), f"{module.stem}.{name}"
            assert locator.get_source_stamp() == stamp
            seen.add(module.name)
    assert seen == {p.name for p in pkg_dir.glob("*.py")} - {"__init__.py"}


def test_two_checkouts_with_the_same_sources_share_one_compiled_copy(tmp_path):
    """A fresh clone elsewhere on the machine loads what another checkout compiled; a clone
    whose kernel differs compiles its own."""
    cache = tmp_path / "shared-cache"
    for where in ("clone_a", "clone_b", "clone_c"):
        (tmp_path / where).mkdir()
        _make_package(tmp_path / where, "kernels", grouped=True)
    _edit_base(tmp_path / "clone_c", "kernels", "3.0")
    assert _run_top_stats(tmp_path / "clone_a", "kernels", cache) == (2.0, 0, 1)  # compiled
    assert _run_top_stats(tmp_path / "clone_b", "kernels", cache) == (2.0, 1, 0)  # loaded
    assert _run_top_stats(tmp_path / "clone_c", "kernels", cache) == (4.0, 0, 1)  # its own


def test_unwritable_cache_directories_fall_back_to_the_source_folder(tmp_path):
    _make_package(tmp_path, "fallback_kernels", grouped=True)
    blocked = tmp_path / "blocked"
    blocked.write_text("a file, so no cache folder can be made under it")
    assert _run_top(tmp_path, "fallback_kernels", cache_home=blocked) == 2.0
    assert list((tmp_path / "fallback_kernels" / "__pycache__").glob("top.top-*.nbi"))

"""numba's disk cache keyed on the sources of a whole group of compiled modules.

numba checks a cached compiled function against the source of the file that defines it only.
A function that calls compiled functions of another file is compiled together with them, so
after that other file changes the cache would keep serving the old machine code. A *kernel
group* names the files whose compiled functions call each other; every function defined in one
of them is cached with a stamp that hashes the sources of all of them, so an edit to any file of
the group invalidates the cache of every function of the group.

A module that calls into others without being called back can instead key its own cache on
them with :func:`cache_with_dependencies`. Call either before the group's modules are imported (their ``@njit(cache=True)``
decorators pick the cache locator when they run); the natural place is the ``__init__`` of the
package that holds the group. Functions outside every group keep numba's own locators.

Where a grouped function is cached: under ``NUMBA_CACHE_DIR`` when that is set, else in the
user-wide cache directory (``~/.cache/numba`` on Linux), in a folder named after the group's
stamp rather than after the source file's path (numba's choice), so every checkout, worktree
or wheel install with the same kernel sources shares one compiled copy: a fresh clone on a
machine that has compiled these sources once does not compile them again. Only where neither
is writable does it fall back to numba's ``__pycache__`` beside the source. Folders of stamps
no longer in use are not removed; delete ``~/.cache/numba/cradle-*`` to reclaim the space.
The folder name carries numba's version as well, so environments with different numba versions
on one machine keep separate copies.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterable
from pathlib import Path

import numba
from numba.core import caching as _caching

# numba >= 0.61 names these without the leading underscore
_CacheImpl = getattr(_caching, "CacheImpl", None) or _caching._CacheImpl
_FILE_LOCATORS = tuple(
    getattr(_caching, name, None) or getattr(_caching, "_" + name)
    for name in ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator")
)

#: real path of a grouped source file -> the sorted real paths its stamp hashes (its group and what it calls)
_GROUP_OF: dict[str, tuple[str, ...]] = {}


def group_stamp(files: Iterable[str | os.PathLike]) -> str:
    """SHA-256 over the names and contents of ``files`` (sorted): the cache stamp of a group."""
    h = hashlib.sha256()
    for path in sorted(os.path.realpath(f) for f in files):
        h.update(os.path.basename(path).encode())
        h.update(b"\0")
        h.update(Path(path).read_bytes())
        h.update(b"\0")
    return h.hexdigest()


def cache_as_group(files: Iterable[str | os.PathLike], depends_on: Iterable[str | os.PathLike] = ()) -> tuple[str, ...]:
    """Make ``files`` one kernel group; returns the group's real paths (sorted).

    ``depends_on``: files outside the group whose compiled functions the group calls (shared
    kernels with their own stamp); they join the stamp of the group's functions, one-way as in
    :func:`cache_with_dependencies`."""
    group = tuple(sorted(os.path.realpath(f) for f in files))
    if not group:
        raise ValueError("a kernel group needs at least one file")
    stamped = tuple(sorted({*group, *(os.path.realpath(d) for d in depends_on)}))
    for path in group:
        _GROUP_OF[path] = stamped
    return group


def cache_with_dependencies(module_file: str | os.PathLike, *dependencies: str | os.PathLike) -> tuple[str, ...]:
    """Key the cache of ``module_file``'s compiled functions on its source and that of the files
    whose compiled functions it calls (call before the module's decorators run). Unlike
    :func:`cache_as_group` the relation is one-way: the dependencies keep their own stamps."""
    path = os.path.realpath(module_file)
    files = tuple(sorted({path, *(os.path.realpath(d) for d in dependencies)}))
    _GROUP_OF[path] = files
    return files


def package_group(package_init: str | os.PathLike, depends_on: Iterable[str | os.PathLike] = ()) -> tuple[str, ...]:
    """Every ``*.py`` file of the package whose ``__init__.py`` is ``package_init`` as one group
    (``depends_on`` as in :func:`cache_as_group`)."""
    return cache_as_group(Path(package_init).resolve().parent.glob("*.py"), depends_on)


#: (file, size, mtime) of every file of a group -> its stamp: hashing once per process and state
_STAMPS: dict[tuple, str] = {}


def _stamp_of(py_file: str) -> str:
    files = _GROUP_OF[os.path.realpath(py_file)]
    key = tuple((f, st.st_size, st.st_mtime_ns) for f in files for st in (os.stat(f),))
    if key not in _STAMPS:
        _STAMPS[key] = group_stamp(files)
    return _STAMPS[key]


class _GroupStampMixin:
    """A numba cache locator whose source stamp is the stamp of the defining file's group; the
    locators of a cache directory (not the in-tree one) keep the files under that stamp."""

    _stamped_folder = False

    def __init__(self, py_func, py_file):
        super().__init__(py_func, py_file)
        if self._stamped_folder:
            # numba's version in the name too: two environments on one machine (a lowest-versions
            # test venv and the lock-file venv) must not rewrite each other's index files
            folder = f"cradle-numba{numba.__version__}-{_stamp_of(py_file)[:24]}"
            self._cache_path = os.path.join(os.path.dirname(self._cache_path), folder)

    @classmethod
    def from_function(cls, py_func, py_file):
        if os.path.realpath(py_file) not in _GROUP_OF:
            return None
        return super().from_function(py_func, py_file)

    def get_source_stamp(self):
        return _stamp_of(self._py_file)


def _install() -> None:
    """Put a group-stamped twin of each of numba's file-backed locators in front of numba's list:
    the user-provided directory, then the user-wide one (both in stamp-named folders), then the
    in-tree ``__pycache__``."""
    if any(getattr(c, "_cradle_group_locator", False) for c in _CacheImpl._locator_classes):
        return
    user_provided, in_tree, user_wide = _FILE_LOCATORS
    twins = [
        type(
            f"Group{base.__name__.lstrip('_')}",
            (_GroupStampMixin, base),
            {"_cradle_group_locator": True, "_stamped_folder": base is not in_tree},
        )
        for base in (user_provided, user_wide, in_tree)
    ]
    _CacheImpl._locator_classes[:0] = twins


_install()

"""numba's ``njit`` for netsim's compiled kernels, with a cache keyed by all of them.

numba keys a cached kernel by the source of its own file only. A kernel that calls a
kernel of another module (the steady power kernel calls the active-set rules of
``power/rules.py``) would keep its old compiled code when only that other module changed:
after an edit or a ``git checkout``, silently wrong numbers. Every kernel module imports
``njit`` from here instead of from numba, and its cached kernels are keyed by the sources
of all of :data:`KERNEL_MODULES` together: a change in any of them recompiles them all,
once. (``tests/test_jit.py`` checks that the list names every module that uses it.)
"""

from __future__ import annotations

import hashlib
from functools import lru_cache
from pathlib import Path
from typing import Any

from numba import njit, types
from numba.core import caching
from numba.experimental import structref

__all__ = ["KERNEL_MODULES", "call_arguments", "kernel_stamp", "njit"]

_ROOT = Path(__file__).resolve().parent

#: the modules with compiled kernels, relative to the package
KERNEL_MODULES = (
    "engine/gather.py",
    "engine/head.py",
    "engine/steady_step.py",
    "engine/tally.py",
    "power/kernel.py",
    "power/law_kernel.py",
    "power/ledger_kernel.py",
    "power/newton_rule.py",
    "power/rules.py",
    "power/search_rule.py",
    "power/steady.py",
    "power/steady_search.py",
    "traffic/driver_kernel.py",
    "traffic/kernel.py",
    "traffic/step_kernel.py",
    "traffic/signals.py",
)


@lru_cache(maxsize=1)
def kernel_stamp() -> bytes:
    """The digest of every kernel module's source (numba's "source stamp" for each)."""
    h = hashlib.sha256()
    for rel in KERNEL_MODULES:
        h.update(rel.encode())
        h.update((_ROOT / rel).read_bytes())
    return h.digest()


def _ours(py_file: str) -> bool:
    try:
        return Path(py_file).resolve().is_relative_to(_ROOT)
    except OSError:
        return False


class _KernelStamp:
    """A locator mixin: netsim's kernels are stamped with :func:`kernel_stamp`."""

    def get_source_stamp(self) -> Any:
        return kernel_stamp()

    @classmethod
    def from_function(cls, py_func: Any, py_file: str) -> Any:
        if not _ours(py_file):
            return None
        return super().from_function(py_func, py_file)  # type: ignore[misc]


class _UserProvided(_KernelStamp, caching.UserProvidedCacheLocator):  # NUMBA_CACHE_DIR
    pass


class _InTree(_KernelStamp, caching.InTreeCacheLocator):  # __pycache__ beside the module
    pass


class _UserWide(_KernelStamp, caching.UserWideCacheLocator):  # a read-only install
    pass


# tried first, in numba's own order; any other file goes on to numba's locators
if _UserProvided not in caching.CacheImpl._locator_classes:
    caching.CacheImpl._locator_classes[0:0] = [_UserProvided, _InTree, _UserWide]


def _unliteral_fields(self: Any, fields: Any) -> Any:
    return tuple((name, types.unliteral(t)) for name, t in fields)  # type: ignore[no-untyped-call]


def call_arguments(module: str, name: str, fields: list[str]) -> tuple[Any, Any]:
    """A compiled call's arguments held in one object: numba's type ``<name>Type`` (a
    structref, its fields' types those of the values in it) and its Python class ``name``,
    to be bound to those names in ``module`` (numba's cache finds the type there again).

    A compiled call unboxes each array it is given, about 80 ns each (a step's kernels take
    a hundred). Held in one of these, the arrays are unboxed once, when it is made, and a
    call unboxes that object alone (below 1 µs). It holds the arrays themselves, not copies:
    what Python writes into them in place is what the call reads. Make one with a cached
    compiled function of the module that calls ``name(...)`` (called from Python, the class
    compiles its constructor again in every process, over a second); do not read its
    fields from Python (each attribute would compile a getter)."""
    typ = type(f"{name}Type", (types.StructRef,), {"preprocess_fields": _unliteral_fields,
                                                   "__module__": module})  # fmt: skip
    structref.register(typ)  # type: ignore[no-untyped-call]
    proxy = type(name, (structref.StructRefProxy,), {"__module__": module})
    structref.define_proxy(proxy, typ, fields)  # type: ignore[no-untyped-call]
    return typ, proxy

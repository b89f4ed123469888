"""The compiled kernels' cache follows every kernel module (``netsim/jit.py``)."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from netsim import jit
from netsim.power import rules, steady

PACKAGE = Path(jit.__file__).resolve().parent


def test_every_module_with_kernels_uses_the_stamped_njit_and_is_listed() -> None:
    """A module that compiles kernels takes ``njit`` from ``netsim.jit`` (never from numba)
    and is one of ``KERNEL_MODULES``: a module left out would not invalidate the others."""
    using, direct = set(), set()
    for path in PACKAGE.rglob("*.py"):
        text = path.read_text()
        rel = path.relative_to(PACKAGE).as_posix()
        if re.search(r"^from netsim\.jit import [\w, ]*\bnjit$", text, re.M):
            using.add(rel)
        if rel != "jit.py" and re.search(r"^\s*(from numba import|import numba)", text, re.M):
            direct.add(rel)
    assert direct == set()
    assert using == set(jit.KERNEL_MODULES)


def test_a_kernel_is_stamped_with_the_sources_of_every_kernel_module(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The steady kernel's cache entry is keyed by ``kernel_stamp``, which changes when the
    rules it calls change (another file: numba's own key would not)."""
    assert steady._step._cache._cache_file._source_stamp == jit.kernel_stamp()
    assert rules.source_modes._cache._cache_file._source_stamp == jit.kernel_stamp()
    copy = tmp_path / "netsim"
    for rel in jit.KERNEL_MODULES:
        (copy / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(PACKAGE / rel, copy / rel)
    monkeypatch.setattr(jit, "_ROOT", copy)
    jit.kernel_stamp.cache_clear()
    try:
        same = jit.kernel_stamp()
        rules_py = copy / "power" / "rules.py"
        rules_py.write_text(rules_py.read_text() + "\n# changed\n")
        jit.kernel_stamp.cache_clear()
        changed = jit.kernel_stamp()
    finally:
        monkeypatch.undo()
        jit.kernel_stamp.cache_clear()
    assert same == jit.kernel_stamp()  # the copy stamps as the package does
    assert changed != same

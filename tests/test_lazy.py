"""Importing the packages loads no compiled kernel (numba takes about 1 s to start), and
neither does the live service's line process: it reads records and solves' arrays, it
never solves."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def test_packages_and_the_line_process_load_no_kernel() -> None:
    code = (
        "import sys, netsim.power, netsim.engine, netsim.service.line_process; "
        "import netsim.engine.record, netsim.engine.profile; "
        "print(sorted(m for m in ('numba', 'netsim.engine.loop', 'netsim.power.solver') "
        "if m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=REPO
    )
    assert out.stdout.strip() == "[]"


def test_a_lazy_name_is_the_module_s_own_and_an_unknown_one_is_an_attribute_error() -> None:
    import netsim.engine
    import netsim.engine.run

    assert netsim.engine.RunOptions is netsim.engine.run.RunOptions
    with pytest.raises(AttributeError, match=r"'netsim\.engine' has no attribute 'NoSuchThing'"):
        netsim.engine.NoSuchThing  # noqa: B018

"""The storage units' source parameters follow their SOC step by step (``StorageState``).

After a step the parameters are not rebuilt from scratch: only a passive unit's
open-circuit voltage and the units' permission to charge or discharge (their SOC limits)
can move, and the rest is shared (``StorageState.source_params``). These tests hold that
shortcut to a fresh build at every step, across SOC limits both ways."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from netsim.power import PowerSolver
from netsim.power.laws import SourceParams
from netsim.power.topology import CompiledNetwork
from tests.power.test_stepping import LIMITS, network_with_storage


def _network(control: str, capacity_kwh: float) -> CompiledNetwork:
    # SOC limits close to the start: a small unit is charged or discharged past them
    # within the test's steps
    return network_with_storage(control, capacity_kwh=capacity_kwh, soc_min=0.45, soc_max=0.55)


def _same(a: SourceParams, b: SourceParams) -> None:
    for f in dataclasses.fields(SourceParams):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and np.array_equal(x, y), f.name
        else:
            assert x == y, f.name
    for x, y in zip(a.arrays, b.arrays, strict=True):
        assert x.dtype == y.dtype and np.array_equal(x, y)


def _run(
    control: str, power_w: float, steps: int, capacity_kwh: float = 50.0
) -> tuple[list[float], list[float], int]:
    """A train beside the unit drawing (> 0) or braking (< 0) steadily: at every step the
    parameters the solver gets equal a fresh build; the SOC and the unit's source voltage
    at each step, and how many steps kept the very same parameters object."""
    solver = PowerSolver(_network(control, capacity_kwh), method="fast")
    st, subs = solver.storage, solver.net.tables.substations
    cond, pos = np.zeros(1, np.int64), np.array([20000.0])
    socs, e_v, kept, last = [], [], 0, None
    for _ in range(steps):
        sp = st.source_params(subs)
        _same(sp, st._build(subs))
        kept += sp is last
        last = sp
        socs.append(float(st.soc[0]))
        e_v.append(float(sp.e_v[-1]))
        solver.advance(solver.solve(cond, pos, np.array([power_w]), **LIMITS), 2.0)
    return socs, e_v, kept


@pytest.mark.parametrize("control", ["passive", "converter"])
@pytest.mark.parametrize("power_w", [3.0e6, -3.0e6])
def test_the_parameters_after_each_step_are_a_fresh_build(control: str, power_w: float) -> None:
    socs, e_v, _ = _run(control, power_w, 60)
    lo, hi = min(socs), max(socs)
    # the SOC crossed the limit it was driven at (the permissions changed on the way)
    assert (lo < 0.45) if power_w > 0 else (hi > 0.55), (lo, hi)
    if control == "passive":  # its OCV moved with the SOC at every step
        assert len(set(e_v)) == 60


def test_a_converter_unit_keeps_its_parameters_while_its_soc_stays_inside_its_limits() -> None:
    """A converter unit's voltages are its set points, not its OCV: while the SOC moves
    inside its limits nothing in the parameters changes, and the solver keeps the same
    object (what is cached on it stays valid)."""
    socs, _, kept = _run("converter", 3.0e6, 60, capacity_kwh=2000.0)
    assert len(set(socs)) == 60  # the SOC moved at every step, inside its limits
    assert 0.45 < min(socs) < max(socs) < 0.55
    assert kept == 59

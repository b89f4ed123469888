"""Per-train and per-substation accounts of the energy ledger."""

from __future__ import annotations

import math

import numpy as np
import pytest

from netsim.power import EnergyLedger
from netsim.power.result import PowerResult
from netsim.power.solver import PowerSolver
from tests.power.builders import line, solve_checked, sub, train


def _solve(
    subs: list[dict[str, object]], trains: list[dict[str, object]]
) -> tuple[PowerSolver, PowerResult]:
    solver, res, _ = solve_checked(line(subs=subs, trains=trains), "auto")
    return solver, res


def test_regeneration_split_pro_rata_and_closing_per_train() -> None:
    # A consumes 1 MW; B and C regenerate 1 and 2 MW next to it; a reversible substation
    # takes the surplus. The section's regeneration used by traction, min(R, T) = T_A, is
    # split between B and C by what each put into the line; the rest went to the grid or
    # the line losses
    solver, res = _solve(
        [sub("S", 0.0, reversible=True)],
        [train("A", 10e3, 1e6), train("B", 10.5e3, -1e6), train("C", 11e3, -2e6)],
    )
    led = EnergyLedger.for_network(solver.net, n_trains=3)
    led.add(res, 2.0)
    acc = led.trains
    accepted = np.maximum(-res.train_power_w, 0.0) * 2.0
    np.testing.assert_allclose(acc.regen_line_j, accepted)
    assert acc.regen_to_trains_j[1:].sum() == pytest.approx(acc.traction_j[0], rel=1e-12)
    assert acc.regen_to_trains_j[2] / acc.regen_to_trains_j[1] == pytest.approx(
        accepted[2] / accepted[1], rel=1e-12
    )
    assert acc.traction_from_regen_j[0] == pytest.approx(acc.traction_j[0], rel=1e-12)
    parts = acc.regen_to_trains_j + acc.regen_to_storage_j + acc.regen_to_grid_j
    np.testing.assert_allclose(parts + acc.regen_to_losses_j, acc.regen_line_j, rtol=1e-12)
    assert acc.regen_to_grid_j[1:].sum() == pytest.approx(led.regen_to_grid_j, rel=1e-12)
    assert led.regen_to_grid_j > 0.0
    # the per-train accounts add up to the ledger's totals
    assert acc.traction_j.sum() == pytest.approx(led.traction_j, rel=1e-12)
    assert acc.regen_line_j.sum() == pytest.approx(led.regen_line_j, rel=1e-12)
    assert acc.regen_to_losses_j.sum() == pytest.approx(led.regen_to_losses_j, rel=1e-12)


def test_fleet_indices_and_voltages_over_steps() -> None:
    # train 7 of a fleet of 9 draws traction in the first step and regenerates in the second
    # (all of it burned at 3900 V: a diode substation)
    solver, first = _solve([sub("S", 0.0)], [train("A", 20e3, 2e6)])
    _, second = _solve([sub("S", 0.0)], [train("A", 20e3, -1e6)])
    led = EnergyLedger.for_network(solver.net, n_trains=9)
    led.add(first, 1.0, train_index=np.array([7]))
    led.add(second, 3.0, train_index=np.array([7]))
    acc = led.trains
    u1, u2 = first.train_voltage_v[0], second.train_voltage_v[0]
    assert first.status == second.status == "ok" and u2 == pytest.approx(3900.0)
    assert acc.mean_useful_voltage_v[7] == pytest.approx(u1, rel=1e-12)  # traction time only
    assert acc.min_voltage_v[7] == pytest.approx(min(u1, u2), rel=1e-12)
    assert np.isnan(acc.mean_useful_voltage_v[0]) and math.isinf(acc.min_voltage_v[0])
    with pytest.raises(ValueError, match="train_index"):
        led.add(first, 1.0, train_index=np.array([9]))


def test_substation_peak_and_rms_current() -> None:
    solver, light = _solve([sub("S", 0.0)], [train("A", 5e3, 1e6)])
    _, heavy = _solve([sub("S", 0.0)], [train("A", 5e3, 5e6)])
    led = EnergyLedger.for_network(solver.net)
    led.add(light, 3.0)
    led.add(heavy, 1.0)
    i1, i2 = light.source_current_a[0], heavy.source_current_a[0]
    subs = led.substations
    assert subs.peak_current_a[0] == pytest.approx(i2, rel=1e-12)
    assert subs.peak_power_w[0] == pytest.approx(heavy.source_power_w[0], rel=1e-12)
    assert subs.rms_current_a[0] == pytest.approx(math.sqrt((3 * i1**2 + i2**2) / 4), rel=1e-12)
    assert subs.peak_return_current_a[0] == 0.0

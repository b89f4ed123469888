"""Fixtures for the train-dynamics tests: simple rolling stock, flat and graded lines."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

from netsim.scenario.rolling_stock import RollingStock
from netsim.traffic.driver import (
    STOP_SLOT,
    DriverMode,
    DriverState,
    driver_actions,
    new_driver,
    set_target,
)
from netsim.traffic.envelope import EnvelopeSpec, build_envelopes
from netsim.traffic.fleet import Fleet, compile_fleet
from netsim.traffic.line_profile import LineProfile
from netsim.traffic.simulate import LineResponse, step
from netsim.traffic.state import Commands, TrainState, new_state

StockFactory = Callable[..., RollingStock]


def stock_dict(**overrides: Any) -> dict[str, Any]:
    """A 400 t, 200 m multiple unit with round numbers; override any top-level field."""
    data: dict[str, Any] = {
        "name": "simple",
        "tare_mass_t": 400.0,
        "length_m": 200.0,
        "rotating_mass_factor": 1.05,
        "max_speed_kmh": 200.0,
        "davis": {"a_n": 4000.0, "b_n_per_m_per_s": 60.0, "c_n_per_m_per_s2": 7.0},
        "traction": {
            "effort": {"speed_kmh": [0.0, 200.0], "force_kn": [300.0, 300.0]},
            "max_power_w": 6.0e6,
            "motored_weight_share": 0.5,
        },
        "braking": {
            "electric": {
                "effort": {"speed_kmh": [0.0, 200.0], "force_kn": [200.0, 200.0]},
                "max_power_w": 5.0e6,
            },
            "pneumatic": {
                "service_deceleration_m_per_s2": 0.8,
                "emergency_deceleration_m_per_s2": 1.2,
            },
            "blending": "electric_first",
            "service_deceleration_m_per_s2": 0.6,
        },
        "adhesion": {"model": "muller", "mu0": 0.3, "k_per_kmh": 0.005},
        "effort_time_constant_s": 1.0,
        "efficiency": {"mechanical": 0.97, "electrical": 0.9},
        "auxiliary_power_w": 100_000.0,
    }
    data.update(overrides)
    return data


@pytest.fixture
def make_stock() -> StockFactory:
    def make(**overrides: Any) -> RollingStock:
        return RollingStock.model_validate(stock_dict(**overrides), strict=False)

    return make


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(1234)


def etr1000_dict(**overrides: Any) -> dict[str, Any]:
    """ETR1000-like set on 3 kV DC (train-dynamics notes): 501 t in service, 202 m,
    370 kN start, 6.9 MW, 5 MW electric braking (seed 000), OSRD's high-speed Davis set
    per kg times the mass, 1 + γ = 1.04, half the weight on motored axles."""
    mass_kg = 501_000.0
    return (
        stock_dict(
            name="ETR1000-like",
            tare_mass_t=454.0,
            load_mass_t=47.0,
            length_m=202.0,
            rotating_mass_factor=1.04,
            max_speed_kmh=300.0,
            davis={
                "a_n": 0.0076 * mass_kg,
                "b_n_per_m_per_s": 0.0002736 * mass_kg,
                "c_n_per_m_per_s2": 0.000014256 * mass_kg,
            },
            traction={
                "effort": {"speed_kmh": [0.0, 300.0], "force_kn": [370.0, 370.0]},
                "max_power_w": 6.9e6,
                "motored_weight_share": 0.5,
            },
            braking={
                "electric": {
                    "effort": {"speed_kmh": [0.0, 300.0], "force_kn": [300.0, 300.0]},
                    "max_power_w": 5.0e6,
                },
                "pneumatic": {
                    "service_deceleration_m_per_s2": 0.9,
                    "emergency_deceleration_m_per_s2": 1.2,
                },
                "blending": "electric_first",
                "service_deceleration_m_per_s2": 0.6,
            },
            adhesion={"model": "muller", "mu0": 0.3, "k_per_kmh": 0.008},
            auxiliary_power_w=200_000.0,
        )
        | overrides
    )


@dataclass
class Run:
    """History of a driven run: arrays of shape (steps + 1, n)."""

    fleet: Fleet
    state: TrainState
    driver: DriverState
    time_s: np.ndarray
    position_m: np.ndarray
    speed_m_per_s: np.ndarray
    action: np.ndarray


def drive_run(
    stocks: list[RollingStock],
    profile: LineProfile,
    *,
    dt_s: float,
    duration_s: float,
    position_m: list[float],
    direction: list[float] | None = None,
    stop_m: list[float] | None = None,
    mode: DriverMode = DriverMode.FULL,
    line: LineResponse | None = None,
    until_stopped: bool = True,
) -> Run:
    """Drive trains with the real driver and physics from standstill towards ``stop_m``."""
    fleet = compile_fleet(stocks)
    n = fleet.n
    dirs = np.ones(n) if direction is None else np.asarray(direction, float)
    state = new_state(fleet, position_m=np.asarray(position_m, float), direction=dirs)
    specs = [
        EnvelopeSpec(
            float(d),
            rs.length_m,
            rs.max_speed_kmh / 3.6,
            rs.braking.service_deceleration_m_per_s2,
            rs.rotating_mass_factor,
        )
        for rs, d in zip(stocks, dirs, strict=True)
    ]
    envelopes = build_envelopes(profile, specs)
    driver = new_driver(fleet, envelopes.row_offset(np.arange(n)), mode=mode)
    if stop_m is not None:
        set_target(
            driver,
            fleet,
            state,
            profile,
            slot=STOP_SLOT,
            trains=np.arange(n),
            position_m=np.asarray(stop_m, float),
            speed_m_per_s=np.zeros(n),
        )
    cmd = Commands.zeros(n)
    hist: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = [
        (0.0, state.position_m.copy(), state.speed_m_per_s.copy(), driver_actions(cmd))
    ]
    moved = False
    for _ in range(round(duration_s / dt_s)):
        step(
            fleet,
            state,
            profile,
            dt_s=dt_s,
            commands=cmd,
            driver=driver,
            envelopes=envelopes,
            line=line,
        )
        hist.append(
            (
                state.time_s,
                state.position_m.copy(),
                state.speed_m_per_s.copy(),
                driver_actions(cmd),
            )
        )
        moved = moved or bool(np.all(state.speed_m_per_s > 1.0))
        if until_stopped and moved and np.all(state.speed_m_per_s == 0.0):
            break
    return Run(
        fleet,
        state,
        driver,
        np.array([h[0] for h in hist]),
        np.array([h[1] for h in hist]),
        np.array([h[2] for h in hist]),
        np.array([h[3] for h in hist]),
    )


@pytest.fixture
def etr1000() -> RollingStock:
    return RollingStock.model_validate(etr1000_dict(), strict=False)

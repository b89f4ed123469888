"""Fixtures for the train-dynamics tests: simple rolling stock, flat and graded lines."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from netsim.scenario.rolling_stock import RollingStock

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

"""Builders for braking cases: a base case as plain data, written to a YAML file."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from netsim.loading import parse_document, validate
from netsim.traffic.braking.case import BrakingCase

REPO = Path(__file__).resolve().parents[3]
TABLE2_DIR = REPO / "timetables" / "braking"

#: seed 001 Table 2, printed values (external reference data, not our output)
TABLE2_SPEEDS_KMH = [160, 150, 140, 130, 120, 110, 100, 90, 80, 70, 60, 50, 40, 30, 20, 10, 0]
TABLE2_PHI = [0.237, 0.24, 0.242, 0.245, 0.249, 0.252, 0.257, 0.261, 0.267, 0.273, 0.28, 0.288,
              0.297, 0.308, 0.322, 0.338, 0.36]  # fmt: skip
TABLE2_EXISTING_M = [85.131, 79.317, 73.452, 67.551, 61.630, 55.705, 49.797, 43.927, 38.119,
                     32.400, 26.800, 21.354, 16.102, 11.091, 6.374, 2.018]  # fmt: skip
TABLE2_INNOVATIVE_M = [81.642, 76.066, 70.442, 64.783, 59.104, 53.422, 47.756, 42.127, 36.557,
                       31.072, 25.702, 20.479, 15.442, 10.636, 6.113, 1.935]  # fmt: skip
TABLE2_TOTAL_EXISTING_M = 670.78
TABLE2_TOTAL_INNOVATIVE_M = 643.29


def base_case(**overrides: Any) -> dict[str, Any]:
    """The seed 001 train with formula friction and resistance (plain data)."""
    data: dict[str, Any] = {
        "method": "interval",
        "mass_t": 236,
        "rotating_mass_factor": 1.084,
        "braking_ratio": 0.65,
        "gradient_permille": -10,
        "from_kmh": 160,
        "to_kmh": 0,
        "step_kmh": 10,
        "brake_type": "electropneumatic",
        "include_preparation": True,
        "friction": {"formula": "seed001"},
        "resistance": {"formula": "seed001", "car_mass_t": 14.7},
    }
    data.update(overrides)
    return data


def make_case(**overrides: Any) -> BrakingCase:
    """Validate ``base_case(**overrides)`` through the real loader path (JSON is YAML)."""
    return validate(BrakingCase, parse_document(json.dumps(base_case(**overrides)), "case"))


def constant_table(value: float) -> list[list[float]]:
    return [[0.0, value], [400.0, value]]


@pytest.fixture
def write_case(tmp_path: Path) -> Callable[..., Path]:
    """Write a case (dict, or raw YAML text) to a file and return its path."""

    def write(data: dict[str, Any] | str, name: str = "case.yaml") -> Path:
        path = tmp_path / name
        path.write_text(data if isinstance(data, str) else json.dumps(data, indent=1))
        return path

    return write

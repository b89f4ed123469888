"""Shared builders for the SUMO adapter tests: the tiny scenario, a simple driver, a run loop."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from netsim.scenario.load import load_scenario
from netsim.scenario.model import Scenario
from netsim.traffic.sumo import SumoNetwork, Traffic, VehicleInfo, build_network

REPO = Path(__file__).resolve().parents[3]
TINY = REPO / "timetables" / "tiny.yaml"

ACCEL_M_PER_S2 = 0.5
BRAKE_M_PER_S2 = 0.6
TOP_SPEED_M_PER_S = 30.0
#: the driver brakes to rest this far beyond the stop point (see the adapter's docstring)
STOP_OVERSHOOT_M = 0.2


@pytest.fixture(scope="session")
def tiny() -> Scenario:
    return load_scenario(TINY)


@pytest.fixture(scope="session")
def sumo_cache(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("sumo-cache")


@pytest.fixture(scope="session")
def tiny_network(tiny: Scenario, sumo_cache: Path) -> SumoNetwork:
    return build_network(tiny.line, cache_dir=sumo_cache)


def next_speed(speed: float, to_go_m: float, *, top: float, dt: float) -> float:
    """Accelerate to ``top``; brake so that a ballistic step never overruns the braking
    curve v² = 2·b·(distance left) to the target."""
    b = BRAKE_M_PER_S2
    room = to_go_m - 0.5 * speed * dt
    brake = (-b * dt + math.sqrt(b * b * dt * dt + 8.0 * b * room)) / 2.0 if room > 0 else 0.0
    return max(0.0, min(speed + ACCEL_M_PER_S2 * dt, top, brake))


@dataclass
class Trace:
    """What a run saw, per vehicle: time, chainage, speed, stopped, track."""

    rows: dict[str, list[tuple[float, float, float, bool, int]]] = field(default_factory=dict)
    departed: dict[str, float] = field(default_factory=dict)
    arrived: dict[str, float] = field(default_factory=dict)
    commands: dict[str, list[float]] = field(default_factory=dict)

    def column(self, vid: str, k: int) -> np.ndarray:
        return np.array([row[k] for row in self.rows[vid]])


def drive(
    traffic: Traffic,
    vehicles: Mapping[str, VehicleInfo],
    *,
    until_s: float,
    dt: float,
    top_speed: Mapping[str, float] | None = None,
) -> Trace:
    """Step ``traffic`` to ``until_s``, driving every train with :func:`next_speed`."""
    trace = Trace()
    active: list[str] = []
    next_stop: dict[str, int] = {}
    was_stopped: dict[str, bool] = {}
    time_s = -math.inf
    while time_s < until_s:
        events = traffic.step()
        time_s = events.time_s
        for vid in events.arrived:
            active.remove(vid)
            trace.arrived[vid] = time_s
        for vid in events.departed:
            active.append(vid)
            next_stop[vid] = 0 if vehicles[vid].deferred else 1  # a turned trip stands first
            trace.departed[vid] = time_s
        n = len(active)
        track = np.zeros(n, dtype=np.int64)
        chainage, speed = np.zeros(n), np.zeros(n)
        stopped = np.zeros(n, dtype=np.bool_)
        traffic.read(active, track=track, chainage_m=chainage, speed_m_per_s=speed, stopped=stopped)
        command = np.zeros(n)
        for i, vid in enumerate(active):
            info = vehicles[vid]
            if was_stopped.get(vid) and not stopped[i]:
                next_stop[vid] = min(next_stop[vid] + 1, len(info.stops) - 1)
            was_stopped[vid] = bool(stopped[i])
            target = info.stops[next_stop[vid]].chainage_m + info.direction * STOP_OVERSHOOT_M
            to_go = info.direction * (target - chainage[i])
            top = (top_speed or {}).get(vid, TOP_SPEED_M_PER_S)
            command[i] = next_speed(float(speed[i]), float(to_go), top=top, dt=dt)
            row = (time_s, float(chainage[i]), float(speed[i]), bool(stopped[i]), int(track[i]))
            trace.rows.setdefault(vid, []).append(row)
            trace.commands.setdefault(vid, []).append(float(command[i]))
        traffic.set_speed(active, command)
    return trace

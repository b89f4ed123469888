"""Shared builders of the recording tests: tiny.yaml with storage, records by hand."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np

from netsim.engine.model import RunModel, compile_run
from netsim.engine.record import StepRecord, train_columns
from netsim.scenario import Scenario
from tests.engine.conftest import scenario_from, tiny_data

#: a supercapacitor in the middle of tiny's line (values of metro-750v's, scaled to 3 kV)
STORAGE: dict[str, Any] = {
    "id": "SC_MID",
    "chainage_m": 5000,
    "tracks": ["1", "2"],
    "technology": "supercapacitor",
    "capacity_kwh": 20.0,
    "rated_voltage_v": 3800,
    "series_resistance_ohm": 0.05,
    "max_power_w": 3.0e6,
    "soc_initial": 0.5,
    "soc_min": 0.25,
    "soc_max": 1.0,
    "control": {"mode": "converter", "charge_above_v": 3700, "discharge_below_v": 3400},
}


def tiny_with_storage(tmp_path: Path, *, out_of_service: str | None = None) -> Scenario:
    data = copy.deepcopy(tiny_data())
    data["power_supply"]["storage"] = [dict(STORAGE)]
    if out_of_service is not None:
        for sub in data["power_supply"]["substations"]:
            if sub["id"] == out_of_service:
                sub["in_service"] = False
    return scenario_from(data, tmp_path, "tiny-storage")


def tiny_model(tmp_path: Path, **kw: Any) -> RunModel:
    return compile_run(tiny_with_storage(tmp_path, **kw))


def record(
    model: RunModel,
    time_s: float,
    slots: list[int],
    *,
    speed: float = 10.0,
    traction_n: float = 0.0,
    profile: bool = False,
) -> StepRecord:
    """A step with trains in ``slots``: slot k at chainage 1000·(k+1) m on track k % 2,
    speed ``speed`` + k m/s, voltage 3000 + k V; substation i at 3500 + i V."""
    k = np.array(slots, dtype=np.intp)
    f = k.astype(float)
    assert model.power is not None
    ns, nk = len(model.power.substation_ids), len(model.power.storage_ids)
    zeros = np.zeros(k.size)
    rec = StepRecord(
        time_s=time_s,
        step_s=model.step_s,
        slot=k,
        track=k % 2,
        train_values=train_columns(
            chainage_m=1000.0 * (f + 1),
            speed_m_per_s=speed + f,
            acceleration_m_per_s2=zeros,
            traction_n=np.full(k.size, traction_n),
            electric_brake_n=zeros,
            pneumatic_brake_n=zeros,
            requested_power_w=1e6 * (f + 1),
            pantograph_power_w=1e6 * (f + 1),
            pantograph_voltage_v=3000.0 + f,
            current_a=1e6 * (f + 1) / (3000.0 + f),
            curtailed_power_w=zeros,
        ),
        substation_voltage_v=3500.0 + np.arange(ns, dtype=np.float64),
        substation_current_a=np.full(ns, 100.0),
        substation_power_w=np.full(ns, 0.35e6),
        storage_power_w=np.full(nk, -2e5),
        storage_soc=np.full(nk, 0.5 + time_s * 1e-6),
        status="ok",
        load_factor=1.0,
    )
    if profile:
        x = np.linspace(0.0, model.scenario.line.length_m, 21)
        rec.profile_chainage_m = x
        rec.profile_voltage_v = np.stack([3600.0 - x * 0.01, 3600.0 - x * 0.02])
    return rec

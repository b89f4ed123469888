"""Live supply changes: an element out of service or back mid-run, set points; accounts
and state of charge carried by element id over the recompile."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from netsim.engine.loop import Engine
from netsim.engine.model import compile_run
from netsim.engine.sinks import ListSink
from netsim.engine.summary import KWH, build_summary
from tests.engine.conftest import fake_traffic, scenario_from, tiny_data

pytestmark = pytest.mark.sumo  # the routes need the netconvert network

TINY = Path(__file__).resolve().parents[2] / "timetables" / "tiny.yaml"
SWITCH_S = 8 * 3600 + 180.0  # 08:03, both trains running
BACK_S = 8 * 3600 + 300.0


def _engine(cache_dir: Path, tmp_path: Path, data: dict[str, Any] | None = None) -> Engine:
    tmp_path.mkdir(parents=True, exist_ok=True)
    sc = scenario_from(data or tiny_data(), tmp_path)
    model = compile_run(sc)
    traffic, vehicles = fake_traffic(model, cache_dir=cache_dir, work_dir=tmp_path, seed=1)
    return Engine(model, traffic, vehicles, sinks=[ListSink()])


def _run(engine: Engine, until_s: float) -> None:
    while engine.time_s + 0.5 * engine.dt < until_s:
        engine.step()


def _records(engine: Engine) -> dict[float, Any]:
    sink = engine.sinks[0]
    assert isinstance(sink, ListSink)
    return {r.time_s: r for r in sink.records}


def test_a_substation_out_raises_the_others_load_and_returns(
    cache_dir: Path, tmp_path: Path
) -> None:
    base = _engine(cache_dir, tmp_path / "a")
    live = _engine(cache_dir, tmp_path / "b")
    for e in (base, live):
        for s in e.sinks:
            s.start(e.model)
    _run(base, BACK_S + 60)
    _run(live, SWITCH_S)
    at_switch = live.source_accounts()["SSE_A"].copy()
    live.set_in_service("SSE_A", False)
    _run(live, BACK_S)
    out = live.source_accounts()["SSE_A"]
    # while out it delivered nothing more; its account survived the recompile by id
    assert out[0] == at_switch[0] > 0.0
    # ... and stays in the line's balance while the element is out
    assert live.ledger is not None and live.ledger.closure_relative() < 1e-9
    assert "SSE_A" in live.ledger.away_substations
    live.set_in_service("SSE_A", True)
    _run(live, BACK_S + 60)
    assert live.supply_changes == 2
    rb, rl = _records(base), _records(live)
    during = [t for t in rl if SWITCH_S < t < BACK_S]  # the step at SWITCH_S ran before it
    assert during
    for t in during:
        assert np.isnan(rl[t].substation_voltage_v[0]) and rl[t].substation_power_w[0] == 0.0
    # SSE_B carries the whole load: more than it did beside SSE_A, and the trains see less
    # voltage (the same traffic while the trains draw: compare the mean over the window)
    b_base = np.mean([rb[t].substation_power_w[1] for t in during])
    b_live = np.mean([rl[t].substation_power_w[1] for t in during])
    assert b_live > b_base
    vmin = [(rb[t].pantograph_voltage_v.min(), rl[t].pantograph_voltage_v.min()) for t in during]
    assert np.mean([v for _, v in vmin]) < np.mean([v for v, _ in vmin])
    # back in service from BACK_S: it feeds again and its account grows from where it was
    after = [t for t in rl if t > BACK_S]
    assert all(np.isfinite(rl[t].substation_voltage_v[0]) for t in after)
    assert live.source_accounts()["SSE_A"][0] >= out[0]
    assert live.ledger is not None and live.ledger.closure_relative() < 1e-9
    # SSE_A is back in the network with its carried account: the summary, by id, adds
    # up to the ledger's total, and that total is the line's energy balance's own
    summary = build_summary(live, _outcome(live), wall_time_s=1.0)
    total = sum(v["delivered_kwh"] for v in summary["per_substation"].values())
    assert total == pytest.approx(live.ledger.substation_delivered_j.sum() / KWH, abs=1e-5)
    live.traffic.close()
    base.traffic.close()


def _outcome(engine: Engine) -> Any:
    from netsim.engine.sinks import RunOutcome

    return RunOutcome("finished", "", engine.time_s)


def test_bad_changes_are_refused_and_change_nothing(cache_dir: Path, tmp_path: Path) -> None:
    engine = _engine(cache_dir, tmp_path)
    with pytest.raises(ValueError, match="unknown element 'SSE_X'"):
        engine.set_in_service("SSE_X", False)
    with pytest.raises(ValueError, match="true or false"):
        engine.set_in_service("SSE_A", "no")  # type: ignore[arg-type]
    engine.set_in_service("SSE_A", False)
    with pytest.raises(ValueError, match="last substation"):
        engine.set_in_service("SSE_B", False)
    with pytest.raises(ValueError, match="not a storage unit"):
        engine.set_storage_control("SSE_B", {"charge_above_v": 3700})
    assert engine.live is not None
    assert engine.live.in_service == {"SSE_A": False, "SSE_B": True}
    engine.traffic.close()


def _with_storage() -> dict[str, Any]:
    data = tiny_data()
    data["power_supply"]["storage"] = [
        {
            "id": "ESS1",
            "chainage_m": 5000,
            "tracks": ["1", "2"],
            "technology": "supercapacitor",
            "capacity_kwh": 5.0,
            "rated_voltage_v": 3800,
            "series_resistance_ohm": 0.05,
            "max_power_w": 2.0e6,
            "soc_initial": 0.8,
            "control": {"mode": "converter", "charge_above_v": 3700, "discharge_below_v": 3560},
        }
    ]
    return data


def test_storage_soc_is_held_out_of_service_and_set_points_checked(
    cache_dir: Path, tmp_path: Path
) -> None:
    engine = _engine(cache_dir, tmp_path, _with_storage())
    _run(engine, SWITCH_S)
    soc = float(engine.storage_soc()[0])
    assert soc < 0.8  # it discharged into the trains' load
    engine.set_in_service("ESS1", False)
    _run(engine, BACK_S)
    assert engine.storage_soc()[0] == soc  # held while out
    rec = _records(engine)[BACK_S - 1.0]
    assert rec.storage_power_w[0] == 0.0 and rec.storage_soc[0] == soc
    with pytest.raises(ValueError, match="must be below"):
        engine.set_storage_control("ESS1", {"discharge_below_v": 3700})
    with pytest.raises(ValueError, match="unknown set point"):
        engine.set_storage_control("ESS1", {"soc": 0.5})
    with pytest.raises(ValueError, match="positive number"):
        engine.set_storage_control("ESS1", {"charge_above_v": -1})
    engine.set_in_service("ESS1", True)
    engine.set_storage_control("ESS1", {"discharge_below_v": 2000.0})
    engine.step()
    assert engine.supply is not None
    assert engine.supply.tables.storage.discharge_below_v[0] == 2000.0
    # back in service it starts from the state of charge it had
    assert abs(float(engine.storage_soc()[0]) - soc) < 0.05
    engine.traffic.close()

"""The service's own logic without a network: control messages' form, the CLI's option
checks, the watch view, and queries through the in-memory bus twin."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from netsim.cli import main
from netsim.cli.watch import render
from netsim.service.bus import MemoryBus, QueryError
from netsim.service.control import parse_control

TINY = Path(__file__).resolve().parents[2] / "timetables" / "tiny.yaml"


@pytest.mark.parametrize(
    ("payload", "words"),
    [
        (b"", "empty"),
        (b"[1]", "JSON object"),
        (b'{"command": "realtime"}', "give factor"),
        (b'{"command": "realtime", "factor": true}', "finite number"),
        (b'{"command": "realtime", "factor": 2e6}', "expected 0.."),
        (b'{"command": "set_in_service", "element": 3, "in_service": false}', "element id"),
        (b'{"command": "set_storage_control", "element": "S"}', "give charge_above_v"),
        (b'{"command": "set_storage_control", "element": "S", "charge_above_v": 0}', "positive"),
    ],
)
def test_malformed_control_is_refused_with_the_field(payload: bytes, words: str) -> None:
    with pytest.raises(QueryError, match=words):
        parse_control(payload)


def test_control_messages_parse() -> None:
    c = parse_control(b'{"command": "set_storage_control", "element": "S", "charge_above_v": 3700}')
    assert c.as_dict() == {"command": "set_storage_control", "element": "S",
                           "charge_above_v": 3700.0}  # fmt: skip
    assert parse_control(b'{"command": "realtime", "factor": 0}').factor == 0.0


def test_memory_bus_turns_handler_errors_into_error_replies() -> None:
    bus = MemoryBus()

    def handler(req: object) -> None:
        raise QueryError("bad x")

    bus.queryable("netsim/r/trains/*/history", handler)
    (reply,) = bus.get("netsim/r/trains/T1/history?from=1")
    assert not reply.ok and reply.json() == {"error": "bad x"}
    assert bus.get("netsim/r/other") == []


@pytest.mark.parametrize(
    ("args", "flag"),
    [(["--every", "0"], "--every"), (["--realtime", "-1"], "--realtime"),
     (["--run-id", "a/b"], "--run-id"), (["--config", "/no/such.json5"], "--config")],
)  # fmt: skip
def test_serve_bad_options_exit_2(
    args: list[str], flag: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["serve", str(TINY), "--quiet", *args]) == 2
    assert flag in capsys.readouterr().err


def test_watch_bad_config_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "client.json5"
    bad.write_text("{mode: ")
    for path in (bad, tmp_path / "missing.json5"):
        assert main(["watch", "--once", "--config", str(path)]) == 2
        err = capsys.readouterr().err
        assert str(path) in err and "--config" in err


def test_watch_view_shows_trains_and_an_element_out() -> None:
    view = render(
        {
            "status": {"run": "r", "time": "08:03:00", "state": "running",
                       "measured_realtime_factor": 12.0},
            "trains": {"train_id": ["T1"], "track": ["1"], "chainage_m": [5000.0],
                       "speed_m_per_s": [10.0], "pantograph_power_w": [2.0e6],
                       "pantograph_voltage_v": [3400.0]},
            "substations": {"substation_id": ["A", "B"], "voltage_v": [None, 3500.0],
                            "power_w": [0.0, 2.1e6]},
        }
    )  # fmt: skip
    assert "T1" in view and "36.0" in view and "out" in view and "08:03:00" in view
    json.dumps(view)


def test_service_sets_the_gil_switch_interval_while_serving_and_restores_it() -> None:
    import sys

    from netsim.engine.model import compile_run
    from netsim.scenario import load_scenario
    from netsim.service.service import SWITCH_INTERVAL_S, ServeOptions, Service

    before = sys.getswitchinterval()
    assert before != SWITCH_INTERVAL_S
    service = Service.on_bus(MemoryBus(), ServeOptions("r"))
    service.attach(compile_run(load_scenario(TINY)))
    assert sys.getswitchinterval() == pytest.approx(SWITCH_INTERVAL_S)
    service.close()
    assert sys.getswitchinterval() == before
    kept = Service.on_bus(MemoryBus(), ServeOptions("k", switch_interval_s=None))
    kept.attach(compile_run(load_scenario(TINY)))
    assert sys.getswitchinterval() == before
    kept.close()


@pytest.mark.sumo
@pytest.mark.parametrize(("realtime", "modes"), [(0.0, [True, False]), (1e5, [])])
def test_the_engine_answers_the_queries_only_while_it_runs_flat_out(
    tmp_path: Path, realtime: float, modes: list[bool]
) -> None:
    from netsim.engine.run import RunOptions, run_scenario
    from netsim.service.service import ServeOptions, Service
    from tests.engine.conftest import fake_traffic

    bus = MemoryBus()
    service = Service.on_bus(bus, ServeOptions("m", realtime=realtime))
    opts = RunOptions(cache_dir=tmp_path / "cache", out_dir=tmp_path / "out")
    res = run_scenario(TINY, opts, attach=service.attach, traffic_factory=fake_traffic)
    service.finish(res.engine, res.outcome, res.summary)
    service.close()
    # flat out: it takes the queries over before the first step, answers them between
    # every two steps after it (not after the last when every train has left: the loop
    # ends there), and hands them back to the bus's thread at the end; paced, the bus's
    # thread answers them all along
    assert bus.caller_modes == modes
    if modes:
        assert res.engine.steps - 1 <= bus.serves <= res.engine.steps
    else:
        assert bus.serves == 0

"""``netsim run``: bad input ends with exit 2 and a message, never a traceback.

The run itself is tested in tests/engine (real SUMO, real networks)."""

from __future__ import annotations

import pytest

from tests.conftest import CliRunner


def test_run_bad_file_exits_2(run_cli: CliRunner) -> None:
    res = run_cli("run", "timetables/does-not-exist.yaml")
    assert res.code == 2
    assert "file not found" in res.err
    assert "Traceback" not in res.err


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--from", "25:99"], "--from"),
        (["--until", "soon"], "--until"),
        (["--step", "0"], "--step"),
        (["--step", "60"], "--step"),
        (["--from", "08:30", "--until", "08:10"], "tiny.yaml: --until: the run must end after"),
        (["--from", "09:00", "--until", "09:30"], "tiny.yaml: timetable: no trip departs"),
    ],
)
def test_run_bad_options_exit_2(run_cli: CliRunner, args: list[str], expected: str) -> None:
    res = run_cli("run", "timetables/tiny.yaml", "--quiet", *args)
    assert res.code == 2, res.err
    assert expected in res.err
    assert "Traceback" not in res.err

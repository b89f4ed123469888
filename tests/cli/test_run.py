from __future__ import annotations

from tests.conftest import CliRunner


def test_run_summarises_and_says_no_simulation_ran(run_cli: CliRunner) -> None:
    res = run_cli("run", "timetables/tiny.yaml")
    assert res.code == 0, res.err
    assert "2 trips (1 up, 1 down)" in res.out
    assert "no simulation was run" in res.out


def test_run_bad_file_exits_2(run_cli: CliRunner) -> None:
    res = run_cli("run", "timetables/does-not-exist.yaml")
    assert res.code == 2
    assert "file not found" in res.err
    assert "Traceback" not in res.err

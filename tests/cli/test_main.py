from __future__ import annotations

from netsim import __version__
from tests.conftest import CliRunner


def test_version(run_cli: CliRunner) -> None:
    res = run_cli("--version")
    assert res.code == 0
    assert res.out.strip() == f"netsim {__version__}"


def test_help_lists_commands(run_cli: CliRunner) -> None:
    res = run_cli("--help")
    assert res.code == 0
    for command in ("validate", "schema", "run"):
        assert command in res.out


def test_no_command_is_usage_error(run_cli: CliRunner) -> None:
    assert run_cli().code == 2


def test_unknown_command_is_usage_error(run_cli: CliRunner) -> None:
    res = run_cli("frobnicate")
    assert res.code == 2
    assert "Traceback" not in res.err

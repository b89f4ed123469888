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


def test_a_closed_pipe_is_not_a_traceback() -> None:
    # `netsim schema | head -c 10`: the reader goes away before netsim writes
    import subprocess
    import sys

    from tests.conftest import REPO

    proc = subprocess.Popen(
        [sys.executable, "-m", "netsim", "schema"],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # long before the interpreter has started and written anything
    with proc.stderr:
        err = proc.stderr.read().decode()
    proc.wait(timeout=60)
    assert "Traceback" not in err and "BrokenPipeError" not in err

"""The Rerun viewer draws a recording with its default layout and reports no error for
any view (a real headless viewer on a real recording); ``netsim view`` refuses bad input."""

from __future__ import annotations

import contextlib
import glob
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from netsim.engine.run import RunOptions, run_scenario
from tests.conftest import CliRunner

REPO = Path(__file__).resolve().parents[2]


def _vulkan() -> str | None:
    """Why a headless viewer cannot run here (None: it can)."""
    icds = glob.glob("/usr/share/vulkan/icd.d/*.json") + glob.glob("/etc/vulkan/icd.d/*.json")
    if not icds:
        return "no Vulkan driver (apt-get install mesa-vulkan-drivers)"
    return None


@pytest.mark.service
@pytest.mark.sumo
def test_headless_viewer_draws_every_view_without_error(tmp_path: Path) -> None:
    reason = _vulkan()
    if reason:
        pytest.skip(reason)
    from netsim.service.viewer import render

    rrd = tmp_path / "tiny.rrd"
    res = run_scenario(
        REPO / "timetables" / "tiny.yaml", RunOptions(rrd=rrd, cache_dir=tmp_path / "cache")
    )
    assert res.outcome.status == "finished"
    png = tmp_path / "tiny.png"
    views = render(rrd, png, at_s=300.0)
    names = {v.name for v in views}
    assert any("line map" in n for n in names)
    assert any("line voltage" in n for n in names)
    assert any("speed" in n for n in names) and any("energy" in n for n in names)
    assert all(v.visible for v in views)
    problems = [(v.name, r) for v in views for r in v.reports]
    assert not problems, problems
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 50_000


def test_view_refuses_a_missing_file(run_cli: CliRunner, tmp_path: Path) -> None:
    res = run_cli("view", str(tmp_path / "nothing.rrd"))
    assert res.code == 2
    assert "nothing.rrd: file not found" in res.err
    assert "Traceback" not in res.err


def test_view_refuses_a_file_that_is_not_a_recording(run_cli: CliRunner) -> None:
    res = run_cli("view", "timetables/tiny.yaml")
    assert res.code == 2
    assert "not a Rerun recording" in res.err
    assert "Traceback" not in res.err


@pytest.mark.parametrize(
    ("rrd", "expected"),
    [
        ("out.txt", "a recording is a .rrd file"),
        ("timetables/tiny.yaml/x.rrd", "cannot make the folder"),
    ],
)
def test_run_refuses_a_bad_rrd_path(run_cli: CliRunner, rrd: str, expected: str) -> None:
    res = run_cli("run", "timetables/tiny.yaml", "--quiet", "--rrd", rrd)
    assert res.code == 2, res.err
    assert f"tiny.yaml: --rrd: {expected}" in res.err
    assert "Traceback" not in res.err


def test_run_refuses_a_folder_as_rrd(run_cli: CliRunner, tmp_path: Path) -> None:
    folder = tmp_path / "a.rrd"
    folder.mkdir()
    res = run_cli("run", "timetables/tiny.yaml", "--quiet", "--rrd", str(folder))
    assert res.code == 2, res.err
    assert "tiny.yaml: --rrd: " in res.err and "is a folder" in res.err
    assert "Traceback" not in res.err


def test_recording_modules_do_not_import_rerun() -> None:
    """rerun costs ~0.3 s and 90 MB to import: only a run that records may pay it."""
    code = (
        "import sys, netsim.cli, netsim.cli.run, netsim.cli.view, netsim.engine.run, "
        "netsim.service.recording; print('rerun' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=REPO
    )
    assert out.stdout.strip() == "False"


def _listening(pid: int) -> set[tuple[str, int]]:
    import psutil  # type: ignore[import-untyped]

    found: set[tuple[str, int]] = set()
    procs = [psutil.Process(pid), *psutil.Process(pid).children(recursive=True)]
    for p in procs:
        for c in p.net_connections(kind="inet"):
            if c.status == psutil.CONN_LISTEN:
                found.add((c.laddr.ip, c.laddr.port))
    return found


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
    return port


@pytest.mark.service
@pytest.mark.sumo
def test_view_web_listens_on_loopback_only(tmp_path: Path) -> None:
    rrd = tmp_path / "tiny.rrd"
    opts = RunOptions(rrd=rrd, cache_dir=tmp_path / "cache", end_s=8 * 3600 + 120)
    run_scenario(REPO / "timetables" / "tiny.yaml", opts)
    port, web_port = _free_port(), _free_port()  # (rerun's default page port 9090 may be
    # taken on a shared machine: then its web server fails and the viewer spins)
    env = dict(os.environ, PYTHONPATH=str(REPO))
    proc = subprocess.Popen(
        [sys.executable, "-m", "netsim", "view", str(rrd), "--web", "--port", str(port),
         "--web-port", str(web_port)],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        start_new_session=True,  # its own group: teardown can end the viewer with it
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 60
        found: set[tuple[str, int]] = set()
        while time.monotonic() < deadline and not any(p == port for _, p in found):
            time.sleep(0.5)
            found = _listening(proc.pid)
        assert any(p == port for _, p in found), found
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not any(p == web_port for _, p in found):
            time.sleep(0.5)
            found = _listening(proc.pid)
        assert any(p == web_port for _, p in found), found  # the page, on loopback too
        assert {ip for ip, _ in found} == {"127.0.0.1"}, found
    finally:
        proc.send_signal(signal.SIGINT)  # netsim view stops its viewer on Ctrl-C
        try:
            code = proc.wait(timeout=30)
        finally:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)  # a viewer left behind (none if it worked)
            proc.wait()
    assert code == 130

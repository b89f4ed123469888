"""The Rerun viewer on a recording: open it for a user, or render it headless.

The viewer is the binary that ships with rerun-sdk (``rerun_cli/rerun``), started
directly (the ``rerun`` command in a venv is a wrapper that would leave the real process
behind) and always with ``--bind 127.0.0.1``: its server otherwise listens on every
interface. ``render`` drives a headless viewer through rerun's ``ViewerClient`` (needs a
Vulkan driver; mesa's software one will do: ``apt-get install mesa-vulkan-drivers``).
"""

from __future__ import annotations

import importlib.util
import signal
import socket
import subprocess
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from netsim.errors import NetsimError

__all__ = [
    "RRD_MAGIC",
    "ViewReport",
    "is_recording",
    "open_viewer",
    "recording_info",
    "render",
    "viewer_binary",
]

#: the first bytes of an .rrd file
RRD_MAGIC = (b"RRF2", b"RRF1", b"RRIO")
_TIMELINE = "sim_time"


def viewer_binary() -> Path:
    """The viewer that ships with rerun-sdk."""
    spec = importlib.util.find_spec("rerun_cli")
    origin = spec.origin if spec is not None else None
    path = Path(origin).parent / "rerun" if origin else Path("rerun_cli/rerun")
    if not path.is_file():
        raise NetsimError(f"the Rerun viewer is not installed ({path} is missing)")
    return path


def is_recording(path: Path) -> bool:
    """Whether ``path`` starts like an .rrd file."""
    with path.open("rb") as f:
        return f.read(4) in RRD_MAGIC


def open_viewer(
    path: Path, *, web: bool = False, port: int | None = None, web_port: int | None = None
) -> int:
    """Show ``path`` in the viewer (``web``: serve the web viewer on 127.0.0.1 instead
    of opening a window, its page on ``web_port``, rerun's default 9090 if None); returns
    when the viewer is closed, with its exit status."""
    args = [str(viewer_binary()), "--bind", "127.0.0.1"]
    if port is not None:
        args += ["--port", str(port)]
    if web:
        args.append("--serve-web")
        if web_port is not None:
            args += ["--web-viewer-port", str(web_port)]
    # Ctrl-C (SIGINT) closes the viewer, also where the process was started with SIGINT
    # ignored (a background job of a non-interactive shell: Python then installs no
    # handler of its own, and the viewer could not be stopped but by SIGKILL)
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.default_int_handler) if main else None
    proc = subprocess.Popen([*args, str(path)])
    try:
        return proc.wait()
    except KeyboardInterrupt:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:  # a viewer that does not stop on SIGTERM
            proc.kill()
            proc.wait()
        return 130
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)


def recording_info(path: Path) -> dict[str, Any]:
    """The run's window as the recording states it (``scenario``, ``scenario_start_s``,
    ``start_s``, ``end_s``, ``step_s``; empty for a recording not made by netsim)."""
    from rerun.chunk import RrdReader

    out: dict[str, Any] = {}
    for chunk in RrdReader(path).stream().filter(content="/__properties/netsim"):
        for key, value in chunk.to_record_batch().to_pydict().items():
            if not key.startswith("rerun.") and value and value[-1]:
                out[key] = value[-1][0]
    return out


@dataclass(frozen=True)
class ViewReport:
    """One view of the layout as the viewer drew it, and what it reported."""

    name: str
    view_class: str
    visible: bool
    reports: tuple[tuple[str, str], ...]  # (severity, summary)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


def _connect(url: str, proc: subprocess.Popen[bytes], timeout_s: float) -> Any:
    from rerun.experimental import ViewerClient

    until = time.monotonic() + timeout_s
    while True:
        if proc.poll() is not None:
            err = proc.stderr.read().decode(errors="replace") if proc.stderr else ""
            raise NetsimError(f"the headless viewer stopped (status {proc.returncode}): {err}")
        try:
            client = ViewerClient.connect(url)
            client.get_state()
            return client
        except Exception:
            if time.monotonic() > until:
                raise NetsimError(f"no headless viewer answered at {url}") from None
            time.sleep(0.5)


def render(
    path: Path,
    png: Path,
    *,
    at_s: float | None = None,
    size: str = "1600x1000",
    timeout_s: float = 180.0,
) -> list[ViewReport]:
    """Open ``path`` in a headless viewer with its default layout, put the time cursor at
    ``at_s`` (``sim_time``, seconds since the scenario's start; default: the end), save a
    screenshot as ``png`` and return every view with what it reported."""
    port = _free_port()
    args = [str(viewer_binary()), "--headless", "--bind", "127.0.0.1", "--port", str(port)]
    args += ["--window-size", size, "--hide-welcome-screen"]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        client = _connect(f"rerun+http://127.0.0.1:{port}/proxy", proc, 30.0)
        client.open(str(Path(path).resolve()))
        until = time.monotonic() + timeout_s
        while True:
            state = client.get_state()
            timelines = [t for r in state.recordings for t in r.timelines if t.name == _TIMELINE]
            if not state.loading and timelines and timelines[0].end is not None:
                break
            if time.monotonic() > until:
                raise NetsimError(f"the viewer did not finish loading {path} in {timeout_s:g} s")
            time.sleep(0.5)
        t = at_s if at_s is not None else timelines[0].end / 1e9
        client.set_time(_TIMELINE, duration=float(t), play_state="paused")
        time.sleep(2.0)  # let it draw a few frames at the new time
        client.save_screenshot(str(Path(png).resolve()))
        state = client.get_state()
        return [
            ViewReport(
                v.name, v.view_class, v.visible, tuple((r.severity, r.summary) for r in v.reports)
            )
            for v in state.views
        ]
    finally:
        proc.kill()
        proc.wait(timeout=10)
        if proc.stderr is not None:
            proc.stderr.close()

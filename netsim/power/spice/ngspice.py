"""Running ngspice in batch mode on one netlist and reading its ASCII rawfile."""

from __future__ import annotations

import subprocess
import tempfile
import time
from pathlib import Path

from netsim.errors import SolverError
from netsim.power.spice.netlist import NGSPICE_OPTIONS, SpiceNetlist, SpiceState

__all__ = ["CONTINUATION", "NoOperatingPoint", "parse_ascii_raw", "solve_op"]

#: train power fractions of the continuation used when Newton fails from the nominal start
CONTINUATION = (0.25, 0.5, 0.75)
#: the finer ramp of ``solve_op(ramp=True)``, which must stay on the high branch
RAMP = tuple(k / 20 for k in range(1, 20))


def parse_ascii_raw(text: str) -> dict[str, float]:
    """Vectors of an ngspice ASCII rawfile with one point (an operating point), by name."""
    head, sep, values = text.partition("Values:")
    if not sep:
        raise SolverError("ngspice rawfile has no Values section")
    names: list[str] = []
    in_vars = False
    for line in head.splitlines():
        if line.startswith("Variables:"):
            in_vars = True
        elif in_vars and line.strip():
            names.append(line.split()[1].lower())
    numbers = values.split()[1:]  # the first token is the point index
    if len(numbers) != len(names):
        raise SolverError(f"ngspice rawfile: {len(names)} variables but {len(numbers)} values")
    return {n: float(v) for n, v in zip(names, numbers, strict=True)}


def solve_op(
    net: SpiceNetlist,
    state: SpiceState | None,
    deadline: float,
    exe: str,
    guess: dict[str, float] | None = None,
    *,
    continuation: bool = True,
    ramp: bool = False,
) -> dict[str, float]:
    """One operating point. When Newton fails from the given start, continuation: the
    train powers are ramped up (CONTINUATION steps), each solve starting the next. With
    ``ramp`` the continuation is run from the start (it follows the high branch)."""
    try:
        if ramp:
            raise NoOperatingPoint("ramp requested")
        return _ladder(net, state, deadline, exe, guess=guess, scale=1.0)
    except NoOperatingPoint:
        if not (continuation or ramp):
            raise
        for scale in RAMP if ramp else CONTINUATION:
            guess = _ladder(net, state, deadline, exe, guess=guess, scale=scale)
        return _ladder(net, state, deadline, exe, guess=guess, scale=1.0)


def _ladder(
    net: SpiceNetlist,
    state: SpiceState | None,
    deadline: float,
    exe: str,
    *,
    guess: dict[str, float] | None,
    scale: float,
) -> dict[str, float]:
    """One ngspice solve, relaxing the Newton tolerances only when ngspice must."""
    failure = SolverError("no ngspice run")
    for options in NGSPICE_OPTIONS:
        left = deadline - time.monotonic()
        if left <= 0:
            raise SolverError("the ngspice cross-check ran out of its time budget")
        text = net.render(state, options=options, guess=guess, power_scale=scale)
        try:
            return _run_once(text, left, exe)
        except NoOperatingPoint as exc:
            failure = exc
    raise failure


class NoOperatingPoint(SolverError):
    """ngspice ran but found no DC operating point (Newton and its fallbacks failed)."""


def _run_once(netlist_text: str, timeout_s: float, exe: str) -> dict[str, float]:
    with tempfile.TemporaryDirectory(prefix="netsim-spice-") as tmp:
        cir = Path(tmp) / "snapshot.cir"
        cir.write_text(netlist_text)
        try:
            proc = subprocess.run(
                [exe, "-n", "-b", str(cir)],
                cwd=tmp, capture_output=True, text=True, timeout=timeout_s, check=True,
            )  # fmt: skip
        except subprocess.TimeoutExpired as exc:
            raise SolverError(f"ngspice did not finish within {timeout_s:.1f} s") from exc
        except subprocess.CalledProcessError as exc:
            raise SolverError(
                f"ngspice failed (exit {exc.returncode}): {exc.stderr[-800:]}"
            ) from exc
        raw = Path(tmp) / "result.raw"
        log = proc.stdout + proc.stderr
        if not raw.exists() or "simulation(s) aborted" in log or "solution failed" in log:
            raise NoOperatingPoint(f"ngspice found no operating point: {log[-600:]}")
        return parse_ascii_raw(raw.read_text())

"""The pipe between the engine's process and the line process (internal, not a public
format: both ends are this version of netsim, on one machine: native byte order).

A frame is a 5-byte header (payload length, uint32; kind, one byte) and its
payload. A step (``STEP``) travels as raw arrays: a fixed header, the solve's status
text, then the record's arrays in a fixed order (``pack_step``); the voltage arrays of a
step (``VOLTAGE``) likewise. Everything else (the run's description, status, energy,
control messages and their answers) is rare and small, and travels pickled.
"""

from __future__ import annotations

import os
import pickle
import select
import struct
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
from numpy.typing import NDArray

from netsim.engine.record import TRAIN_COLUMNS, StepRecord, train_block

__all__ = [
    "FrameReader",
    "FrameWriter",
    "Kind",
    "frame",
    "pack_step",
    "pack_voltage",
    "pickled",
    "unpack_step",
    "unpack_voltage",
]

HEADER = struct.Struct("=IB")
_BLANK = bytes(HEADER.size)  # a frame's header, written once its size is known


class Kind:
    """Frame kinds. Engine → line: ``OPEN`` (the session's options), ``START`` (the
    run), ``STEP``, ``VOLTAGE``, ``CALL`` (a ``LineSide`` method and its arguments),
    ``REPLY`` (a control message's answer), ``CLOSE``. Line → engine: ``READY``,
    ``FAILED`` (the session did not open: why), ``CONTROL`` (id, command)."""

    OPEN, START, STEP, VOLTAGE, CALL, REPLY, CLOSE = range(7)
    READY, FAILED, CONTROL = range(10, 13)


def frame(kind: int, payload: bytes) -> bytes:
    return HEADER.pack(len(payload), kind) + payload


def pickled(kind: int, obj: Any) -> bytes:
    return frame(kind, pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))


class FrameWriter:
    """Frames to a pipe's write end. ``write`` sends its bytes whole (again after a partial
    write); if an exception (a signal's) stops it midway, what was not sent stays queued
    and goes first with the next ``write``: a frame is never cut. The bytes given must not
    change afterwards (give a new buffer each time). After ``limit(seconds)`` a write
    that cannot finish within that long raises ``TimeoutError`` (what is left stays
    queued)."""

    def __init__(self, fd: int) -> None:
        self.fd = fd
        self._left = memoryview(b"")
        self._limit_s: float | None = None

    def limit(self, seconds: float) -> None:
        """From now on, wait at most ``seconds`` for the pipe to take a write."""
        os.set_blocking(self.fd, False)
        self._limit_s = seconds

    def write(self, data: bytes | bytearray) -> None:
        view = memoryview(data)
        if self._left.nbytes:  # the rest of a write an exception stopped
            view = memoryview(bytes(self._left) + bytes(data))
        self._left = view
        end = None if self._limit_s is None else time.monotonic() + self._limit_s
        while view.nbytes:
            try:
                view = view[os.write(self.fd, view) :]
            except BlockingIOError:  # (only after ``limit``) the pipe is full: wait
                assert end is not None
                left = end - time.monotonic()
                if left <= 0 or not select.select([], [self.fd], [], left)[1]:
                    raise TimeoutError(f"the pipe took no write for {self._limit_s:g} s") from None
            self._left = view


class FrameReader:
    """Frames from a pipe's read end, as they come (``feed`` after each read)."""

    def __init__(self, fd: int) -> None:
        self.fd = fd
        self.buf = bytearray()

    def read(self) -> bool:
        """Read what the pipe has now (blocks if it has nothing); False at its end."""
        data = os.read(self.fd, 1 << 20)
        if not data:
            return False
        self.buf += data
        return True

    def frames(self) -> Iterator[tuple[int, bytes]]:
        """The complete frames read so far, each once (taken as they are yielded)."""
        while (f := self.pop()) is not None:
            yield f

    def pop(self) -> tuple[int, bytes] | None:
        """The first complete frame read so far, taken; None if there is none yet."""
        buf = self.buf
        if len(buf) < HEADER.size:
            return None
        size, kind = HEADER.unpack_from(buf, 0)
        end = HEADER.size + size
        if len(buf) < end:
            return None
        payload = bytes(buf[HEADER.size : end])
        del buf[:end]
        return kind, payload


# time, step, load factor; trains, substations, storage units, profile points, tracks,
# the status text's length
_STEP = struct.Struct("=dddqqqqqq")
_NCOL = len(TRAIN_COLUMNS)


def _raw(a: NDArray[Any], dtype: type) -> NDArray[Any]:
    """``a`` as contiguous ``dtype`` (itself when it is: the engine's arrays are)."""
    if a.dtype == dtype and a.flags.c_contiguous:
        return a
    return np.ascontiguousarray(a, dtype)


def pack_step(buf: bytearray, r: StepRecord) -> None:
    """Append a record's ``STEP`` frame to ``buf`` (its arrays copied: the engine reuses
    some of them at its next step)."""
    start = len(buf)
    status = r.status.encode()
    pts, volt = r.profile_chainage_m, r.profile_voltage_v
    nt, npt = (0, 0) if pts is None or volt is None else volt.shape
    buf += _BLANK
    buf += _STEP.pack(r.time_s, r.step_s, r.load_factor, r.slot.size,
                      r.substation_voltage_v.size, r.storage_power_w.size, npt, nt,
                      len(status))  # fmt: skip
    buf += status
    buf += _raw(r.slot, np.int64).data
    buf += _raw(r.track, np.int64).data
    buf += _raw(train_block(r), np.float64).data
    buf += _raw(r.substation_voltage_v, np.float64).data
    buf += _raw(r.substation_current_a, np.float64).data
    buf += _raw(r.substation_power_w, np.float64).data
    buf += _raw(r.storage_power_w, np.float64).data
    buf += _raw(r.storage_soc, np.float64).data
    if npt:
        assert pts is not None and volt is not None
        buf += _raw(pts, np.float64).data
        buf += _raw(volt, np.float64).data
    HEADER.pack_into(buf, start, len(buf) - start - HEADER.size, Kind.STEP)


def unpack_step(payload: bytes) -> StepRecord:
    """The record a ``STEP`` frame carries (its arrays read-only views of ``payload``)."""
    t, dt, factor, m, ns, nk, npt, nt, ls = _STEP.unpack_from(payload, 0)
    at = _STEP.size
    status = payload[at : at + ls].decode()
    at += ls

    def take(n: int, dtype: type = np.float64) -> NDArray[Any]:
        nonlocal at
        a: NDArray[Any] = np.frombuffer(payload, dtype, n, at)
        at += a.nbytes
        return a

    slot, track = take(m, np.int64).astype(np.intp, copy=False), take(m, np.int64)
    block = take(_NCOL * m).reshape(_NCOL, m)
    sub_v, sub_i, sub_p, sto_p, sto_soc = take(ns), take(ns), take(ns), take(nk), take(nk)
    chain = volt = None
    if npt:
        chain, volt = take(npt), take(nt * npt).reshape(nt, npt)
    return StepRecord(
        time_s=t, step_s=dt, slot=slot, track=track.astype(np.intp, copy=False),
        train_values=block, substation_voltage_v=sub_v, substation_current_a=sub_i,
        substation_power_w=sub_p, storage_power_w=sto_p, storage_soc=sto_soc, status=status,
        load_factor=factor, profile_chainage_m=chain, profile_voltage_v=volt,
    )  # fmt: skip


_VOLT = struct.Struct("=dqq")  # time; nodes, trains


def pack_voltage(buf: bytearray, time_s: float, solve: tuple[Any, Any, Any, Any] | None) -> None:
    """Append the ``VOLTAGE`` frame of the last solve's node voltages and its trains'
    conductors, chainages and voltages (``LineSide.voltage``; None: no solve) to ``buf``."""
    start = len(buf)
    buf += _BLANK
    if solve is None:
        buf += _VOLT.pack(time_s, -1, 0)
    else:
        vf, cond, chain, volt = solve
        buf += _VOLT.pack(time_s, vf.size, cond.size)
        buf += _raw(vf, np.float64).data
        buf += _raw(cond, np.int64).data
        buf += _raw(chain, np.float64).data
        buf += _raw(volt, np.float64).data
    HEADER.pack_into(buf, start, len(buf) - start - HEADER.size, Kind.VOLTAGE)


def unpack_voltage(payload: bytes) -> tuple[float, tuple[Any, Any, Any, Any] | None]:
    t, nv, m = _VOLT.unpack_from(payload, 0)
    if nv < 0:
        return t, None
    at = _VOLT.size
    vf = np.frombuffer(payload, np.float64, nv, at)
    at += vf.nbytes
    cond = np.frombuffer(payload, np.int64, m, at).astype(np.intp, copy=False)
    at += 8 * m
    chain = np.frombuffer(payload, np.float64, m, at)
    volt = np.frombuffer(payload, np.float64, m, at + 8 * m)
    return t, (vf, cond, chain, volt)

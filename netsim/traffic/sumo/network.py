"""SUMO network of a line: plain XML, one netconvert run, a content-addressed cache.

``build_network(line, cache_dir=...)`` writes ``line.nod.xml``, ``line.edg.xml`` and
``stops.add.xml`` (one ``<trainStop>`` per station, track and running direction) and
runs netconvert once. The files live in ``cache_dir/<sha256>/`` where the hash covers
the three XML texts, the netconvert options and the SUMO version: a second call with
the same line finds ``line.net.xml`` there and does not run netconvert.

Layout (see :mod:`netsim.traffic.sumo.geometry`): node ``x`` = chainage, ``y`` = −4.5 m
per track index, ``z`` = elevation from the gradients; edge ``distance`` = kilometrage
at the edge start (negated on edges running down), so that
``vehicle.getReferenceDistance`` is the chainage of a train's head. Signals are
``rail_signal`` nodes. Crossovers are short edges from ``from_track`` at their chainage
to ``to_track`` 50 m further in ``from_track``'s running direction; no route uses them.

Not built: the reversal move at a terminus (``turnback: true`` gets no two-way platform
edge and no turn-around): a vehicle runs one trip on one track, and a circulation's unit
turns off these tracks between its trips (:mod:`netsim.traffic.sumo.routes`).
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import json
import os
import shutil
import subprocess
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from netsim.scenario.line import Line
from netsim.traffic.sumo import geometry
from netsim.traffic.sumo.geometry import (
    EdgeSpan,
    StopPlace,
    crossover_ends,
    edge_spans,
    elevation_m,
    signal_points_m,
    stop_places,
    track_breaks_m,
)

__all__ = ["SumoNetwork", "build_network", "sumo_version"]

TRACK_SPACING_M = 4.5
_NETCONVERT_OPTIONS = (
    "--offset.disable-normalization",
    "true",
    "--no-turnarounds",
    "true",
    "--no-internal-links",
    "true",
    "--no-warnings",
    "true",
)
_NET, _NODES, _EDGES, _STOPS = "line.net.xml", "line.nod.xml", "line.edg.xml", "stops.add.xml"


@dataclass(frozen=True, eq=False)
class SumoNetwork:
    """A built network and everything netsim needs to map SUMO's answers back."""

    net_file: Path
    additional_file: Path
    tracks: tuple[str, ...]
    edges: Mapping[str, EdgeSpan]  # track edges only (no crossovers, no internal edges)
    stops: Mapping[tuple[str, int, int], StopPlace]  # (station, track, direction)
    routes: Mapping[tuple[int, int], tuple[str, ...]]  # (track, direction) -> running order

    def track_index(self, track: str | int) -> int:
        return track if isinstance(track, int) else self.tracks.index(track)

    def stop(self, station: str, track: str | int, direction: int | None = None) -> StopPlace:
        k = self.track_index(track)
        if direction is None:
            found = [s for (st, tk, _), s in self.stops.items() if st == station and tk == k]
            if len(found) != 1:
                raise KeyError(f"give the direction of the stop of {station} on track {track}")
            return found[0]
        return self.stops[station, k, direction]

    def stop_id(self, station: str, track: str | int, direction: int | None = None) -> str:
        return self.stop(station, track, direction).id

    def stop_chainage_m(
        self, station: str, track: str | int, direction: int | None = None
    ) -> float:
        return self.stop(station, track, direction).chainage_m


def sumo_version() -> str:
    return importlib.metadata.version("eclipse-sumo")


def _fmt(x: float) -> str:
    return f"{x:.3f}"


def _xml(root: ET.Element) -> bytes:
    ET.indent(root)
    text: bytes = ET.tostring(root, encoding="utf-8", xml_declaration=True)
    return text + b"\n"


def _nodes_xml(line: Line) -> bytes:
    root = ET.Element("nodes")
    for k in range(len(line.tracks)):
        xs = np.array(track_breaks_m(line, k))
        zs = elevation_m(line, xs)
        signals = set(signal_points_m(line, k))
        for i, (x, z) in enumerate(zip(xs, zs, strict=True)):
            kind = "rail_signal" if float(x) in signals else "priority"
            ET.SubElement(
                root,
                "node",
                id=f"n{k}_{i}",
                x=_fmt(float(x)),
                y=_fmt(-TRACK_SPACING_M * k),
                z=_fmt(float(z)),
                type=kind,
            )
    return _xml(root)


def _shape(line: Line, y: float, a_m: float, b_m: float) -> str:
    lo, hi = min(a_m, b_m), max(a_m, b_m)
    inner = {g.from_m for g in line.gradients} | {g.to_m for g in line.gradients}
    xs = np.array(sorted({lo, hi} | {x for x in inner if lo < x < hi}))
    if b_m < a_m:
        xs = xs[::-1]
    zs = elevation_m(line, xs)
    return " ".join(f"{_fmt(x)},{_fmt(y)},{_fmt(z)}" for x, z in zip(xs, zs, strict=True))


def _edges_xml(line: Line, spans: list[EdgeSpan]) -> bytes:
    root = ET.Element("edges")
    for e in spans:
        xs = track_breaks_m(line, e.track)
        i, j = xs.index(e.from_m), xs.index(e.to_m)
        ET.SubElement(
            root,
            "edge",
            id=e.id,
            attrib={"from": f"n{e.track}_{i}", "to": f"n{e.track}_{j}"},
            numLanes="1",
            speed=_fmt(e.speed_m_per_s),
            allow="rail rail_electric",
            spreadType="center",
            length=_fmt(e.length_m),
            distance=_fmt(e.direction * e.from_m),
            shape=_shape(line, -TRACK_SPACING_M * e.track, e.from_m, e.to_m),
        )
    speeds = {x.id: x.speed_kmh / 3.6 for x in line.crossovers}
    for xid, a, xa, b, xb in crossover_ends(line):
        ia, ib = track_breaks_m(line, a).index(xa), track_breaks_m(line, b).index(xb)
        ET.SubElement(
            root,
            "edge",
            id=f"X_{xid}",
            attrib={"from": f"n{a}_{ia}", "to": f"n{b}_{ib}"},
            numLanes="1",
            speed=_fmt(speeds[xid]),
            allow="rail rail_electric",
        )
    return _xml(root)


def _stops_xml(stops: list[StopPlace]) -> bytes:
    root = ET.Element("additional")
    for s in stops:
        ET.SubElement(
            root,
            "trainStop",
            id=s.id,
            lane=f"{s.edge}_0",
            startPos=_fmt(s.start_pos_m),
            endPos=_fmt(s.end_pos_m),
            name=s.station,
        )
    return _xml(root)


def _run_netconvert(folder: Path) -> None:
    from sumolib import checkBinary

    cmd = [
        checkBinary("netconvert"),
        "-n",
        str(folder / _NODES),
        "-e",
        str(folder / _EDGES),
        "-o",
        str(folder / _NET),
        *_NETCONVERT_OPTIONS,
    ]
    try:
        subprocess.run(cmd, check=True, capture_output=True, text=True)
    except subprocess.CalledProcessError as exc:
        raise RuntimeError(
            f"netconvert failed building {folder / _NET} (exit {exc.returncode}): "
            f"{exc.stderr.strip()[-2000:]}"
        ) from exc
    except OSError as exc:
        raise RuntimeError(f"netconvert could not be started ({cmd[0]}): {exc}") from exc


def _line_key(line: Line) -> str:
    """The cache key of a line before any geometry is computed: its data, this builder's
    code and the SUMO version (a changed builder or SUMO rebuilds every network)."""
    digest = hashlib.sha256(line.model_dump_json().encode())
    for module in (__file__, geometry.__file__):
        digest.update(Path(module).read_bytes())
    digest.update(" ".join((sumo_version(), *_NETCONVERT_OPTIONS)).encode())
    return digest.hexdigest()


def _from_index(line: Line, index: Path, cache_dir: Path) -> SumoNetwork | None:
    """The network recorded in ``index`` by an earlier build, if its files are still there."""
    try:
        data = json.loads(index.read_text())
        folder = Path(cache_dir) / data["folder"]
        spans = [EdgeSpan(**e) for e in data["edges"]]
        stops = [StopPlace(**x) for x in data["stops"]]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if not (folder / _NET).is_file():
        return None
    return _network(line, folder, spans, stops)


def _network(
    line: Line, folder: Path, spans: list[EdgeSpan], stops: list[StopPlace]
) -> SumoNetwork:
    routes: dict[tuple[int, int], list[str]] = {}
    for e in spans:
        routes.setdefault((e.track, e.direction), []).append(e.id)
    return SumoNetwork(
        net_file=folder / _NET,
        additional_file=folder / _STOPS,
        tracks=tuple(t.id for t in line.tracks),
        edges={e.id: e for e in spans},
        stops={(s.station, s.track, s.direction): s for s in stops},
        routes={key: tuple(ids) for key, ids in routes.items()},
    )


def build_network(line: Line, *, cache_dir: Path) -> SumoNetwork:
    """The SUMO network of ``line``, built once per distinct input and SUMO version.

    A second call with the same line reads the network's edges and stops from a small index
    file (``cache_dir/index/<key>.json``) without recomputing the geometry."""
    index = Path(cache_dir) / "index" / f"{_line_key(line)}.json"
    found = _from_index(line, index, cache_dir)
    if found is not None:
        return found
    spans = edge_spans(line)
    stops = stop_places(line, spans)
    texts = {_NODES: _nodes_xml(line), _EDGES: _edges_xml(line, spans), _STOPS: _stops_xml(stops)}
    digest = hashlib.sha256()
    for name in sorted(texts):
        digest.update(name.encode() + b"\0" + texts[name])
    digest.update(" ".join((sumo_version(), *_NETCONVERT_OPTIONS)).encode())
    folder = Path(cache_dir) / digest.hexdigest()
    if not (folder / _NET).is_file():
        Path(cache_dir).mkdir(parents=True, exist_ok=True)
        scratch = Path(tempfile.mkdtemp(prefix=".build-", dir=cache_dir))
        try:
            for name, text in texts.items():
                (scratch / name).write_bytes(text)
            _run_netconvert(scratch)
            try:
                os.replace(scratch, folder)  # atomic: a parallel build may have won
            except OSError:
                if not (folder / _NET).is_file():
                    raise
        finally:
            shutil.rmtree(scratch, ignore_errors=True)
    index.parent.mkdir(parents=True, exist_ok=True)
    record = {
        "folder": folder.name,
        "edges": [asdict(e) for e in spans],
        "stops": [asdict(x) for x in stops],
    }
    scratch_index = index.with_suffix(f".{os.getpid()}.tmp")
    scratch_index.write_text(json.dumps(record))
    os.replace(scratch_index, index)
    return _network(line, folder, spans, stops)

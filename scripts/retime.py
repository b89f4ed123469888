"""Re-time a scenario's timetable with the engine: every leg's running time becomes what
the coupled run gives, rounded up to the half minute, so that an undisturbed day keeps
time (every arrival within a minute of the timetable, none late by more than noise).

    python scripts/retime.py timetables/tiny.yaml            # print the changes
    python scripts/retime.py timetables/tiny.yaml --write    # and write them

Each repeated service is re-timed from the slowest of its copies (leg by leg); dwell
times at intermediate stops are kept. The file holding the timetable (the scenario or its
``include:`` part) is rewritten in place with ruamel's round trip, so comments stay.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from netsim.engine.run import RunOptions, run_scenario
from netsim.scenario import format_time, load_scenario

#: scheduled times are rounded up to this: every arrival 0–29 s early in an undisturbed run
GRAIN_S = 30.0


def _clock(seconds: float) -> str:
    text = format_time(seconds)
    return text[:5] if text.endswith(":00") else text


def leg_times(path: Path) -> dict[str, list[float]]:
    """Per service: the slowest running time of each leg over its copies, s."""
    result = run_scenario(path, RunOptions())
    engine = result.engine
    plan = engine.stops
    legs: dict[str, list[list[float]]] = defaultdict(list)
    for k, trip in enumerate(engine.model.trips):
        if math.isnan(engine.tally.entered_s[k]):
            continue
        left = plan.left_s[k].copy()
        left[0] = trip.departure_s
        times = [plan.arrived_s[k][i] - left[i - 1] for i in range(1, left.size)]
        legs[trip.service].append(times)
    return {s: list(np.nanmax(np.array(v), axis=0)) for s, v in legs.items()}


def _timetable_file(path: Path) -> Path:
    from ruamel.yaml import YAML

    data = YAML(typ="safe", pure=True).load(path.read_text())
    if "timetable" in data:
        return path
    for part in data.get("include", []):
        inc = path.parent / part
        if "timetable" in (YAML(typ="safe", pure=True).load(inc.read_text()) or {}):
            return inc
    raise SystemExit(f"{path}: no timetable section found")


_TIME = re.compile(r"""(["']?)\d{1,2}:\d{2}(?::\d{2}(?:\.\d+)?)?\1""")


def _replace_at(lines: list[str], pos: tuple[int, int], value: str) -> None:
    """Put the time ``value`` in place of the time scalar at (line, column), keeping its
    quotes and everything else on the line."""
    row, col = pos
    text = lines[row]
    m = _TIME.match(text, col)
    if m is None:
        raise SystemExit(f"line {row + 1}: no time at column {col + 1}: {text.strip()}")
    quote = m.group(1)
    lines[row] = text[:col] + f"{quote}{value}{quote}" + text[m.end() :]


def retime(path: Path, *, write: bool) -> int:
    from ruamel.yaml import YAML

    legs = leg_times(path)
    sc = load_scenario(path)
    target = _timetable_file(path)
    source = target.read_text()
    doc: Any = YAML().load(source)  # round-trip nodes carry the line and column of values
    lines = source.splitlines(keepends=True)
    services = {s["id"]: s for s in doc["timetable"]["services"]}
    changed = 0
    edits: list[tuple[int, int, str]] = []  # (line, column, new time) in the original text
    for service in sc.timetable.services:
        times = legs.get(service.id)
        if times is None or any(math.isnan(t) for t in times):
            print(f"{service.id}: not every leg was run, left as it is")
            continue
        node = services[service.id]
        stops = {s["station"]: s for s in node.get("stops", [])}
        # the timed stops in route order, as the engine ran them (first and last always)
        ends = (service.route[0], service.route[-1])
        route = [s for s in service.route if s in stops or s in ends]
        clock = service.departure
        for station, run_s in zip(route[1:], times, strict=True):
            arrival = clock + math.ceil(run_s / GRAIN_S - 1e-9) * GRAIN_S
            stop = stops[station]
            old = next(s for s in service.stops if s.station == station)
            dwell = 0.0
            if old.arrival is not None and old.departure is not None:
                dwell = old.departure - old.arrival
            elif old.dwell_s is not None:
                dwell = old.dwell_s
            if old.arrival != arrival:
                was = _clock(old.arrival or 0.0)
                print(f"{service.id} {station}: arrival {was} -> {_clock(arrival)} ({run_s:.0f} s)")
                changed += 1
                if "arrival" not in stop:
                    raise SystemExit(f"{service.id} {station}: the stop has no arrival to change")
                edits.append((*stop.lc.value("arrival"), _clock(arrival)))
                if "departure" in stop:
                    edits.append((*stop.lc.value("departure"), _clock(arrival + dwell)))
            clock = arrival + dwell
    # right to left within a line, so that earlier columns stay where the parser saw them
    for row, col, value in sorted(edits, key=lambda e: (e[0], -e[1])):
        _replace_at(lines, (row, col), value)
    if write and changed:
        target.write_text("".join(lines))
        load_scenario(path)  # the result must still be a valid scenario
        print(f"wrote {target}")
    return 0


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scenario", type=Path)
    p.add_argument("--write", action="store_true")
    args = p.parse_args()
    return retime(args.scenario, write=args.write)


if __name__ == "__main__":
    raise SystemExit(main())

"""``netsim run SCENARIO``: the main job.

The coupled engine (SUMO traffic, train physics, power solve, voltage back to the
trains) is built by a later issue. Until then this command loads and validates the
scenario, prints what it contains, and says plainly that no simulation was run.
"""

from __future__ import annotations

import argparse
from typing import Any


def register(sub: Any) -> None:
    p: argparse.ArgumentParser = sub.add_parser(
        "run", help="run a scenario (for now: load, validate and summarise it)"
    )
    p.add_argument("scenario", metavar="SCENARIO", help="scenario YAML file")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from netsim.scenario import describe, load_scenario

    scenario = load_scenario(args.scenario)
    print(describe(scenario))
    print(
        "netsim run: scenario is valid. The coupled traffic/power engine is not built yet, "
        "so no simulation was run."
    )
    return 0

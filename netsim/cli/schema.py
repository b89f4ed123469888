"""``netsim schema``: the JSON Schema of the scenario format, for editors."""

from __future__ import annotations

import argparse
import json
from typing import Any


def register(sub: Any) -> None:
    p: argparse.ArgumentParser = sub.add_parser(
        "schema", help="print the JSON Schema of the scenario file format"
    )
    p.add_argument("--indent", type=int, default=2, help="indentation of the JSON output")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from netsim.scenario import scenario_json_schema

    print(json.dumps(scenario_json_schema(), indent=args.indent))
    return 0

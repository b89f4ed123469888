"""A Zenoh router for the router-path tests: a Python session in ``router`` mode (the
wheel routes as zenohd does, without its plugins) listening on ENDPOINT, multicast
scouting off. Prints its zid once it listens, then routes until stdin closes.

    python tests/service/router.py tcp/127.0.0.1:PORT
"""

from __future__ import annotations

import json
import sys

import zenoh


def main() -> int:
    conf = zenoh.Config()
    conf.insert_json5("mode", '"router"')
    conf.insert_json5("listen/endpoints", json.dumps([sys.argv[1]]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    with zenoh.open(conf) as session:
        print(session.info.zid(), flush=True)
        sys.stdin.read()  # the test's end (or its kill) closes it
    return 0


if __name__ == "__main__":
    sys.exit(main())

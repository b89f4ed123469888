"""The ``netsim`` command line.

Each sub-command lives in its own module under ``netsim.cli`` and exposes
``register(subparsers)``; the module list below is the whole registry. Bad input
is reported as ``file:line: field: message`` on stderr with exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from netsim import __version__
from netsim.errors import InputError, NetsimError

__all__ = ["main"]

#: sub-command modules, in the order ``netsim --help`` lists them
COMMAND_MODULES: tuple[str, ...] = (
    "netsim.cli.validate",
    "netsim.cli.schema",
    "netsim.cli.run",
    "netsim.cli.serve",
    "netsim.cli.watch",
    "netsim.cli.view",
    "netsim.cli.power",
    "netsim.cli.brake",
    "netsim.cli.sweep",
    "netsim.cli.plot",
)

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_BAD_INPUT = 2


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="netsim",
        description="Railway network simulation with a coupled DC traction power solver.",
    )
    parser.add_argument("--version", action="version", version=f"netsim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    try:
        code: int = args.func(args)
    except InputError as exc:
        print(exc, file=sys.stderr)
        return EXIT_BAD_INPUT
    except NetsimError as exc:
        print(f"netsim: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        # the reader went away (`netsim ... | head`): not an error of ours, and no traceback
        # when Python flushes stdout at exit (the documented recipe)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_FAILURE
    return code

"""Options shared by several sub-commands (one definition each)."""

from __future__ import annotations

import argparse

from netsim.scenario.load import ALLOW_OUTSIDE_FLAG

__all__ = ["add_include_option"]


def add_include_option(parser: argparse.ArgumentParser) -> None:
    """``--allow-include-outside``: the include policy's one exception (docs/scenario.md)."""
    parser.add_argument(
        ALLOW_OUTSIDE_FLAG,
        dest="allow_outside",
        action="store_true",
        help="let include: entries name files outside the main file's folder tree",
    )

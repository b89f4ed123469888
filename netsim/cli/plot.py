"""``netsim plot DIR``: the study figures of a sweep (``DIR/runs.parquet``) as PNG."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from netsim.errors import InputError

__all__ = ["register", "run"]


def register(sub: Any) -> None:
    p: argparse.ArgumentParser = sub.add_parser(
        "plot", help="draw a sweep's study figures (PNG) from DIR/runs.parquet"
    )
    p.add_argument("dir", metavar="DIR", type=Path, help="a netsim sweep --out folder")
    p.add_argument("--out", type=Path, metavar="FIGDIR", help="figures (default DIR/figures)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from netsim.service.results import read_rows
    from netsim.service.sweep_plot import plot_sweep

    table = args.dir / "runs.parquet"
    if not table.is_file():
        raise InputError.single(str(args.dir), "", "no runs.parquet here (netsim sweep --out DIR)")
    try:
        rows = read_rows(args.dir)
    except OSError as exc:
        raise InputError.single(str(table), "", f"cannot read: {exc}") from None
    written = plot_sweep(rows, args.out or args.dir / "figures")
    if not written:
        print(f"netsim plot: no finished run in {table}, nothing drawn")
        return 1
    for path in written:
        print(f"wrote {path}")
    return 0

"""Write a large scenario for timing the loader: tiny.yaml with its services repeated.

    python scripts/big_scenario.py OUT.yaml --mb 5             # valid: unique service ids
    python scripts/big_scenario.py OUT.yaml --mb 5 --broken    # every copy has 2 errors

The copies are block-style YAML like the shipped files. ``--broken`` gives each copy
an unknown rolling stock and a bad time, so the file has about two problems per copy
(docs/validation.md, "Hostile input", uses these files for its figures).
"""

from __future__ import annotations

import argparse
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

SERVICE = """\
    - id: S{n}
      rolling_stock: {stock}
      route: [ALPHA, BETA]
      departure: "{dep}"
      stops:
        - {{station: ALPHA, departure: "{dep}"}}
        - {{station: BETA, arrival: "08:19:00"}}
"""


def build(megabytes: float, *, broken: bool) -> str:
    tiny = (REPO / "timetables" / "tiny.yaml").read_text(encoding="utf-8")
    head = tiny[: tiny.index("timetable:")] + "timetable:\n  services:\n"
    parts = [head]
    size, n = len(head), 0
    while size < megabytes * 1e6:
        text = SERVICE.format(
            n=n,
            stock="nosuch" if broken else "emu",
            dep="08:61" if broken else f"08:{n % 10:02d}",
        )
        parts.append(text)
        size += len(text)
        n += 1
    return "".join(parts)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("--mb", type=float, default=5.0, help="size in MB (default 5)")
    parser.add_argument("--broken", action="store_true", help="two errors per service")
    args = parser.parse_args()
    args.out.write_text(build(args.mb, broken=args.broken), encoding="utf-8")
    print(f"wrote {args.out} ({args.out.stat().st_size / 1e6:.1f} MB)")


if __name__ == "__main__":
    main()

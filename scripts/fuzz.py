"""A long fuzz run of the three input formats, with a report.

    python scripts/fuzz.py                 # 300 mutated files per format
    python scripts/fuzz.py -n 2000 --seed 7 --show 3

Draws mutated versions of every shipped scenario (and part), power snapshot (YAML and
JSON) and braking case (tests/fuzz/harness.py), runs the real CLI on each in-process,
and reports per format: files tried, failures by kind (exception, traceback, warning,
exit status, hang, non-finite number in a good result), exit statuses and the longest
call. Exit status 1 if anything failed; ``--show`` prints that many failing files.
"""

from __future__ import annotations

import argparse
import collections
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from hypothesis import HealthCheck, Phase, given, seed, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from tests.fuzz.harness import copy_inputs, mutated_text, run_cli, targets, try_text  # noqa: E402

FORMATS = ("scenario", "snapshot", "braking")


def fuzz(fmt: str, n: int, base_seed: int, root: Path) -> dict[str, object]:
    chosen = [t for t in targets() if t.format == fmt]
    codes: collections.Counter[object] = collections.Counter()
    kinds: collections.Counter[str] = collections.Counter()
    failures: list[tuple[str, str, str]] = []
    slowest = 0.0

    @seed(base_seed)
    @settings(max_examples=n, deadline=None, database=None, phases=[Phase.generate],
              suppress_health_check=list(HealthCheck))  # fmt: skip
    @given(data=st.data())
    def one(data: st.DataObject) -> None:
        nonlocal slowest
        target = data.draw(st.sampled_from(chosen))
        text = data.draw(mutated_text(target))
        outcome = try_text(target, text, root)
        codes[outcome.code] += 1
        slowest = max(slowest, outcome.seconds)
        failure = outcome.failure(fmt)
        if failure is not None:
            kinds[failure.splitlines()[0][:60]] += 1
            failures.append((target.file, failure, text))

    start = time.perf_counter()
    one()
    return {
        "tried": sum(codes.values()),
        "codes": dict(codes),
        "kinds": dict(kinds),
        "failures": failures,
        "slowest_s": slowest,
        "seconds": time.perf_counter() - start,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-n", type=int, default=300, help="mutated files per format")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--show", type=int, default=1, help="failing files to print per format")
    parser.add_argument("--formats", nargs="+", choices=FORMATS, default=list(FORMATS))
    parser.add_argument("--save", type=Path, metavar="DIR", help="write every failing file here")
    args = parser.parse_args()
    failed = False
    with tempfile.TemporaryDirectory() as tmp:
        root = copy_inputs(Path(tmp))
        for target in targets():  # compile kernels before the timed runs
            if not target.as_json:
                run_cli((*target.command, str(root / target.main_file)))
        for fmt in args.formats:
            r = fuzz(fmt, args.n, args.seed, root)
            print(f"{fmt}: {r['tried']} files in {r['seconds']:.0f} s, exit statuses "
                  f"{r['codes']}, longest call {r['slowest_s']:.2f} s")  # fmt: skip
            kinds = r["kinds"]
            assert isinstance(kinds, dict)
            for kind, count in sorted(kinds.items(), key=lambda kv: -kv[1]):
                print(f"  {count:5d} × {kind}")
            failures = r["failures"]
            assert isinstance(failures, list)
            failed |= bool(failures)
            for file, failure, text in failures[: args.show]:
                print(f"--- {file}: {failure}\n{text[:2000]}\n---")
            if args.save is not None:
                args.save.mkdir(parents=True, exist_ok=True)
                for k, (file, failure, text) in enumerate(failures):
                    stem = f"{fmt}-{k:03d}-{Path(file).stem}"
                    (args.save / f"{stem}{Path(file).suffix}").write_text(text)
                    (args.save / f"{stem}.txt").write_text(f"{file}\n{failure}\n")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

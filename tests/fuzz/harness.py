"""Mutating valid input files and running the real CLI on them, in-process.

Shared by the fuzz tests (``tests/fuzz/test_fuzz.py``, a short run) and
``scripts/fuzz.py`` (a long run with a report). A *target* is one shipped file and the
command that reads it; :func:`mutated_text` draws a broken version of the file and
:func:`run_cli` runs ``netsim`` on it and returns an :class:`Outcome`, whose
:meth:`Outcome.failure` says what is wrong with it, if anything: an exception that
escaped ``main``, a traceback or warning in the output, an exit status other than
0 or 2 (``power solve`` may also exit 1: not converged, said in words), a hang
beyond the time limit, or a non-finite number in a result it called good.
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import math
import re
import shutil
import signal
import time
import traceback
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from hypothesis import strategies as st

from netsim.cli import main

REPO = Path(__file__).resolve().parents[2]

#: longest one CLI call may take before it counts as a hang, s
TIME_LIMIT_S = 20.0


@dataclass(frozen=True)
class Target:
    """A shipped file, the command that reads it, and the file named on that command."""

    format: str  # "scenario", "snapshot" or "braking"
    file: str  # the file mutated, relative to the copied tree
    command: tuple[str, ...]
    main_file: str  # the file given to the command (a part's main scenario)
    as_json: bool = False


def targets() -> list[Target]:
    """Every shipped scenario (and part), snapshot and braking case."""
    out: list[Target] = []
    for main_file in sorted((REPO / "timetables").glob("*.yaml")):
        rel = str(main_file.relative_to(REPO))
        out.append(Target("scenario", rel, ("validate",), rel))
        folder = main_file.with_suffix("")
        for part in sorted(folder.glob("*.yaml")) if folder.is_dir() else []:
            out.append(Target("scenario", str(part.relative_to(REPO)), ("validate",), rel))
    for snap in sorted((REPO / "examples" / "power").glob("*.yaml")):
        rel = str(snap.relative_to(REPO))
        cmd = ("power", "solve", "--json", "--allow-include-outside")
        out.append(Target("snapshot", rel, cmd, rel))
        out.append(Target("snapshot", rel, cmd, rel, as_json=True))
    for case in sorted((REPO / "timetables" / "braking").glob("*.yaml")):
        rel = str(case.relative_to(REPO))
        out.append(Target("braking", rel, ("brake", "--json"), rel))
    return out


def copy_inputs(dest: Path) -> Path:
    """The shipped inputs copied under ``dest`` (mutations are written there, next to
    the parts they include)."""
    for folder in ("timetables", "examples"):
        shutil.copytree(REPO / folder, dest / folder, dirs_exist_ok=True)
    return dest


# -- mutations ----------------------------------------------------------------------

NASTY_NUMBERS: list[Any] = [
    math.nan, math.inf, -math.inf, 1e300, -1e300, 1e-300, 0.0, -0.0, -1.0, -1, 0,
    2**63, -(2**63), 10**30, 10**100, 5e-324,
]  # fmt: skip

values = st.one_of(
    st.sampled_from(NASTY_NUMBERS),
    st.integers(),
    st.floats(),
    st.text(max_size=12),
    st.sampled_from(["", "07:00", "99:99", "yes", "null", "~", ".nan", "-", "1e999"]),
    st.booleans(),
    st.none(),
    st.lists(st.integers(-3, 3), max_size=3),
    st.dictionaries(st.text(max_size=6), st.integers(-3, 3), max_size=2),
)

Node = tuple[Any, Any]  # (container, key or index)


def _nodes(data: Any) -> list[Node]:
    """Every (container, key) of the document, without recursion."""
    out: list[Node] = []
    todo = [data]
    while todo:
        node = todo.pop()
        items = node.items() if isinstance(node, dict) else enumerate(node)
        for key, value in list(items):
            out.append((node, key))
            if isinstance(value, dict | list):
                todo.append(value)
    return out


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


@st.composite
def mutated_data(draw: st.DrawFn, data: Any) -> Any:
    """``data`` with one to three random changes (types, values, deletions, duplicates,
    deep nesting, swapped sections, renamed keys)."""
    data = copy.deepcopy(data)
    for _ in range(draw(st.sampled_from([1, 1, 1, 2, 3]))):  # mostly one: is it caught?
        nodes = _nodes(data)
        if not nodes:
            return draw(values)
        numbers = [(c, k) for c, k in nodes if _is_number(c[k])]
        if numbers and draw(st.booleans()):  # half the changes: a number made absurd
            container, key = draw(st.sampled_from(numbers))
            container[key] = draw(st.sampled_from(NASTY_NUMBERS))
            continue
        container, key = draw(st.sampled_from(nodes))
        op = draw(st.sampled_from(["value", "value", "scale", "delete", "duplicate",
                                   "nest", "swap", "rename"]))  # fmt: skip
        old = container[key]
        if op == "value":
            container[key] = draw(values)
        elif op == "scale" and _is_number(old):
            container[key] = old * draw(st.sampled_from([-1, 0, 1e6, 1e300, -1e-300]))
        elif op == "delete":
            del container[key]
        elif op == "duplicate" and isinstance(container, list):
            container.insert(key, copy.deepcopy(old))
        elif op == "duplicate" and isinstance(old, dict | list):
            container[key] = [copy.deepcopy(old), copy.deepcopy(old)]
        elif op == "nest":
            for _ in range(draw(st.integers(1, 120))):
                old = [old] if draw(st.booleans()) else {"x": old}
            container[key] = old
        elif op == "swap":
            other, other_key = draw(st.sampled_from(nodes))
            with contextlib.suppress(KeyError, IndexError):
                container[key], other[other_key] = other[other_key], old
        elif op == "rename" and isinstance(container, dict):
            new = draw(st.one_of(st.text(min_size=1, max_size=10), st.integers(-2, 2)))
            container[new] = container.pop(key)
    return data


def dump(data: Any, *, as_json: bool) -> str:
    if as_json:
        return json.dumps(data, indent=1)
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=100)


@st.composite
def mutated_text(draw: st.DrawFn, target: Target) -> str:
    """A broken version of ``target.file``: its data mutated and written back, then
    sometimes damaged as text (cut short, a line repeated, random characters)."""
    original = (REPO / target.file).read_text(encoding="utf-8")
    data = yaml.safe_load(original)
    text = dump(draw(mutated_data(data)), as_json=target.as_json)
    damage = draw(st.sampled_from(["none", "none", "none", "cut", "repeat", "insert"]))
    if damage == "cut":
        text = text[: draw(st.integers(0, len(text)))]
    elif damage == "repeat":
        lines = text.splitlines(keepends=True) or [""]
        at = draw(st.integers(0, len(lines) - 1))
        text = "".join([*lines[: at + 1], lines[at], *lines[at + 1 :]])
    elif damage == "insert":
        at = draw(st.integers(0, len(text)))
        text = text[:at] + draw(st.text(min_size=1, max_size=8)) + text[at:]
    return text


# -- running --------------------------------------------------------------------------


class Hang(BaseException):
    """The CLI call ran past the time limit (a BaseException: no handler swallows it)."""


@contextlib.contextmanager
def _time_limit(seconds: float) -> Iterator[None]:
    def expire(signum: int, frame: Any) -> None:
        raise Hang(f"no answer within {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


@dataclass(frozen=True)
class Outcome:
    argv: tuple[str, ...]
    code: int | None
    out: str
    err: str
    seconds: float
    escaped: str | None = None  # the traceback of an exception that left main()
    warned: tuple[str, ...] = ()

    def failure(self, fmt: str) -> str | None:
        """What is wrong with this outcome, or ``None`` for a clean answer."""
        if self.escaped is not None:
            return f"exception escaped main():\n{self.escaped}"
        if "Traceback" in self.out + self.err:
            return "traceback in the output"
        if self.warned:
            return f"warning printed: {self.warned[0]}"
        allowed = {0, 1, 2} if fmt == "snapshot" else {0, 2}
        if self.code not in allowed:
            return f"exit status {self.code}"
        if self.code == 1 and not self.err.strip() and '"converged": false' not in self.out:
            return "exit 1 without saying why"
        if self.code == 0:
            return _nonfinite(self.out)
        return None


def _nonfinite(out: str) -> str | None:
    """A non-finite or absurd number in a result that was called good."""
    text = out.strip()
    if text.startswith("{"):
        found: list[str] = []
        json.loads(text, parse_constant=found.append)
        if found:
            return f"non-finite number {found[0]} in a result with exit 0"
        return None
    match = re.search(r"\b(inf|nan|NaN|Infinity)\b", text)
    return f"'{match.group(1)}' in a result with exit 0" if match else None


def run_cli(argv: tuple[str, ...], *, time_limit: float = TIME_LIMIT_S) -> Outcome:
    """``netsim ARGV`` in this process, its output captured."""
    out, err = io.StringIO(), io.StringIO()
    code: int | None = None
    escaped = None
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            with (
                contextlib.redirect_stdout(out),
                contextlib.redirect_stderr(err),
                _time_limit(time_limit),
            ):
                code = main(list(argv))
        except SystemExit as exc:  # argparse: a usage error is a clean exit 2
            code = exc.code if isinstance(exc.code, int) else 2
        except Hang as exc:
            where = traceback.extract_tb(exc.__traceback__)[-4:]
            escaped = f"{exc}, in:\n" + "".join(traceback.format_list(where))
        except BaseException:
            escaped = traceback.format_exc()
    warned = tuple(f"{w.category.__name__}: {w.message}" for w in caught)
    return Outcome(argv, code, out.getvalue(), err.getvalue(), time.perf_counter() - start,
                   escaped, warned)  # fmt: skip


def try_text(target: Target, text: str, root: Path) -> Outcome:
    """Write ``text`` in place of ``target.file`` under ``root``, run the command, restore."""
    path = root / target.file
    original = (REPO / target.file).read_text(encoding="utf-8")
    suffix = ".json" if target.as_json else path.suffix
    written = path.with_name(path.stem + ".fuzz" + suffix) if target.as_json else path
    main_file = root / target.main_file
    if target.as_json:
        main_file = written
    written.write_text(text, encoding="utf-8")
    try:
        return run_cli((*target.command, str(main_file)))
    finally:
        if target.as_json:
            written.unlink()
        else:
            path.write_text(original, encoding="utf-8")

"""Loading a scenario: the main file, its includes, validation and cross-checks.

The include policy (docs/scenario.md, "Includes"): a path is relative to the file that
names it, never absolute, and must stay inside the main file's folder tree (after
resolving symlinks) unless ``allow_outside`` is given; a missing file, a directory and
a file included twice are each reported as what they are, at the ``include`` entry.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from netsim.errors import InputError, Problem
from netsim.loading import Document, PathKey, format_path, read_document, validate
from netsim.scenario.checks import check_scenario
from netsim.scenario.model import Scenario
from netsim.scenario.schedule import MAX_TRIPS, copies

__all__ = ["ALLOW_OUTSIDE_FLAG", "assemble", "load_scenario", "scenario_from_document"]

#: sections whose entries (by id) may come from several files
_MERGED_BY_ID = ("rolling_stock",)
_MAX_DEPTH = 8
#: the command-line option that sets ``allow_outside`` (named in the refusal)
ALLOW_OUTSIDE_FLAG = "--allow-include-outside"


class _Assembly:
    """Merges a main document and its includes, remembering which file gave which part."""

    def __init__(self, main: Document, *, allow_outside: bool) -> None:
        self.main = main
        self.root = Path(main.file).resolve().parent
        self.allow_outside = allow_outside
        self.data: dict[str, Any] = {}
        self.origins: dict[PathKey, Document] = {}
        self.problems: list[Problem] = []
        #: resolved path of every file read so far -> the entry that included it
        self.seen: dict[Path, str] = {Path(main.file).resolve(): main.file}

    def locate(self, path: PathKey) -> Document:
        for n in range(len(path), 0, -1):
            doc = self.origins.get(path[:n])
            if doc is not None:
                return doc
        return self.main

    def add(self, doc: Document, stack: tuple[Path, ...]) -> None:
        if not isinstance(doc.data, Mapping):
            self.problems.append(Problem(doc.file, "", "expected a mapping at top level", 1))
            return
        for key, value in doc.data.items():
            if key == "include":
                self._includes(doc, value, stack)
            elif key in _MERGED_BY_ID and isinstance(value, Mapping):
                self._merge_entries(doc, key, value)
            elif key in self.data:
                first = self.locate((key,)).file
                self.problems.append(
                    Problem(
                        doc.file,
                        key,
                        f"section defined twice (also in {first})",
                        doc.line_of((key,)),
                    )
                )
            else:
                self.data[key] = value
                self.origins[(key,)] = doc
        if doc is self.main and "include" in doc.data:
            self.data["include"] = doc.data["include"]

    def _merge_entries(self, doc: Document, key: str, value: Mapping[str, Any]) -> None:
        target = self.data.setdefault(key, {})
        if not isinstance(target, dict):
            return
        self.origins.setdefault((key,), doc)
        for ident, entry in value.items():
            if ident in target:
                first = self.locate((key, ident)).file
                self.problems.append(
                    Problem(
                        doc.file,
                        f"{key}.{ident}",
                        f"defined twice (also in {first})",
                        doc.line_of((key, ident)),
                    )
                )
                continue
            target[ident] = entry
            self.origins[(key, ident)] = doc

    def _includes(self, doc: Document, value: Any, stack: tuple[Path, ...]) -> None:
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            self.problems.append(
                Problem(
                    doc.file,
                    "include",
                    "expected a list of relative file paths",
                    doc.line_of(("include",)),
                )
            )
            return
        here = Path(doc.file).parent
        for i, rel in enumerate(value):
            target = self._target(here, rel, stack)
            if isinstance(target, str):
                line = doc.line_of(("include", i))
                self.problems.append(Problem(doc.file, f"include[{i}]", target, line))
                continue
            try:
                child = read_document(target, display=str(here / rel))
            except InputError as exc:
                self.problems.extend(exc.problems)
                continue
            self.seen[target] = f"{doc.file}: include[{i}]"
            self.add(child, (*stack, target))

    def _target(self, here: Path, rel: str, stack: tuple[Path, ...]) -> Path | str:
        """The resolved file an include entry names, or why it is not read."""
        if Path(rel).is_absolute():
            return f"'{rel}' is an absolute path; includes are relative to the including file"
        target = (here / rel).resolve()
        if target in stack:
            return f"'{rel}' includes itself (cycle)"
        if len(stack) >= _MAX_DEPTH:
            return f"includes nest more than {_MAX_DEPTH} levels deep"
        if not self.allow_outside and not target.is_relative_to(self.root):
            return (
                f"'{rel}' is outside the main file's folder ({self.root}); includes must "
                f"stay inside it unless {ALLOW_OUTSIDE_FLAG} is given"
            )
        if target.is_dir():
            return f"included '{rel}' is a directory, expected a YAML file"
        if not target.exists():
            return f"included file '{rel}' not found (looked for {here / rel})"
        if target in self.seen:
            return f"'{rel}' is already included (by {self.seen[target]})"
        return target


def assemble(
    main: Document, *, allow_outside: bool = False
) -> tuple[Document, Callable[[PathKey], Document]]:
    """A document merged with its includes (paths relative to the including file, inside
    ``main.file``'s folder unless ``allow_outside``), and the function that gives the
    document each field path came from."""
    asm = _Assembly(main, allow_outside=allow_outside)
    asm.add(main, (Path(main.file).resolve(),))
    if asm.problems:
        raise InputError(asm.problems)
    return Document(main.file, asm.data, main.lines), asm.locate


def _check_expansion(scenario: Scenario, locate: Callable[[PathKey], Document]) -> None:
    """Refuse, before expanding them, repeats that would make more than ``MAX_TRIPS``."""
    counts = [copies(service) for service in scenario.timetable.services]
    if sum(counts) <= MAX_TRIPS:
        return
    k = max(range(len(counts)), key=counts.__getitem__)
    path: PathKey = ("timetable", "services", k, "repeat", "every_min")
    src = locate(path)
    service = scenario.timetable.services[k].id
    message = (
        f"repeats expand to {_count(sum(counts))} trips ('{service}' alone {_count(counts[k])}), "
        f"more than the {MAX_TRIPS:,} a scenario may have"
    )
    raise InputError([Problem(src.file, format_path(path), message, src.line_of(path))])


def _count(n: int) -> str:
    return f"{n:,}" if n < 10**9 else f"{float(n):.1e}"


def load_scenario(
    path: str | Path, *, warnings: list[Problem] | None = None, allow_outside: bool = False
) -> Scenario:
    """Load, validate and cross-check a scenario; raise :class:`InputError` with every error.
    Warnings (docs/scenario.md) are appended to ``warnings`` when it is given;
    ``allow_outside`` lets includes reach files outside the scenario's folder tree.
    """
    merged, locate = assemble(read_document(path), allow_outside=allow_outside)
    return scenario_from_document(merged, locate, warnings=warnings)


def scenario_from_document(
    merged: Document,
    locate: Callable[[PathKey], Document],
    *,
    warnings: list[Problem] | None = None,
) -> Scenario:
    """Validate and cross-check an assembled scenario document (``assemble``'s answer, or a
    copy of its data with fields changed: the sweeps' variants)."""
    scenario = validate(Scenario, merged, locate=locate)
    _check_expansion(scenario, locate)
    problems = check_scenario(scenario, locate)
    errors = [p for p in problems if not p.is_warning]
    if errors:
        raise InputError(errors)
    if warnings is not None:
        warnings.extend(p for p in problems if p.is_warning)
    return scenario

"""Loading a scenario: the main file, its includes, validation and cross-checks."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from netsim.errors import InputError, Problem
from netsim.loading import Document, PathKey, read_document, validate
from netsim.scenario.checks import check_scenario
from netsim.scenario.model import Scenario

__all__ = ["assemble", "load_scenario"]

#: sections whose entries (by id) may come from several files
_MERGED_BY_ID = ("rolling_stock",)
_MAX_DEPTH = 8


class _Assembly:
    """Merges a main document and its includes, remembering which file gave which part."""

    def __init__(self, main: Document) -> None:
        self.main = main
        self.data: dict[str, Any] = {}
        self.origins: dict[PathKey, Document] = {}
        self.problems: list[Problem] = []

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
            target = here / rel
            where = ("include", i)
            if target.resolve() in stack:
                self.problems.append(
                    Problem(
                        doc.file,
                        f"include[{i}]",
                        f"'{rel}' includes itself (cycle)",
                        doc.line_of(where),
                    )
                )
                continue
            if len(stack) >= _MAX_DEPTH:
                self.problems.append(Problem(doc.file, f"include[{i}]", "includes nest too deep"))
                continue
            if not target.is_file():
                self.problems.append(
                    Problem(
                        doc.file,
                        f"include[{i}]",
                        f"included file '{rel}' not found (looked for {target})",
                        doc.line_of(where),
                    )
                )
                continue
            try:
                child = read_document(target, display=str(target))
            except InputError as exc:
                self.problems.extend(exc.problems)
                continue
            self.add(child, (*stack, target.resolve()))


def assemble(main: Document) -> tuple[Document, Callable[[PathKey], Document]]:
    """A document merged with its includes (paths relative to ``main.file``), and the
    function that gives the document each field path came from."""
    asm = _Assembly(main)
    asm.add(main, (Path(main.file).resolve(),))
    if asm.problems:
        raise InputError(asm.problems)
    return Document(main.file, asm.data, main.lines), asm.locate


def load_scenario(path: str | Path, *, warnings: list[Problem] | None = None) -> Scenario:
    """Load, validate and cross-check a scenario; raise :class:`InputError` with every error.
    Warnings (docs/scenario.md) are appended to ``warnings`` when it is given."""
    merged, locate = assemble(read_document(path))
    scenario = validate(Scenario, merged, locate=locate)
    problems = check_scenario(scenario, locate)
    errors = [p for p in problems if not p.is_warning]
    if errors:
        raise InputError(errors)
    if warnings is not None:
        warnings.extend(p for p in problems if p.is_warning)
    return scenario

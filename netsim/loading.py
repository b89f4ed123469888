"""Reading YAML/JSON documents with line numbers and validating them with pydantic.

``read_document`` parses a file (JSON is read as YAML 1.2, of which it is a subset)
into plain Python values and remembers the line of every mapping key and sequence
item. ``validate`` runs a pydantic model over the data and turns every validation
error into a :class:`~netsim.errors.Problem` naming file, field path and line.
"""

from __future__ import annotations

import contextlib
import difflib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, TypeVar

from pydantic import BaseModel, ConfigDict, ValidationError
from pydantic_core import ErrorDetails
from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq
from ruamel.yaml.error import MarkedYAMLError, YAMLError

from netsim.errors import InputError, Problem

__all__ = [
    "Document",
    "StrictModel",
    "format_path",
    "read_document",
    "validate",
]

PathKey = tuple[str | int, ...]
M = TypeVar("M", bound=BaseModel)


class StrictModel(BaseModel):
    """Base of every input model: unknown fields are errors, no silent type coercion, no
    NaN or infinity in any float field (ranges: :mod:`netsim.quantities`)."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True, allow_inf_nan=False)

    _all_field_names: ClassVar[set[str]] = set()

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        StrictModel._all_field_names.update(getattr(cls, "__annotations__", {}).keys())


@dataclass(slots=True)
class Document:
    """A parsed input file: plain data plus the line of each path."""

    file: str
    data: Any
    lines: dict[PathKey, int] = field(default_factory=dict)

    def line_of(self, path: PathKey) -> int | None:
        """Line of ``path``, or of its nearest ancestor that has one."""
        for n in range(len(path), -1, -1):
            line = self.lines.get(path[:n])
            if line is not None:
                return line
        return None


def format_path(path: PathKey) -> str:
    """``("a", "b", 3, "c")`` -> ``"a.b[3].c"``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


def _plain(node: Any, path: PathKey, lines: dict[PathKey, int]) -> Any:
    """Convert ruamel's round-trip nodes to plain Python values, recording lines (1-based)."""
    if isinstance(node, CommentedMap):
        out: dict[Any, Any] = {}
        for key, value in node.items():
            child = (*path, key if isinstance(key, str | int) else str(key))
            with contextlib.suppress(KeyError, TypeError, AttributeError):
                lines[child] = node.lc.key(key)[0] + 1
            out[key] = _plain(value, child, lines)
        return out
    if isinstance(node, CommentedSeq):
        items = []
        for i, value in enumerate(node):
            child = (*path, i)
            with contextlib.suppress(KeyError, TypeError, AttributeError, IndexError):
                lines[child] = node.lc.item(i)[0] + 1
            items.append(_plain(value, child, lines))
        return items
    if isinstance(node, bool):
        return bool(node)
    if isinstance(node, int):
        return int(node)
    if isinstance(node, float):
        return float(node)
    if isinstance(node, str):
        return str(node)
    return node


def read_document(path: str | Path, *, display: str | None = None) -> Document:
    """Parse a YAML or JSON file; unreadable or malformed files raise :class:`InputError`."""
    name = display if display is not None else str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError.single(name, "", "file not found") from None
    except IsADirectoryError:
        raise InputError.single(name, "", "is a directory, expected a YAML or JSON file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError.single(name, "", f"cannot read file: {exc}") from None
    return parse_document(text, name)


def parse_document(text: str, name: str) -> Document:
    """Parse YAML/JSON text; syntax errors raise :class:`InputError` with the line."""
    yaml = YAML(typ="rt")
    yaml.allow_duplicate_keys = False
    try:
        raw = yaml.load(text)
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        what = exc.problem or exc.context or "malformed YAML"
        raise InputError.single(name, "", f"not valid YAML: {what}", line) from None
    except YAMLError as exc:
        raise InputError.single(name, "", f"not valid YAML: {exc}") from None
    lines: dict[PathKey, int] = {}
    return Document(name, _plain(raw, (), lines), lines)


_FRIENDLY: dict[str, str] = {
    "missing": "required field is missing",
    "dict_type": "expected a mapping",
    "model_type": "expected a mapping",
    "model_attributes_type": "expected a mapping",
    "list_type": "expected a list",
    "float_type": "expected a number",
    "finite_number": "expected a finite number",
    "int_type": "expected an integer",
    "string_type": "expected a string",
    "bool_type": "expected true or false",
}


_BOUNDS: dict[str, str] = {
    "greater_than": ">",
    "greater_than_equal": ">=",
    "less_than": "<",
    "less_than_equal": "<=",
}


def _data_path(data: Any, loc: tuple[str | int, ...]) -> PathKey:
    """Drop the parts of a pydantic ``loc`` that are not keys of the data (union tags etc.)."""
    out: list[str | int] = []
    node = data
    for i, part in enumerate(loc):
        if isinstance(node, Mapping) and part in node:
            out.append(part)
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            out.append(part)
            node = node[part]
        elif (
            isinstance(node, Mapping)
            and isinstance(part, str)
            and not _is_tag(part)
            and part not in node.values()
            and not any(later in node for later in loc[i + 1 :])
        ):
            # a key the data does not have: a missing field. Parts followed by a key the
            # data does have, or equal to one of its values (a discriminator), are union
            # tags and are skipped.
            out.append(part)
            node = None
    return tuple(out)


def _is_tag(part: str) -> bool:
    return (
        "[" in part
        or part.startswith(("function-", "tagged-union", "json-or-python"))
        or part in {"list", "dict", "str", "float", "int", "bool", "none"}
    )


def _message(err: ErrorDetails) -> str:
    kind = err["type"]
    if kind == "extra_forbidden":
        key = str(err["loc"][-1]) if err["loc"] else "?"
        close = difflib.get_close_matches(key, sorted(StrictModel._all_field_names), n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        return f"unknown field '{key}'{hint}"
    if kind in _FRIENDLY:
        got = err.get("input")
        shown = "" if kind == "missing" else f", got {_describe(got)}"
        return _FRIENDLY[kind] + shown
    if kind in ("too_short", "too_long"):
        ctx = err.get("ctx") or {}
        if kind == "too_short":
            return f"needs at least {ctx.get('min_length')} item(s), got {ctx.get('actual_length')}"
        return f"allows at most {ctx.get('max_length')} item(s), got {ctx.get('actual_length')}"
    if kind == "union_tag_invalid":
        ctx = err.get("ctx") or {}
        return (
            f"{ctx.get('discriminator', 'tag')} must be one of {ctx.get('expected_tags')}"
            f", got {ctx.get('tag')!r}"
        )
    if kind == "literal_error":
        ctx = err.get("ctx") or {}
        return f"expected {ctx.get('expected')}, got {_describe(err.get('input'))}"
    bound = _BOUNDS.get(kind)
    if bound is not None:
        ctx = err.get("ctx") or {}
        limit = next(iter(ctx.values()), "?")
        return f"must be {bound} {_number(limit)}, got {_number(err.get('input'))}"
    msg = err["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    if msg.startswith("Assertion failed, "):
        msg = msg[len("Assertion failed, ") :]
    return msg


def _number(value: Any) -> str:
    """A bound or an input as a person writes it: 5000000, not 5000000.0; 1e+12 short."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return _describe(value)
    if float(value).is_integer() and abs(value) < 1e9:
        return str(int(value))
    return f"{value:g}"


def _describe(value: Any) -> str:
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


_TYPE_ERRORS = frozenset(
    {"dict_type", "model_type", "list_type", "float_type", "int_type", "string_type", "bool_type"}
)


def _relevant(errors: list[ErrorDetails], data: Any) -> list[tuple[PathKey, ErrorDetails]]:
    """Pair errors with their data paths; where a union reports several branches at one
    path, keep the errors that say what is wrong with the value over "wrong type" ones."""
    located = [(_data_path(data, tuple(err["loc"])), err) for err in errors]
    specific = {path for path, err in located if err["type"] not in _TYPE_ERRORS}
    return [
        (path, err)
        for path, err in located
        if err["type"] not in _TYPE_ERRORS or path not in specific
    ]


def problems_from(exc: ValidationError, doc: Document) -> list[Problem]:
    """Translate a pydantic error into problems located in ``doc``."""
    return [
        Problem(doc.file, format_path(path), _message(err), doc.line_of(path))
        for path, err in _relevant(exc.errors(), doc.data)
    ]


def validate(
    model: type[M],
    doc: Document,
    *,
    locate: Callable[[PathKey], Document] | None = None,
) -> M:
    """Validate ``doc.data`` against ``model``; raise :class:`InputError` listing every problem.

    ``locate`` maps a field path to the document it came from (for scenarios made of
    several included files); by default everything is attributed to ``doc``.
    """
    if not isinstance(doc.data, Mapping):
        raise InputError.single(
            doc.file, "", f"expected a mapping at top level, got {_describe(doc.data)}"
        )
    try:
        return model.model_validate(doc.data)
    except ValidationError as exc:
        if locate is None:
            raise InputError(problems_from(exc, doc)) from None
        problems = []
        for path, err in _relevant(exc.errors(), doc.data):
            src = locate(path)
            problems.append(Problem(src.file, format_path(path), _message(err), src.line_of(path)))
        raise InputError(problems) from None

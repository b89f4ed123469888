"""Reading YAML/JSON documents with line numbers and validating them with pydantic.

``read_document`` parses a file (JSON is read as YAML 1.2, of which it is a subset)
into plain Python values and remembers the line of every mapping key and sequence
item; files above :data:`MAX_FILE_BYTES` are refused, and the parse itself is
bounded (:mod:`netsim.safe_yaml`). ``validate`` runs a pydantic model over the data
and turns every validation error into a :class:`~netsim.errors.Problem` naming file,
field path and line.
"""

from __future__ import annotations

import difflib
import json
import stat
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, TypeVar

from pydantic import BaseModel, ConfigDict, ValidationError
from pydantic_core import ErrorDetails

from netsim.errors import MAX_REPORTED, InputError, Problem
from netsim.safe_yaml import PathKey, YamlRefused, parse_yaml

__all__ = [
    "MAX_FILE_BYTES",
    "Document",
    "PathKey",
    "StrictModel",
    "format_path",
    "read_document",
    "validate",
]

#: largest input file read, bytes (docs/scenario.md, "Limits")
MAX_FILE_BYTES = 10_000_000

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


def read_document(path: str | Path, *, display: str | None = None) -> Document:
    """Parse a YAML or JSON file; unreadable, oversized or malformed files raise
    :class:`InputError`."""
    name = display if display is not None else str(path)
    try:
        info = Path(path).stat()
        if stat.S_ISDIR(info.st_mode):
            raise IsADirectoryError(name)
        if not stat.S_ISREG(info.st_mode):
            raise InputError.single(name, "", "is not a regular file, expected a YAML or JSON file")
        if info.st_size > MAX_FILE_BYTES:
            raise InputError.single(name, "", _too_big(info.st_size))
        with Path(path).open("rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
        if len(raw) > MAX_FILE_BYTES:  # it grew since stat
            raise InputError.single(name, "", _too_big(len(raw)))
        text = raw.decode("utf-8")
    except FileNotFoundError:
        raise InputError.single(name, "", "file not found") from None
    except IsADirectoryError:
        raise InputError.single(name, "", "is a directory, expected a YAML or JSON file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError.single(name, "", f"cannot read file: {exc}") from None
    return parse_document(text, name)


def _too_big(size: int) -> str:
    return (
        f"file is {size / 1e6:.1f} MB, larger than the {MAX_FILE_BYTES / 1e6:.0f} MB "
        "accepted for one input file (split it with include:)"
    )


def parse_document(text: str, name: str) -> Document:
    """Parse YAML/JSON text; syntax errors and documents beyond the limits of
    :mod:`netsim.safe_yaml` raise :class:`InputError` with the line.

    A ``.json`` file must be strict JSON (checked by Python's JSON parser first, for
    its messages); the values and lines then come from the same reader as YAML's.
    """
    language = "JSON" if name.lower().endswith(".json") else "YAML"
    if language == "JSON":
        try:
            json.loads(text)
        except json.JSONDecodeError as err:
            raise InputError.single(name, "", f"not valid JSON: {err.msg}", err.lineno) from None
        except RecursionError:
            pass  # nested too deep: the reader below says so
    try:
        data, lines = parse_yaml(text)
    except YamlRefused as exc:
        message = f"not valid {language}: {exc.message}" if exc.syntax else exc.message
        raise InputError.single(name, "", message, exc.line) from None
    return Document(name, data, lines)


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
        if isinstance(node, dict) and part in node:
            out.append(part)
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            out.append(part)
            node = node[part]
        elif (
            isinstance(node, dict)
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


def input_error_from(
    exc: ValidationError, doc: Document, locate: Callable[[PathKey], Document] | None = None
) -> InputError:
    """Translate a pydantic error into problems located in ``doc`` (or in the document
    ``locate`` gives for a path); only the first :data:`MAX_REPORTED` are located, the
    rest are counted."""
    where = locate or (lambda _: doc)
    located = _relevant(exc.errors(include_url=False), doc.data)
    problems = []
    for path, err in located[:MAX_REPORTED]:
        src = where(path)
        problems.append(Problem(src.file, format_path(path), _message(err), src.line_of(path)))
    return InputError(problems, omitted=len(located) - len(problems))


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
        raise input_error_from(exc, doc, locate) from None

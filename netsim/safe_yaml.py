"""YAML 1.2 text to plain Python values, bounded by construction.

The document is built from the parser's event stream (libyaml's, through PyYAML)
by one loop with an explicit stack, so no input can exhaust Python's recursion.
While building it enforces the limits of docs/scenario.md ("Limits"):

- :data:`MAX_DEPTH` levels of nested mappings and sequences;
- :data:`MAX_ALIAS_NODES` values copied by aliases (``*name``) in one document, counted
  before copying, so an exponential alias bomb stops at the limit;
- only the YAML 1.2 core types: mappings, sequences, strings, numbers, booleans and
  null (with the ``<<`` merge key); other tags (``!!python/...``, ``!!set`` ...) are refused.

Plain scalars resolve as in YAML 1.2 (ruamel's rules: ``07:00`` and ``yes`` stay
strings, ``1_000`` is an integer, ``.nan`` and ``.inf`` are floats). Duplicate keys and
non-scalar keys are errors. The line of every mapping key and sequence item is
recorded (1-based) under its path.
"""

from __future__ import annotations

import copy
import re
from dataclasses import dataclass, field
from typing import Any

import yaml

__all__ = [
    "MAX_ALIAS_NODES",
    "MAX_DEPTH",
    "PathKey",
    "YamlRefused",
    "parse_yaml",
]

PathKey = tuple[str | int, ...]

#: deepest nesting of mappings and sequences accepted (scenarios need about 8)
MAX_DEPTH = 64
#: most values that aliases may copy into one document (a 9 x 9 alias bomb makes 9**9)
MAX_ALIAS_NODES = 100_000

_Loader: type[Any] = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

_CORE = "tag:yaml.org,2002:"
_INT = re.compile(
    r"[-+]?(?:0b[01_]+|0o[0-7_]+|0x[0-9a-fA-F_]+|[0-9][0-9_]*)",
)
_FLOAT = re.compile(
    r"""[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
    |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN)""",
    re.X,
)
_NULL = frozenset({"", "~", "null", "Null", "NULL"})
_BOOL = {"true": True, "True": True, "TRUE": True, "false": False, "False": False, "FALSE": False}
_BASES = {"0b": 2, "0o": 8, "0x": 16}


class YamlRefused(Exception):
    """The text is not a document netsim reads; ``line`` is 1-based where known."""

    def __init__(self, message: str, line: int | None = None, *, syntax: bool = True) -> None:
        super().__init__(message)
        self.message = message
        self.line = line
        #: False for the limits and netsim's own restrictions (the text is valid YAML)
        self.syntax = syntax


def _int(text: str, line: int | None) -> int:
    body = text.replace("_", "")
    sign = -1 if body.startswith("-") else 1
    body = body.lstrip("+-")
    base = _BASES.get(body[:2].lower(), 10)
    if base != 10:
        body = body[2:]
    try:
        return sign * int(body, base)
    except ValueError:
        raise YamlRefused(f"integer '{text[:40]}' is too long or malformed", line) from None


def _float(text: str) -> float:
    body = text.replace("_", "").lower()
    if body.endswith(".inf"):
        return float("-inf") if body.startswith("-") else float("inf")
    if body.endswith(".nan"):
        return float("nan")
    return float(body)


def _plain_scalar(text: str, line: int | None) -> Any:
    """A plain (unquoted, untagged) scalar by the YAML 1.2 core schema."""
    if text in _NULL:
        return None
    if text in _BOOL:
        return _BOOL[text]
    if text[:1] in "-+0123456789.":
        if _INT.fullmatch(text):
            return _int(text, line)
        if _FLOAT.fullmatch(text):
            return _float(text)
    return text


def _tagged_scalar(tag: str, text: str, line: int | None) -> Any:
    kind = tag[len(_CORE) :] if tag.startswith(_CORE) else None
    if tag == "!" or kind == "str":
        return text
    if kind == "int" and _INT.fullmatch(text):
        return _int(text, line)
    if kind == "float" and (_FLOAT.fullmatch(text) or _INT.fullmatch(text)):
        return _float(text)
    if kind == "bool" and text in _BOOL:
        return _BOOL[text]
    if kind == "null" and text in _NULL:
        return None
    if kind in ("int", "float", "bool", "null"):
        raise YamlRefused(f"'{text[:40]}' is not a valid !!{kind}", line)
    raise YamlRefused(
        f"unsupported tag '{_tag_name(tag)}' (netsim reads plain YAML data only)",
        line,
        syntax=False,
    )


def _scalar(event: Any) -> Any:
    line = event.start_mark.line + 1
    if event.tag is None:
        return _plain_scalar(event.value, line) if event.implicit[0] else event.value
    return _tagged_scalar(event.tag, event.value, line)


@dataclass(slots=True)
class _Frame:
    """An open mapping or sequence while its events arrive."""

    value: dict[Any, Any] | list[Any]
    is_list: bool
    path: PathKey
    anchor: str | None
    size: int = 1
    key: Any = None
    has_key: bool = False
    merges: list[tuple[Any, int]] = field(default_factory=list)


class _MergeKey:
    def __repr__(self) -> str:
        return "<<"


_MERGE = _MergeKey()


def _too_deep() -> str:
    return f"nested deeper than {MAX_DEPTH} levels (the limit for one file)"


def _tag_name(tag: str) -> str:
    return "!!" + tag[len(_CORE) :] if tag.startswith(_CORE) else tag


def _path_key(key: Any) -> str | int:
    return key if isinstance(key, str | int) else str(key)


class _Builder:
    """Plain values from events; one call per event, no recursion."""

    def __init__(self) -> None:
        self.lines: dict[PathKey, int] = {}
        self.anchors: dict[str, tuple[Any, int]] = {}
        self.stack: list[_Frame] = []
        self.copied = 0
        self.root: Any = None
        self.done = False

    def open(self, event: Any, is_list: bool) -> None:
        line = event.start_mark.line + 1
        tag = event.tag
        if tag not in (None, "!", _CORE + ("seq" if is_list else "map")):
            raise YamlRefused(
                f"unsupported tag '{_tag_name(tag)}' (netsim reads plain YAML data only)",
                line,
                syntax=False,
            )
        stack = self.stack
        if len(stack) >= MAX_DEPTH:
            raise YamlRefused(_too_deep(), line, syntax=False)
        path: PathKey = ()
        if stack:
            top = stack[-1]
            if top.is_list:
                path = (*top.path, len(top.value))
                self.lines[path] = line
            elif top.has_key:
                path = (*top.path, _path_key(top.key))
            else:
                what = "list" if is_list else "mapping"
                raise YamlRefused(f"a mapping key must be a plain value, not a {what}", line)
        stack.append(_Frame([] if is_list else {}, is_list, path, event.anchor))

    def close(self) -> None:
        frame = self.stack.pop()
        if frame.merges:
            self._merge(frame)
        if frame.anchor is not None:
            self.anchors[frame.anchor] = (frame.value, frame.size)
        self.add(frame.value, frame.size, 0)

    def scalar(self, event: Any) -> None:
        """A scalar with a tag or an anchor, or the merge key (the common ones are inline)."""
        line = event.start_mark.line + 1
        if event.tag is None and event.implicit[0] and event.value == "<<":
            top = self.stack[-1] if self.stack else None
            if top is not None and not top.is_list and not top.has_key:
                top.key, top.has_key = _MERGE, True
                top.size += 1
                return
        value = _scalar(event)
        if event.anchor is not None:
            self.anchors[event.anchor] = (value, 1)
        self.add(value, 1, line)

    def alias(self, event: Any) -> None:
        line = event.start_mark.line + 1
        found = self.anchors.get(event.anchor)
        if found is None:
            raise YamlRefused(f"alias '*{event.anchor}' names no anchor defined before it", line)
        value, size = found
        self.copied += size
        if self.copied > MAX_ALIAS_NODES:
            raise YamlRefused(
                f"aliases expand to more than {MAX_ALIAS_NODES:,} values (the limit for one "
                "file; an alias bomb?)",
                line,
                syntax=False,
            )
        if isinstance(value, dict | list):
            value = copy.deepcopy(value)
        self.add(value, size, line)

    def add(self, value: Any, size: int, line: int) -> None:
        """Put a finished value into the open container (``line`` 0: already recorded)."""
        if not self.stack:
            self.root, self.done = value, True
            return
        top = self.stack[-1]
        top.size += size
        container = top.value
        if top.is_list:
            if line:
                self.lines[(*top.path, len(container))] = line
            container.append(value)  # type: ignore[union-attr]
        elif top.has_key:
            top.has_key = False
            if top.key is _MERGE:
                top.merges.append((value, line or self.lines.get(top.path, 0)))
            else:
                container[top.key] = value
        else:
            self._key(top, value, line)

    def _key(self, top: _Frame, key: Any, line: int) -> None:
        if isinstance(key, dict | list):
            raise YamlRefused("a mapping key must be a plain value", line or None)
        path = (*top.path, _path_key(key))
        if key in top.value:
            first = self.lines.get(path)
            where = f" (first at line {first})" if first else ""
            raise YamlRefused(f"duplicate key '{key}'{where}", line or None)
        top.key, top.has_key = key, True
        if line:
            self.lines[path] = line

    def _merge(self, frame: _Frame) -> None:
        """``<<: *base`` (or a list of them): keys not given in the mapping itself."""
        target = frame.value
        assert isinstance(target, dict)
        for value, line in frame.merges:
            sources = value if isinstance(value, list) else [value]
            if not all(isinstance(s, dict) for s in sources):
                raise YamlRefused("'<<' (merge) needs a mapping or a list of mappings", line)
            for source in sources:
                for key, item in source.items():
                    if key not in target:
                        target[key] = item
                        if line:
                            self.lines[(*frame.path, _path_key(key))] = line


def parse_yaml(text: str) -> tuple[Any, dict[PathKey, int]]:
    """Plain data of a one-document YAML (or JSON) text and the line of each path.

    Raises :class:`YamlRefused` for syntax errors and for documents beyond the limits;
    an empty text gives ``None``.
    """
    b = _Builder()
    stack, lines = b.stack, b.lines
    loader = _Loader(text)
    get_event = loader.get_event
    scalar_event, alias_event = yaml.ScalarEvent, yaml.AliasEvent
    starts = {yaml.MappingStartEvent: False, yaml.SequenceStartEvent: True}
    ends = (yaml.MappingEndEvent, yaml.SequenceEndEvent)
    try:
        while (event := get_event()) is not None:
            kind = type(event)
            if kind is scalar_event:
                raw = event.value
                if event.tag is not None or event.anchor is not None or raw == "<<":
                    b.scalar(event)
                    continue
                line = event.start_mark.line + 1
                value = _plain_scalar(raw, line) if event.implicit[0] else raw
                top = stack[-1] if stack else None
                # the common cases inline (this loop is most of a large file's load time)
                if top is not None and top.is_list:
                    top.size += 1
                    lines[(*top.path, len(top.value))] = line
                    top.value.append(value)  # type: ignore[union-attr]
                elif top is not None and top.has_key and top.key is not _MERGE:
                    top.size += 1
                    top.has_key = False
                    top.value[top.key] = value
                else:
                    b.add(value, 1, line)
            elif kind in starts:
                b.open(event, starts[kind])
            elif kind in ends:
                b.close()
            elif kind is alias_event:
                b.alias(event)
            elif kind is yaml.DocumentStartEvent and b.done:
                raise YamlRefused(
                    "expected one document, found a second ('---')", event.start_mark.line + 1
                )
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = None if mark is None else mark.line + 1
        what = str(exc.problem or exc.context or "malformed")
        if "nesting depth" in what:  # libyaml's own limit, met while it scans ahead
            raise YamlRefused(_too_deep(), line, syntax=False) from None
        raise YamlRefused(what, line) from None
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, exc.position) + 1
        raise YamlRefused(f"{exc.reason} (#x{exc.character:04x})", line) from None
    except yaml.YAMLError as exc:
        raise YamlRefused(str(exc)) from None
    finally:
        loader.dispose()
    return b.root, b.lines

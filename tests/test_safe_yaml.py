"""The bounded YAML reader (netsim/safe_yaml.py) and the file reading around it
(netsim/loading.py): YAML 1.2 values, lines, and the limits that make hostile input
cheap to refuse."""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import pytest

from netsim import loading, safe_yaml
from netsim.errors import MAX_REPORTED, InputError, Problem
from netsim.loading import parse_document, read_document
from netsim.safe_yaml import MAX_ALIAS_NODES, MAX_DEPTH, YamlRefused, parse_yaml
from netsim.scenario.schedule import MAX_TRIPS


def _value(text: str) -> Any:
    data, _ = parse_yaml(f"a: {text}\n")
    return data["a"]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        # YAML 1.2 core schema, as ruamel read it before: times and yes/no stay strings
        ("07:00", "07:00"),
        ("1:30", "1:30"),
        ("yes", "yes"),
        ("off", "off"),
        ("2024-01-01", "2024-01-01"),
        ("true", True),
        ("FALSE", False),
        ("~", None),
        ("null", None),
        ("12", 12),
        ("-7", -7),
        ("1_000", 1000),
        ("0x1F", 31),
        ("0o17", 15),
        ("0b101", 5),
        ("4.0e6", 4.0e6),
        ("1e3", 1000.0),
        (".5", 0.5),
        ('"12"', "12"),
        ("'true'", "true"),
        ("!!str 12", "12"),
        ("!!float 3", 3.0),
    ],
)
def test_scalars_resolve_as_yaml_1_2(text: str, expected: Any) -> None:
    got = _value(text)
    assert got == expected
    assert type(got) is type(expected)


@pytest.mark.parametrize(("text", "sign"), [(".inf", 1.0), ("-.inf", -1.0), ("+.Inf", 1.0)])
def test_infinities_are_floats(text: str, sign: float) -> None:
    got = _value(text)
    assert math.isinf(got) and math.copysign(1.0, got) == sign


def test_nan_is_a_float() -> None:
    assert math.isnan(_value(".nan"))


def test_lines_of_keys_and_items() -> None:
    text = "a:\n  b: 1\n  c:\n    - x\n    -\n      d: 2\n"
    data, lines = parse_yaml(text)
    assert data == {"a": {"b": 1, "c": ["x", {"d": 2}]}}
    assert lines[("a",)] == 1
    assert lines[("a", "b")] == 2
    assert lines[("a", "c", 0)] == 4
    assert lines[("a", "c", 1, "d")] == 6


def test_aliases_and_merge_keys_of_normal_files_work() -> None:
    text = (
        "base: &emu {mass_t: 200, length_m: 105}\n"
        "stops: &stops [ALPHA, BETA]\n"
        "long:\n  <<: *emu\n  length_m: 210\n"
        "route: *stops\n"
    )
    data, _ = parse_yaml(text)
    assert data["long"] == {"mass_t": 200, "length_m": 210}  # the mapping's own key wins
    assert data["route"] == ["ALPHA", "BETA"]
    data["route"].append("GAMMA")
    assert data["stops"] == ["ALPHA", "BETA"]  # an alias is a copy, not a shared object


def _alias_bomb(levels: int = 9, width: int = 9) -> str:
    lines = ["a0: &a0 [" + ", ".join(['"lol"'] * width) + "]"]
    for i in range(1, levels + 1):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * width) + "]")
    return "\n".join(lines) + "\n"


def test_alias_bomb_is_refused_quickly() -> None:
    # 9 levels of 9 aliases expand to 9**9 (387 million) strings
    start = time.perf_counter()
    with pytest.raises(InputError) as info:
        parse_document(_alias_bomb(), "bomb.yaml")
    assert time.perf_counter() - start < 2.0
    (problem,) = info.value.problems
    assert f"aliases expand to more than {MAX_ALIAS_NODES:,} values" in problem.message
    assert problem.line is not None


def test_alias_limit_counts_copied_values() -> None:
    # width**levels values copied by the last level alone: just under, then just over
    width = 10
    ok = "a: &a [" + ", ".join(["1"] * (MAX_ALIAS_NODES // (2 * width) - 1)) + "]\n"
    ok += "b: [" + ", ".join(["*a"] * width) + "]\n"
    parse_yaml(ok)
    over = "a: &a [" + ", ".join(["1"] * (MAX_ALIAS_NODES // width)) + "]\n"
    over += "b: [" + ", ".join(["*a"] * width) + "]\n"
    with pytest.raises(YamlRefused, match="aliases expand"):
        parse_yaml(over)


@pytest.mark.parametrize("style", ["flow", "block"])
def test_nesting_limit(style: str) -> None:
    def nested(depth: int) -> str:
        if style == "flow":
            return "[" * depth + "]" * depth
        return "".join("  " * i + "-\n" for i in range(depth - 1)) + "  " * (depth - 1) + "- x\n"

    assert parse_yaml(nested(MAX_DEPTH))[0] is not None
    with pytest.raises(YamlRefused, match=f"nested deeper than {MAX_DEPTH} levels") as info:
        parse_yaml(nested(MAX_DEPTH + 1))
    assert not info.value.syntax


@pytest.mark.parametrize("depth", [1000, 100_000])
def test_very_deep_nesting_is_a_message_not_a_recursion_error(depth: int) -> None:
    for text in ("a: " + "[" * depth + "]" * depth, "{a: " * depth + "1" + "}" * depth):
        with pytest.raises(InputError, match="nested deeper than"):
            parse_document(text, "deep.yaml")


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("a: 1\nb: 2\na: 3\n", "not valid YAML: duplicate key 'a' (first at line 1)"),
        ("? [1, 2]\n: x\n", "mapping key must be a plain value"),
        ("a: !!python/object:os.system x\n", "unsupported tag '!!python/object:os.system'"),
        ("a: !!set {b: null}\n", "unsupported tag '!!set'"),
        ("a: !custom 3\n", "unsupported tag '!custom'"),
        ("a: *nowhere\n", "alias '*nowhere' names no anchor"),
        ("a: &x [*x]\n", "alias '*x' names no anchor"),
        ("a: 1\n---\nb: 2\n", "expected one document"),
        ("a: !!int x\n", "is not a valid !!int"),
        ("a: " + "9" * 5000 + "\n", "too long"),
        ('a: "\x00"\n', "not valid YAML: control characters are not allowed"),
        ("c:\n  <<: 3\n", "'<<' (merge) needs a mapping"),
    ],
)
def test_refused_documents(text: str, expected: str) -> None:
    with pytest.raises(InputError) as info:
        parse_document(text, "f.yaml")
    assert expected in str(info.value)


def test_refused_document_names_the_line() -> None:
    with pytest.raises(InputError) as info:
        parse_document("a: 1\nb:\n  c: 2\n  c: 3\n", "f.yaml")
    assert str(info.value) == "f.yaml:4: not valid YAML: duplicate key 'c' (first at line 3)"


@pytest.mark.parametrize(
    ("text", "line"),
    [('{"a": 1,\n "b": [1, 2\n}', 3), ('{"a": 1,}', 1), ("name: yaml-not-json\n", 1)],
)
def test_broken_json_is_called_json(text: str, line: int) -> None:
    with pytest.raises(InputError) as info:
        parse_document(text, "snapshot.json")
    (problem,) = info.value.problems
    assert problem.message.startswith("not valid JSON: ")
    assert "YAML" not in problem.message
    assert problem.line == line


def test_json_duplicate_key_is_json_error() -> None:
    with pytest.raises(InputError, match=r"x\.json:1: not valid JSON: duplicate key 'a'"):
        parse_document('{"a": 1, "a": 2}', "x.json")


def test_valid_json_has_lines() -> None:
    doc = parse_document('{\n  "a": {\n    "b": [1, 2.5]\n  }\n}\n', "x.json")
    assert doc.data == {"a": {"b": [1, 2.5]}}
    assert doc.line_of(("a", "b", 1)) == 3


def test_file_size_limit(tmp_path: Path) -> None:
    big = tmp_path / "big.yaml"
    with big.open("wb") as f:
        f.truncate(loading.MAX_FILE_BYTES + 1)  # sparse: refused before it is read
    start = time.perf_counter()
    with pytest.raises(InputError) as info:
        read_document(big)
    assert time.perf_counter() - start < 1.0
    message = info.value.problems[0].message
    assert f"larger than the {loading.MAX_FILE_BYTES / 1e6:.0f} MB" in message


def test_directory_and_special_files(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="is a directory"):
        read_document(tmp_path)
    with pytest.raises(InputError, match="not a regular file"):
        read_document("/dev/null")


def test_error_report_is_capped() -> None:
    problems = [Problem("f.yaml", f"x[{i}]", "bad", i + 1) for i in range(MAX_REPORTED + 70)]
    err = InputError(problems, omitted=1000)
    lines = err.report()
    assert len(lines) == MAX_REPORTED + 1
    assert lines[:MAX_REPORTED] == [str(p) for p in problems[:MAX_REPORTED]]
    assert lines[-1] == "… and 1,070 more"
    assert str(err) == "\n".join(lines)
    assert InputError(problems[:3]).report() == [str(p) for p in problems[:3]]


def test_module_constants_are_documented() -> None:
    doc = (Path(__file__).resolve().parents[1] / "docs" / "scenario.md").read_text()
    for name, value in [
        ("MAX_FILE_BYTES", f"{loading.MAX_FILE_BYTES / 1e6:.0f} MB"),
        ("MAX_DEPTH", str(safe_yaml.MAX_DEPTH)),
        ("MAX_ALIAS_NODES", f"{safe_yaml.MAX_ALIAS_NODES:,}"),
        ("MAX_REPORTED", str(MAX_REPORTED)),
        ("MAX_TRIPS", f"{MAX_TRIPS:,}"),
    ]:
        assert f"`{name}` = {value}" in doc, name

"""Safe YAML loading: core-schema scalars, node lines, and every limit and rejection."""

from __future__ import annotations

import math

import pytest

from pipeline.exceptions import InputError
from pipeline.tasks.files import MAX_BYTES
from pipeline.tasks.safe_yaml import MAX_DEPTH, MAX_NODES, load_yaml


def test_scalars_follow_the_yaml_1_2_core_schema() -> None:
    doc = load_yaml(
        "a: [1.5, 1e-3, -2, 0x1f, 0o17, 010, .inf, -.inf, true, False, null, ~, yes, on, '12', 2020-01-01]\nb:\n"
    )
    values = doc.data["a"]  # type: ignore[index, call-overload]
    assert values[:6] == [1.5, 0.001, -2, 31, 15, 10]
    assert values[6] == math.inf and values[7] == -math.inf
    assert values[8:12] == [True, False, None, None]
    assert values[12:] == ["yes", "on", "12", "2020-01-01"]  # YAML 1.1 booleans and dates stay text
    assert doc.data["b"] is None  # type: ignore[index, call-overload]
    nan = load_yaml("a: .nan\n").data["a"]  # type: ignore[index, call-overload]
    assert isinstance(nan, float) and math.isnan(nan)


def test_explicit_core_tags_are_honoured() -> None:
    assert load_yaml("a: !!str 12\nb: !!float 1\n").data == {"a": "12", "b": 1.0}


def test_every_value_and_key_keeps_its_line() -> None:
    doc = load_yaml("name: x\npose:\n  position_m:\n    - 1\n    - 2\n  kind: mill\n")
    assert doc.value_lines[()] == 1
    assert doc.value_lines[("pose",)] == 3  # a block mapping starts at its first key
    assert doc.key_lines[("pose",)] == 2
    assert doc.value_lines[("pose", "position_m", 1)] == 5
    assert doc.line_of(("pose", "kind")) == 6
    assert doc.line_of(("pose", "missing", 3)) == 3  # nearest recorded ancestor
    assert doc.value_at(("pose", "position_m", 0)) == 1
    assert doc.value_at(("pose", "position_m", 7)) is None


def test_an_alias_is_expanded_and_located_where_it_is_used() -> None:
    doc = load_yaml("w: &w\n  f: [1, 2]\np:\n  - a: *w\n")
    assert doc.data == {"w": {"f": [1, 2]}, "p": [{"a": {"f": [1, 2]}}]}
    assert doc.value_lines[("p", 0, "a")] == 4  # the alias
    assert doc.value_lines[("p", 0, "a", "f")] == 2  # the anchored text it repeats


def test_utf8_byte_order_mark_is_accepted() -> None:
    assert load_yaml("\ufeffa: 1\n".encode()).data == {"a": 1}


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        ("a: [1, 2\nb: 3\n", 2, "malformed YAML: .*expected ',' or ']'"),
        ("a:\n\tb: 1\n", 2, r"malformed YAML: .*'\\t'"),
        ("a: 1\n---\nb: 2\n", 2, "expected a single document"),
        ("a: 1\nb: 2\na: 3\n", 3, r"duplicate key 'a' \(first given on line 1\)"),
        ("a: 1\nb: !!python/object/apply:os.system ['echo']\n", 2, r"Python object tags \(!!python/object/apply:os"),
        ("a: !!python/name:builtins.eval\n", 1, r"Python object tags \(!!python/name:builtins\.eval\) are not allowed"),
        ("x: 1\n? !!python/tuple [1, 2]\n: 3\n", 2, "Python object tags"),
        ("a: !!binary aGVsbG8=\n", 1, r"tag !!binary is not supported"),
        ("a: !!timestamp 2020-01-01\n", 1, r"tag !!timestamp is not supported"),
        ("a: !custom 3\n", 1, "tag !custom is not supported"),
        ("base: &b {x: 1}\nc:\n  <<: *b\n", 3, r"merge keys \(<<\) are not supported"),
        ("a: &a [1, *a]\n", 1, "recursive alias"),
        ("1: a\n", 1, "mapping keys must be plain text"),
        ("[1]: a\n", 1, "mapping keys must be plain text"),
        ("a: !!int x\n", 1, r"'x' is not a valid !!int value"),
        ("# only a comment\n", 1, "holds no YAML document"),
        ("a: " + "[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1) + "\n", 1, f"nested more than {MAX_DEPTH} levels"),
    ],
)  # fmt: skip
def test_rejections_name_the_line(text: str, line: int, message: str) -> None:
    with pytest.raises(InputError, match=message) as caught:
        load_yaml(text, "f.yaml")
    assert caught.value.file == "f.yaml"
    assert caught.value.line == line
    assert str(caught.value).startswith(f"f.yaml:{line}: ")


def test_billion_laughs_stops_at_the_node_budget_on_the_alias_line() -> None:
    rows = ["l0: &l0 [x, x, x, x, x, x, x, x, x, x]"]
    rows += [f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 10) + "]" for i in range(1, 9)]
    with pytest.raises(InputError, match=f"expands to more than {MAX_NODES} values through aliases") as caught:
        load_yaml("\n".join(rows) + "\n", "laughs.yaml")
    # Rows l0..l4 expand to 11 + 111 + ... + 111 111 = 123 455 values; row l5 (line 6)
    # would add 1 111 111 and crosses the budget of 200 000.
    assert caught.value.line == 6


def test_aliases_within_the_budget_are_fine() -> None:
    rows = ["l0: &l0 [x, x, x, x, x, x, x, x, x, x]", "l1: &l1 [" + ", ".join(["*l0"] * 10) + "]"]
    data = load_yaml("\n".join(rows) + "\n").data
    assert len(data["l1"]) == 10 and data["l1"][9] == ["x"] * 10  # type: ignore[index, call-overload]


def test_non_utf8_bytes_name_the_line() -> None:
    with pytest.raises(InputError, match=r"not valid UTF-8 \(byte 0xff at offset 10\)") as caught:
        load_yaml(b"a: 1\nb: 'x\xff'\n", "bytes.yaml")
    assert caught.value.line == 2


def test_size_limit_of_text() -> None:
    big = "a: " + "x" * MAX_BYTES + "\n"
    with pytest.raises(InputError, match=f"larger than the limit of {MAX_BYTES} bytes"):
        load_yaml(big, "big.yaml")


def test_a_missing_space_after_a_colon_gets_a_hint_and_a_caret() -> None:
    text = "name: t\nlimits:\n  max_joint_step_deg:20\n  max_parameter_step_deg: 10\n"
    with pytest.raises(InputError, match=r"^t.yaml:4: malformed YAML: mapping values are not allowed here") as caught:
        load_yaml(text, "t.yaml")
    message = caught.value.message
    assert "every key has a space after its colon" in message
    assert message.endswith("\n      max_parameter_step_deg: 10\n                            ^")

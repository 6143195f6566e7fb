"""row_texts and RowTable: the canonical JSON of every row, compact or indented, whatever the rows hold."""

from __future__ import annotations

import json
import math
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline.record.json_codec import canonical_bytes, indented_bytes_with_rows
from pipeline.record.json_rows import RowTable, row_texts

_SCALARS = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False),
    st.integers(-(2**70), 2**70),
    st.booleans(),
    st.none(),
    st.text(alphabet='ab%s"\\é\n', max_size=4),
)
_VALUES = st.recursive(
    _SCALARS,
    lambda inner: st.one_of(st.lists(inner, max_size=3), st.dictionaries(st.sampled_from("xyz%"), inner, max_size=3)),
    max_leaves=8,
)
_KEYS = st.sampled_from(["name", "q_rad", "beta", "null_reasons", "%s", "é", 'a"b'])


def _rows() -> st.SearchStrategy[list[dict[str, Any]]]:
    """Rows that mostly share their keys and the kinds of their fields, as pose rows do."""
    shape = st.dictionaries(_KEYS, st.sampled_from(["float", "int", "list3", "any", "floats0"]), max_size=5)

    def rows_of(kinds: dict[str, str]) -> st.SearchStrategy[list[dict[str, Any]]]:
        field = {
            "float": st.floats(allow_nan=False, allow_infinity=False),
            "int": st.integers(-5, 5),
            "list3": st.lists(st.floats(allow_nan=False, allow_infinity=False, width=32), min_size=3, max_size=3),
            "any": _VALUES,
            "floats0": st.just([]),
        }
        row = st.fixed_dictionaries({key: field[kind] for key, kind in kinds.items()})
        return st.lists(st.one_of(row, st.dictionaries(_KEYS, _VALUES, max_size=4)), max_size=6)

    return shape.flatmap(rows_of)


@settings(max_examples=300, deadline=None)
@given(rows=_rows())
def test_compact_rows_are_canonical_bytes(rows: list[dict[str, Any]]) -> None:
    assert [text.encode("utf-8") for text in row_texts(rows)] == [canonical_bytes(row) for row in rows]


@settings(max_examples=300, deadline=None)
@given(rows=_rows())
def test_an_indented_table_is_json_dumps_text(rows: list[dict[str, Any]]) -> None:
    document = {"poses": rows, "other": [1.5, None]}
    expected = json.dumps(document, sort_keys=True, allow_nan=False, ensure_ascii=False, indent=2) + "\n"
    assert canonical_bytes(document, indent=2) == expected.encode("utf-8")


def _dumps(document: dict[str, Any]) -> bytes:
    return (json.dumps(document, sort_keys=True, allow_nan=False, ensure_ascii=False, indent=2) + "\n").encode()


@settings(max_examples=300, deadline=None)
@given(rows=_rows(), compact_first=st.booleans())
def test_one_table_laid_out_both_ways_gives_each_layout_s_text(rows: list[dict[str, Any]], compact_first: bool) -> None:
    # summary.json and the /plan/poses messages share one table: the order they are written in must not matter
    document = {"poses": rows, "other": [1.5, None], "z": {"poses": 1}}
    table = RowTable(rows)
    compact = [canonical_bytes(row) for row in rows]
    if compact_first:
        assert [text.encode() for text in table.texts()] == compact
    assert indented_bytes_with_rows(document, "poses", table) == _dumps(document)
    assert [text.encode() for text in table.texts()] == compact
    assert indented_bytes_with_rows(document, "poses", table) == canonical_bytes(document, indent=2)


def test_an_empty_table_writes_an_empty_list() -> None:
    document: dict[str, Any] = {"poses": [], "a": 1}
    assert indented_bytes_with_rows(document, "poses", RowTable([])) == _dumps(document)


def test_a_table_of_other_rows_is_refused() -> None:
    with pytest.raises(ValueError, match="the table holds 1 rows, the object's 'poses' 2"):
        indented_bytes_with_rows({"poses": [{"x": 1}, {"x": 2}]}, "poses", RowTable([{"x": 1}]))


def test_pose_like_rows_with_and_without_null_reasons() -> None:
    rows: list[dict[str, Any]] = [
        {"name": f"p{i}", "q_rad": [0.1 * i, -0.0, 5e-324], "lambda_sat": 2.5 + i, "singular": [False, i == 1]}
        for i in range(4)
    ]
    rows[2] = {**rows[2], "lambda_sat": None, "null_reasons": {"lambda_sat": "inf"}}
    rows[3]["q_rad"] = [1e300, 1e300, 1e300]  # a column whose sum overflows: checked value by value
    assert [t.encode() for t in row_texts(rows)] == [canonical_bytes(row) for row in rows]
    assert row_texts(rows, "  ", "  ")[2].startswith(
        '{\n    "lambda_sat": null,\n    "name": "p2",\n    "null_reasons": {'
    )


@pytest.mark.parametrize("bad", [math.inf, math.nan])
def test_a_non_finite_float_is_refused_as_json_dumps_refuses_it(bad: float) -> None:
    rows = [{"x": 1.0}, {"x": bad}]
    with pytest.raises(ValueError, match="Out of range float values are not JSON compliant"):
        row_texts(rows)
    with pytest.raises(ValueError, match="Out of range float values are not JSON compliant"):
        canonical_bytes({"rows": rows}, indent=2)


def test_a_row_that_is_not_an_object_is_refused() -> None:
    with pytest.raises(TypeError, match="row 1 is a list, not a JSON object"):
        row_texts([{"x": 1}, [1]])  # type: ignore[list-item]

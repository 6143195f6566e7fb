"""Canonical JSON: non-finite floats become null with a reason; bytes are stable."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline.record import json_codec
from pipeline.record.json_codec import canonical_bytes, decode, json_ready


def test_non_finite_floats_are_nulled_with_reasons_in_their_object() -> None:
    value = {
        "a": math.inf,
        "b": [1.0, -math.inf, math.nan],
        "inner": {"c": np.float64(np.nan), "d": np.int64(3)},
        "rows": [{"x": math.inf}, {"x": 1.5}],
    }
    out = json_ready(value)
    assert out["a"] is None and out["b"] == [1.0, None, None]
    assert out["null_reasons"] == {"a": "inf", "b/1": "-inf", "b/2": "nan"}
    assert out["inner"] == {"c": None, "d": 3, "null_reasons": {"c": "nan"}}
    assert out["rows"] == [{"x": None, "null_reasons": {"x": "inf"}}, {"x": 1.5}]
    assert type(out["inner"]["d"]) is int


def test_json_ready_is_idempotent_and_keeps_existing_reasons() -> None:
    once = json_ready({"a": math.inf, "m": np.arange(3.0)})
    assert json_ready(once) == once
    assert once["m"] == [0.0, 1.0, 2.0]


def test_numpy_arrays_and_nested_lists_get_index_paths() -> None:
    out = json_ready({"grid": np.array([[1.0, np.inf], [np.nan, 2.0]])})
    assert out["grid"] == [[1.0, None], [None, 2.0]]
    assert out["null_reasons"] == {"grid/0/1": "inf", "grid/1/0": "nan"}


def test_non_finite_outside_an_object_and_unknown_types_are_refused() -> None:
    with pytest.raises(ValueError, match="non-finite floats outside any JSON object"):
        json_ready([1.0, math.nan])
    with pytest.raises(TypeError, match="set at 'bad' is not JSON-ready"):
        json_ready({"bad": {1, 2}})
    with pytest.raises(TypeError, match="keys must be strings"):
        json_ready({1: 2.0})


def test_canonical_bytes_sort_keys_and_round_trip_floats_exactly() -> None:
    rng = np.random.default_rng(3)
    values = rng.normal(size=50).tolist()
    doc = {"z": values, "a": {"y": 1, "b": "µm"}}
    compact = canonical_bytes(doc)
    assert compact.startswith(b'{"a":{"b":"\xc2\xb5m","y":1},"z":[')
    assert decode(compact)["z"] == values  # shortest repr round-trips bit for bit
    indented = canonical_bytes(doc, indent=2)
    assert indented.endswith(b"}\n") and decode(indented) == doc
    assert canonical_bytes(json_ready(doc)) == canonical_bytes(json_ready(dict(reversed(list(doc.items())))))


def test_decode_refuses_nan_literals() -> None:
    with pytest.raises(ValueError, match="non-standard JSON number NaN"):
        decode(b'{"x": NaN}')


@pytest.mark.parametrize("hidden", [math.inf, -math.inf, math.nan])
def test_table_rows_checked_as_one_run_still_name_the_cell(hidden: float) -> None:
    rows = np.random.default_rng(4).normal(size=(30, 8)).tolist()
    rows[7][3] = None  # an infeasible cell stays null without a reason
    expected = [list(row) for row in rows]
    rows[21][5] = hidden
    out = json_ready({"values": rows})
    expected[21][5] = None
    assert out["values"] == expected
    assert out["null_reasons"] == {"values/21/5": json_ready({"x": hidden})["null_reasons"]["x"]}


def test_finite_floats_whose_sum_overflows_are_kept() -> None:
    out = json_ready({"big": [1e308, 1e308, None], "rows": [[1e308], [1e308]]})
    assert out == {"big": [1e308, 1e308, None], "rows": [[1e308], [1e308]]}
    assert type(json_ready({"f": [np.float64(1.5)]})["f"][0]) is float


_JSON_VALUES = st.recursive(
    st.none()
    | st.booleans()
    | st.integers()
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(alphabet=st.characters(codec="utf-8")),
    lambda children: (
        st.lists(children, max_size=4)
        | st.dictionaries(st.text(alphabet=st.characters(codec="utf-8"), max_size=5), children, max_size=4)
    ),
    max_leaves=30,
)


@settings(max_examples=300, deadline=None)
@given(_JSON_VALUES, st.sampled_from([1, 2, 4]))
def test_indented_bytes_are_those_of_the_standard_library(value: object, indent: int) -> None:
    expected = json.dumps(value, sort_keys=True, allow_nan=False, ensure_ascii=False, indent=indent) + "\n"
    assert canonical_bytes(value, indent=indent) == expected.encode("utf-8")


def test_indented_bytes_refuse_what_json_cannot_hold() -> None:
    with pytest.raises(ValueError, match="Out of range float values are not JSON compliant"):
        canonical_bytes({"a": [1.0, math.inf]}, indent=2)
    with pytest.raises(TypeError, match="keys must be strings"):
        canonical_bytes({"a": {1: 2.0}}, indent=2)
    with pytest.raises(TypeError, match="ndarray is not JSON serializable"):
        canonical_bytes([np.zeros(2)], indent=2)


_FIELD = st.one_of(
    st.floats(width=32),  # with ±inf and NaN
    st.integers(-3, 3),
    st.booleans(),
    st.none(),
    st.text(max_size=2),
    st.lists(st.floats(width=32), max_size=3),
    st.lists(st.lists(st.floats(allow_nan=False, allow_infinity=False), max_size=3), max_size=2),
    st.lists(st.integers(0, 3), max_size=2),
    st.dictionaries(st.sampled_from("ab"), st.floats(width=32), max_size=2),
)


def _item_by_item(value: object) -> object:
    """json_ready without the column-by-column path for tables: each object converted alone."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(json_codec, "_plain_table", lambda items: None)
        return json_ready(value)


def _aliases(a: object, b: object) -> bool:
    """Whether a list or object of ``a`` is the same Python object as the one at its place in ``b``."""
    if isinstance(a, (list, dict)) and a is b:
        return True
    if isinstance(a, dict) and isinstance(b, dict):
        return any(_aliases(a[key], b[key]) for key in a if key in b)
    if isinstance(a, list) and isinstance(b, list):
        return any(_aliases(x, y) for x, y in zip(a, b, strict=False))
    return False


@settings(max_examples=300, deadline=None)
@given(
    keys=st.lists(st.sampled_from(["name", "position_m", "rotation", "x"]), unique=True, max_size=4),
    data=st.data(),
)
def test_a_table_converted_column_by_column_equals_one_converted_object_by_object(
    keys: list[str], data: st.DataObject
) -> None:
    # the task's poses: objects with the same keys, converted at once when every field is plain
    fields = {"float": st.floats(allow_nan=False, allow_infinity=False), "int": st.integers(-3, 3), "any": _FIELD}
    row = st.fixed_dictionaries({key: fields[data.draw(st.sampled_from(sorted(fields)), label=key)] for key in keys})
    rows = data.draw(st.lists(st.one_of(row, st.dictionaries(st.sampled_from(keys or ["x"]), _FIELD)), max_size=5))
    document = {"poses": rows, "n": 1}
    got = json_ready(document)
    assert repr(got) == repr(_item_by_item(document))  # repr: NaN-free, types and key order shown
    assert not _aliases(got, document)


def test_a_plain_table_of_task_poses_is_copied_not_shared() -> None:
    rows = [{"name": f"p{i}", "position_m": [0.1 * i, 0.0, 0.5], "rotation": [[1.0, 0.0], [0.0, 1.0]], "wrench": None}
            for i in range(3)]  # fmt: skip
    assert json_codec._plain_table(rows) is not None  # taken column by column
    assert json_codec._plain_table([*rows, {**rows[0], "null_reasons": {"x": "nan"}}]) is None
    got = json_ready({"poses": rows})["poses"]
    assert got == rows and got is not rows
    assert all(a is not b and a["position_m"] is not b["position_m"] for a, b in zip(got, rows, strict=True))
    assert all(a["rotation"][0] is not b["rotation"][0] for a, b in zip(got, rows, strict=True))

"""Canonical JSON for everything the record stage writes.

Two rules make the files reviewable and byte-stable:

- Non-finite floats never reach a file. :func:`json_ready` replaces each ``inf``,
  ``-inf`` or ``nan`` with ``null`` and records why in a ``null_reasons`` object of the
  enclosing JSON object, keyed by the field's path relative to that object
  (``"lambda_sat"``, ``"values/3"``), valued ``"inf"``, ``"-inf"`` or ``"nan"``.
- Keys are sorted and floats are written with Python's shortest round-trip
  representation, so the same values always give the same bytes.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from itertools import chain
from json.encoder import encode_basestring
from typing import Any

import numpy as np

from pipeline.record.json_rows import SCALAR_TEXT, RowTable, row_texts

NULL_REASONS = "null_reasons"

JsonValue = Any


def _reason(value: float) -> str:
    if math.isnan(value):
        return "nan"
    return "inf" if value > 0 else "-inf"


def _path(here: str, index: int) -> str:
    return f"{here}/{index}" if here else str(index)


def _convert(value: Any, here: str, reasons: dict[str, str]) -> JsonValue:
    """Convert ``value``; non-finite floats below it are reported into ``reasons``."""
    kind = type(value)
    if kind is float:
        if math.isfinite(value):
            return value
        reasons[here] = _reason(value)
        return None
    if kind is list or kind is tuple:
        return _convert_sequence(value, here, reasons)
    if value is None or kind is str or kind is int or kind is bool:
        return value
    if isinstance(value, Mapping):
        return _convert_object(value)
    if isinstance(value, np.ndarray):
        if value.dtype.kind == "f" and np.isfinite(value).all():
            return value.tolist()
        return _convert_sequence(value.tolist(), here, reasons)
    if isinstance(value, (list, tuple)):
        return _convert_sequence(value, here, reasons)
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return _convert(float(value), here, reasons)
    if isinstance(value, str):
        return str(value)
    raise TypeError(f"{type(value).__name__} at {here or '<root>'!r} is not JSON-ready")


_PLAIN_NUMBERS = frozenset({float, type(None)})
_LIST = frozenset({list})


def _finite_numbers(items: Sequence[Any], kinds: set[type]) -> bool:
    """Whether ``items``, of the types ``kinds``, are floats and ``None`` with every float finite."""
    if not kinds <= _PLAIN_NUMBERS:
        return False
    numbers = items if type(None) not in kinds else [item for item in items if item is not None]
    return math.isfinite(sum(numbers))  # a NaN or an infinity makes the sum non-finite


_PLAIN_SCALARS = frozenset({str, int, bool, type(None)})
_PLAIN_FIELDS = _PLAIN_SCALARS | {float}
_DICT = frozenset({dict})


def _plain_column(values: list[Any]) -> bool:
    """Whether ``json_ready`` leaves every value of a table column as it is (up to copying lists):
    scalars with every float finite, or lists (and ``None``) of finite floats or of lists of them."""
    kinds = set(map(type, values))
    if kinds <= _PLAIN_FIELDS:
        floats = values if kinds == {float} else [value for value in values if type(value) is float]
        return math.isfinite(sum(floats))
    if not kinds <= {list, type(None)}:
        return False
    flat = list(chain.from_iterable(value for value in values if value is not None))
    inner = set(map(type, flat))
    if inner == _LIST:
        flat = list(chain.from_iterable(flat))
        inner = set(map(type, flat))
    return inner <= {float} and math.isfinite(sum(flat))


def _copied(value: Any) -> Any:
    """A plain field as ``json_ready`` returns it: lists (and lists of lists) copied."""
    if type(value) is not list:
        return value
    return [list(item) for item in value] if value and type(value[0]) is list else list(value)


def _plain_table(items: Sequence[dict[Any, Any]]) -> list[dict[str, JsonValue]] | None:
    """Objects with the same string keys whose every column :func:`_plain_column` passes (the task's
    poses), converted column by column: what item-by-item conversion gives. ``None`` otherwise."""
    keys = tuple(items[0])
    if NULL_REASONS in keys or not all(type(key) is str for key in keys) or any(tuple(item) != keys for item in items):
        return None
    if not all(_plain_column([item[key] for item in items]) for key in keys):
        return None
    return [{key: _copied(value) for key, value in item.items()} for item in items]


def _convert_sequence(items: Sequence[Any], here: str, reasons: dict[str, str]) -> list[JsonValue]:
    """A list or tuple as a list. A run of plain floats and ``None`` (a heat-map column) is
    checked at once (its sum is finite only if every float is), a table of plain objects column
    by column; otherwise item by item, the common items taking no call and an item's path built
    only when it is needed."""
    kinds = set(map(type, items))
    if kinds <= _PLAIN_NUMBERS and _finite_numbers(items, kinds):
        return list(items)
    if kinds == _LIST:  # rows of a table: checked as one run
        flat = list(chain.from_iterable(items))
        if _finite_numbers(flat, set(map(type, flat))):
            return [list(row) for row in items]
    if kinds == _DICT:
        table = _plain_table(items)
        if table is not None:
            return table
    out: list[JsonValue] = []
    append = out.append
    for index, item in enumerate(items):
        kind = type(item)
        if (kind is float and math.isfinite(item)) or item is None or kind is int or kind is str or kind is bool:
            append(item)
        else:
            append(_convert(item, _path(here, index), reasons))
    return out


def _convert_object(value: Mapping[Any, Any]) -> dict[str, JsonValue]:
    reasons: dict[str, str] = dict(value.get(NULL_REASONS) or {})
    out: dict[str, JsonValue] = {}
    for key, item in value.items():
        if key == NULL_REASONS:
            continue
        if not isinstance(key, str):
            raise TypeError(f"JSON object keys must be strings, got {key!r}")
        kind = type(item)
        if (kind is float and math.isfinite(item)) or item is None or kind is str or kind is int or kind is bool:
            out[key] = item  # the common fields take no call
        else:
            out[key] = _convert(item, key, reasons)
    if reasons:
        out[NULL_REASONS] = dict(sorted(reasons.items()))
    return out


def json_ready(value: object) -> JsonValue:
    """``value`` as plain JSON types, non-finite floats nulled with their reasons.

    Accepts mappings with string keys, lists, tuples, numpy arrays and scalars,
    Python numbers, strings, booleans and ``None``. Idempotent: an object that
    already carries ``null_reasons`` keeps them.
    """
    if isinstance(value, Mapping):
        return _convert_object(value)
    reasons: dict[str, str] = {}
    out = _convert(value, "", reasons)
    if reasons:
        raise ValueError(f"non-finite floats outside any JSON object at {sorted(reasons)}")
    return out


class Nulled:
    """The floats of one JSON object as they are written, and why those that are null are.

    ``number`` and ``numbers`` give each value as :func:`json_ready` writes it (``None``
    for ``inf``, ``-inf`` and ``nan``) and record the reason under the field's path, so a
    model built from them carries the same ``null_reasons`` as its JSON object would.
    """

    def __init__(self) -> None:
        self.reasons: dict[str, str] = {}

    def number(self, key: str, value: float) -> float | None:
        """``value`` as a finite float, or ``None`` with its reason recorded at ``key``."""
        number = float(value)
        if math.isfinite(number):
            return number
        self.reasons[key] = _reason(number)
        return None

    def numbers(self, key: str, values: Iterable[float]) -> list[float | None]:
        """Each of ``values`` as :meth:`number` gives it, at ``key/i``."""
        return [self.number(f"{key}/{index}", value) for index, value in enumerate(values)]


def _scalar_text(value: JsonValue) -> str:
    """A number, string, boolean or ``None`` as :func:`json.dumps` writes it (``TypeError`` for anything else)."""
    text = SCALAR_TEXT.get(type(value))
    if text is None:
        raise TypeError(f"Object of type {type(value).__name__} is not JSON serializable")
    return text(value)


def _indented(value: JsonValue, step: str, here: str, out: list[str]) -> None:
    """Append the indented JSON text of ``value`` at indentation ``here`` to ``out``, as
    ``json.dumps(sort_keys=True, ensure_ascii=False, indent=len(step))`` writes it; a list of
    scalars (a series of 10⁴ values) is joined at once."""
    kind = type(value)
    inner = here + step
    if (kind is list or kind is tuple) and value:
        kinds = set(map(type, value))
        if kinds <= SCALAR_TEXT.keys():
            finite_floats = kinds == {float} and math.isfinite(sum(value))  # a series: no call per value
            texts = map(float.__repr__ if finite_floats else _scalar_text, value)
            out.append("[\n" + inner + (",\n" + inner).join(texts) + "\n" + here + "]")
            return
        if kinds == {dict}:  # a table (the pose rows): written column by column
            rows = row_texts(value, inner, step, lambda item, at: _indented_text(item, step, at))
            out.append("[\n" + inner + (",\n" + inner).join(rows) + "\n" + here + "]")
            return
        out.append("[\n" + inner)
        for index, item in enumerate(value):
            if index:
                out.append(",\n" + inner)
            _indented(item, step, inner, out)
        out.append("\n" + here + "]")
    elif kind is dict and value:
        _indented_object(value, step, here, out, {})
    elif kind is list or kind is tuple:
        out.append("[]")
    elif kind is dict:
        out.append("{}")
    else:
        out.append(_scalar_text(value))


def _indented_object(
    value: dict[str, JsonValue], step: str, here: str, out: list[str], written: dict[str, str]
) -> None:
    """Append the indented text of the non-empty object ``value`` (see :func:`_indented`), the fields
    in ``written`` as the texts given there."""
    inner = here + step
    out.append("{\n" + inner)
    for index, key in enumerate(sorted(value)):
        if type(key) is not str:
            raise TypeError(f"JSON object keys must be strings, got {key!r}")
        out.append(("," + "\n" + inner if index else "") + encode_basestring(key) + ": ")
        if key in written:
            out.append(written[key])
        else:
            _indented(value[key], step, inner, out)
    out.append("\n" + here + "}")


def _indented_text(value: JsonValue, step: str, here: str) -> str:
    out: list[str] = []
    _indented(value, step, here, out)
    return "".join(out)


def canonical_bytes(value: JsonValue, *, indent: int | None = None) -> bytes:
    """UTF-8 JSON of an already JSON-ready value: sorted keys, no NaN, newline-terminated
    when indented (a file), compact otherwise (a message). Both are the bytes of
    :func:`json.dumps` (``sort_keys=True, allow_nan=False, ensure_ascii=False``); the
    indented text is built here, since the standard library writes it in pure Python."""
    if indent is None:
        text = json.dumps(value, sort_keys=True, allow_nan=False, ensure_ascii=False, separators=(",", ":"))
        return text.encode("utf-8")
    out: list[str] = []
    _indented(value, " " * indent, "", out)
    return ("".join(out) + "\n").encode("utf-8")


def indented_bytes_with_rows(value: dict[str, JsonValue], key: str, table: RowTable, *, indent: int = 2) -> bytes:
    """``canonical_bytes(value, indent=indent)`` of an object whose field ``key`` is the list of rows
    of ``table`` (:class:`~pipeline.record.json_rows.RowTable`), the rows written from the table's
    column texts (shared with the rows' other layouts). An empty list is written as it is."""
    rows = value[key]
    if not (type(rows) is list and rows):
        return canonical_bytes(value, indent=indent)
    step = " " * indent
    inner = step + step
    texts = table.texts(inner, step, lambda item, at: _indented_text(item, step, at))
    if len(texts) != len(rows):
        raise ValueError(f"the table holds {len(texts)} rows, the object's {key!r} {len(rows)}")
    out: list[str] = []
    _indented_object(value, step, "", out, {key: "[\n" + inner + (",\n" + inner).join(texts) + "\n" + step + "]"})
    return ("".join(out) + "\n").encode("utf-8")


def _reject_constant(name: str) -> float:
    raise ValueError(f"non-standard JSON number {name}")


MAX_DEPTH = 32  # the deepest message of this project nests 6 levels; task documents about 5
MAX_DOCUMENT_BYTES = 64 << 20  # one message; the largest (a URDF, a heat-map column) is far smaller


def _depth_exceeds(value: JsonValue, limit: int) -> bool:
    """Whether ``value`` nests lists and objects deeper than ``limit`` (iterative, no recursion)."""
    stack: list[tuple[JsonValue, int]] = [(value, 1)]
    while stack:
        item, depth = stack.pop()
        children = item.values() if isinstance(item, dict) else item if isinstance(item, list) else ()
        for child in children:
            if isinstance(child, (dict, list)):
                if depth + 1 > limit:
                    return True
                stack.append((child, depth + 1))
    return False


def decode(data: bytes, *, max_depth: int = MAX_DEPTH, max_bytes: int = MAX_DOCUMENT_BYTES) -> JsonValue:
    """Parse UTF-8 JSON bytes, refusing ``NaN``/``Infinity`` literals, documents larger
    than ``max_bytes`` and nesting deeper than ``max_depth`` (``ValueError`` for each)."""
    if len(data) > max_bytes:
        raise ValueError(f"the JSON document is {len(data)} bytes, more than the limit of {max_bytes}")
    try:
        value = json.loads(data.decode("utf-8"), parse_constant=_reject_constant)
    except RecursionError:
        raise ValueError(f"the JSON document nests deeper than the limit of {max_depth} levels") from None
    if isinstance(value, (dict, list)) and _depth_exceeds(value, max_depth):
        raise ValueError(f"the JSON document nests deeper than the limit of {max_depth} levels")
    return value

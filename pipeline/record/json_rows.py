"""Canonical JSON of many objects that share their keys (the pose rows), written column by column.

The pose rows of a run (``summary["poses"]``, the ``/plan/poses`` messages) are objects
with the same keys, each field of the same kind at every pose. :func:`row_texts` writes
the text of every row as :func:`~pipeline.record.json_codec.canonical_bytes` writes it,
compact or indented, without walking each row: rows with the same keys in the same
order are a group; for each field of a group the texts of all its values are written at
once (``float.__repr__`` over the column, one finiteness check per column), and each row
is one ``%`` of the group's format. A field that is not a column of scalars or of
equally long lists of scalars (a ``null_reasons`` object, a list of points) is written
per row by the general encoder. Errors are those of ``canonical_bytes``: ``ValueError``
for a non-finite float, ``TypeError`` for a value JSON cannot hold or a key that is not
a string.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from itertools import chain
from json.encoder import encode_basestring
from typing import Any

_COMPACT = {"sort_keys": True, "allow_nan": False, "ensure_ascii": False, "separators": (",", ":")}


def _float_text(value: float) -> str:
    if not math.isfinite(value):
        raise ValueError(f"Out of range float values are not JSON compliant: {value!r}")
    return float.__repr__(value)


# The JSON text of each plain scalar type (finite floats only), shared with :mod:`pipeline.record.json_codec`.
SCALAR_TEXT: dict[type, Callable[[Any], str]] = {
    float: _float_text,
    int: int.__repr__,
    bool: lambda value: "true" if value else "false",
    str: encode_basestring,
    type(None): lambda value: "null",
}


def _scalar_texts(values: Sequence[Any]) -> list[str] | None:
    """The JSON text of each value when all are scalars (``None`` when one is not)."""
    kinds = set(map(type, values))
    if not kinds <= SCALAR_TEXT.keys():
        return None
    if kinds == {float} and math.isfinite(sum(values)):  # a column of finite floats: no call per value
        return list(map(float.__repr__, values))
    if len(kinds) == 1:
        return list(map(SCALAR_TEXT[kinds.pop()], values))
    return [SCALAR_TEXT[type(value)](value) for value in values]


Nested = Callable[[Any, str], str]  # the general encoder: a value's text, its first line at indentation ``here``


def _compact(value: Any, here: str) -> str:
    return json.dumps(value, **_COMPACT)  # type: ignore[arg-type]


class _Layout:
    """Where the texts of a group go: compact (``step`` None) or indented at ``here``."""

    def __init__(self, here: str, step: str | None, nested: Nested) -> None:
        self.here, self.step, self.nested = here, step, nested
        self.inner = here + (step or "")

    def value_text(self, value: Any, depth: int) -> str:
        """The general encoder's text of ``value`` at ``depth`` levels below the row."""
        return self.nested(value, self.here + (self.step or "") * depth)

    def row_format(self, keys: list[str], widths: list[int | None]) -> str:
        """The ``%`` format of a row: one ``%s`` per scalar (``None`` width) or per list element."""
        if not keys:
            return "{}"
        fields = []
        for key, width in zip(keys, widths, strict=True):
            name = encode_basestring(key).replace("%", "%%")
            if width is None:
                slot = "%s"
            elif width == 0:
                slot = "[]"
            elif self.step is None:
                slot = "[" + ",".join(["%s"] * width) + "]"
            else:
                element = self.inner + self.step
                slot = "[\n" + element + (",\n" + element).join(["%s"] * width) + "\n" + self.inner + "]"
            fields.append(name + (":" if self.step is None else ": ") + slot)
        if self.step is None:
            return "{" + ",".join(fields) + "}"
        return "{\n" + self.inner + (",\n" + self.inner).join(fields) + "\n" + self.here + "}"


class _Group:
    """Rows that have the same keys in the same order, with the texts of their scalar columns.

    ``columns`` holds one entry per ``%s`` of a row's format, in order: the texts of a
    scalar column (or of one element of a column of equally long lists), or ``None`` where
    the field (``keys[field]``) is written whole per row by the layout's general encoder.
    """

    def __init__(self, rows: list[dict[str, Any]]) -> None:
        self.rows = rows
        self.keys = sorted(rows[0])
        self.plain = all(type(key) is str for key in self.keys)
        self.widths: list[int | None] = []
        self.columns: list[list[str] | None] = []
        self.nested: list[str] = []  # the key of each ``None`` column, in order
        if not self.plain:
            return
        for key in self.keys:
            values = [row[key] for row in rows]
            texts = _scalar_texts(values)
            if texts is not None:
                self.columns.append(texts)
                self.widths.append(None)
                continue
            lengths = set(map(len, values)) if all(type(value) is list for value in values) else set()
            if len(lengths) == 1:
                (width,) = lengths
                flat = _scalar_texts(list(chain.from_iterable(values)))
                if flat is not None:
                    self.columns.extend(flat[i::width] for i in range(width))
                    self.widths.append(width)
                    continue
            self.columns.append(None)
            self.nested.append(key)
            self.widths.append(None)

    def texts(self, layout: _Layout) -> list[str]:
        """The rows' texts in ``layout``."""
        rows = self.rows
        if not self.plain:
            return [layout.value_text(row, 0) for row in rows]
        columns: list[list[str]] = []
        nested = iter(self.nested)
        for column in self.columns:
            if column is None:  # written whole, row by row
                key = next(nested)
                column = [layout.value_text(row[key], 1) for row in rows]
            columns.append(column)
        form = layout.row_format(self.keys, self.widths)
        return [form % texts for texts in zip(*columns, strict=True)] if columns else [form % ()] * len(rows)


class RowTable:
    """The rows of a table and the texts of their scalar columns, written once and laid out as often as
    asked: compact (the ``/plan/poses`` messages) and indented (``summary.json``) share the
    ``float.__repr__`` of every value. Raises ``TypeError`` for a row that is not an object."""

    def __init__(self, rows: Sequence[dict[str, Any]]) -> None:
        groups: dict[tuple[Any, ...], list[int]] = {}
        for index, row in enumerate(rows):
            if type(row) is not dict:
                raise TypeError(f"row {index} is a {type(row).__name__}, not a JSON object")
            groups.setdefault(tuple(row), []).append(index)
        self._count = len(rows)
        self._groups = [(indices, _Group([rows[i] for i in indices])) for indices in groups.values()]

    def texts(self, here: str = "", step: str | None = None, nested: Nested = _compact) -> list[str]:
        """The canonical JSON text of every row, in order, as :func:`row_texts` writes it."""
        layout = _Layout(here, step, nested)
        out: list[str] = [""] * self._count
        for indices, group in self._groups:
            for index, text in zip(indices, group.texts(layout), strict=True):
                out[index] = text
        return out


def row_texts(
    rows: Sequence[dict[str, Any]], here: str = "", step: str | None = None, nested: Nested = _compact
) -> list[str]:
    """The canonical JSON text of every row, in order: compact (``step`` None, the text of
    ``canonical_bytes(row)``) or indented by ``step`` with the row's braces at indentation
    ``here`` (the text ``canonical_bytes`` writes for the row inside an indented document;
    ``nested`` then writes the fields that are not columns, as the indented encoder does)."""
    return RowTable(rows).texts(here, step, nested)

"""Canonical JSON of messages that share their layout and differ in a few numbers.

A per-pose message of the archive (``/tf``, ``/joint_states`` …) has the same keys, strings
and constant numbers at every pose; only some numbers change. :class:`JsonTemplate` writes
the message's canonical text (:func:`~pipeline.record.json_codec.canonical_bytes`) once
with a placeholder for each changing number, and then fills the placeholders pose by pose
with the numbers' JSON text (``float.__repr__``, the text :func:`json.dumps` writes for a
finite float; ``str`` for an int). The bytes are those of ``canonical_bytes`` on the whole
object, without building, sorting and encoding the object at every pose.
"""

from __future__ import annotations

import operator
import re
from collections.abc import Sequence
from typing import Any

import numpy as np

from pipeline.record.json_codec import canonical_bytes

_SLOT = re.compile(r'"@@slot(\d+)@@"')


def slot(index: int) -> str:
    """The placeholder of the template's number ``index`` in a skeleton object."""
    return f"@@slot{index}@@"


class JsonTemplate:
    """The canonical JSON text of ``skeleton`` with its :func:`slot` placeholders to fill.

    ``skeleton`` is a JSON-ready object whose changing numbers are :func:`slot` strings
    (a slot may appear more than once); :meth:`fill` takes the texts of the numbers by slot.
    """

    def __init__(self, skeleton: Any) -> None:
        parts = _SLOT.split(canonical_bytes(skeleton).decode("utf-8"))
        self._format = "%s".join(part.replace("%", "%%") for part in parts[0::2])
        self._order = [int(index) for index in parts[1::2]]
        # the slots' texts in the order of the text, picked at once (an itemgetter of one index gives no tuple)
        self._pick = operator.itemgetter(*self._order) if len(self._order) > 1 else None

    def fill(self, texts: Sequence[str]) -> bytes:
        """The message's bytes with slot ``i`` written as ``texts[i]``."""
        picked: tuple[str, ...] = tuple(texts[i] for i in self._order) if self._pick is None else self._pick(texts)
        text: str = self._format % picked
        return text.encode("utf-8")


def float_texts(values: np.ndarray) -> list[str]:
    """The JSON text of every value of a finite float array, in order (``repr``: -0.0 stays -0.0)."""
    return list(map(float.__repr__, np.asarray(values, dtype=float).ravel().tolist()))


def constant_columns(values: np.ndarray) -> np.ndarray:
    """Which columns of a ``(P, n)`` float array hold the same bits at every row (``-0.0`` differs from ``0.0``)."""
    bits = np.ascontiguousarray(values, dtype=float).view(np.int64)
    same: np.ndarray = (bits == bits[:1]).all(axis=0)
    return same

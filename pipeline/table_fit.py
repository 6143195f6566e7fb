"""Fitting a terminal table to a width by leaving out columns, for every table the CLI prints.

A table is built from a list of column keys by a function that also returns the
narrowest width (characters) at which no name or number in it is cut;
:func:`fit_columns` leaves out columns in a stated order until that width fits, and
:func:`dropped_note` is the line under the table that says which were left out.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TypeVar

Table = TypeVar("Table")


def fit_columns(
    build: Callable[[list[str]], tuple[Table, int]], keys: Sequence[str], order: Sequence[str], width: int
) -> tuple[Table, list[str]]:
    """``build(keys)`` with the columns of ``order`` left out, first to last, until it fits ``width``
    (or ``order`` is used up); returns the table and the keys left out."""
    kept, pending, dropped = list(keys), [key for key in order if key in keys], []
    table, narrowest = build(kept)
    while narrowest > width and pending:
        dropped.append(pending.pop(0))
        kept.remove(dropped[-1])
        table, narrowest = build(kept)
    return table, dropped


def dropped_note(dropped: Sequence[str], width: int, drop_order: Sequence[str]) -> str:
    """The note under a fitted table naming the columns left out and the order they go in."""
    return (
        f"{width} columns: left out {', '.join(dropped)} (dropped in the order {', '.join(drop_order)}; "
        "choose with --columns)"
    )

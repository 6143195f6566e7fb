"""Leaving out columns in a stated order until a table fits."""

from __future__ import annotations

from pipeline.table_fit import dropped_note, fit_columns

WIDTHS = {"pose": 10, "beta": 8, "turn": 6, "status": 8}


def _build(keys: list[str]) -> tuple[list[str], int]:
    return keys, sum(WIDTHS[k] for k in keys)


def test_columns_go_in_order_until_the_table_fits() -> None:
    table, dropped = fit_columns(_build, ["pose", "beta", "turn", "status"], ["turn", "status", "beta"], 20)
    assert dropped == ["turn", "status"] and table == ["pose", "beta"]


def test_a_fitting_table_keeps_every_column_and_an_exhausted_order_stops() -> None:
    assert fit_columns(_build, ["pose", "beta"], ["beta"], 100) == (["pose", "beta"], [])
    assert fit_columns(_build, ["pose", "beta"], ["beta", "absent"], 1) == (["pose"], ["beta"])


def test_the_note_names_what_was_left_out_and_the_order() -> None:
    note = dropped_note(["turn"], 80, ["turn", "status"])
    assert note == "80 columns: left out turn (dropped in the order turn, status; choose with --columns)"

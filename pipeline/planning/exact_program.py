"""Exact solutions of the refinement's linear programs that split into parts of one or two coordinates.

The program of :mod:`pipeline.planning.refine_program` maximises ``Σ_g z_g`` subject to
term rows ``z_g ≤ c_r + s_r·x`` and rows bounding the moves ``x`` (rad). Two of its
uses split into independent parts, each a concave piecewise-linear function of one or
two coordinates maximised over a box:

* the per-pose continuous best (:mod:`pipeline.planning.pose_bests`): one epigraph
  variable per start, whose rows move only that start's β and tool rotation;
* a path with one free coordinate (the constant mode without a free tool rotation: one
  shared β), where every joint-step row bounds that coordinate — an interval.

:func:`program_for` checks the sparsity pattern once: when every group's term rows move
at most two coordinates, no coordinate belongs to two groups and every other row bounds
a single coordinate, the program is solved here exactly instead of by Clarabel.

* A part of at most :data:`SMALL_ROWS` rows: the maximum of ``min_r(c_r + s_r·x)`` over a
  box lies at a vertex of the arrangement — a corner, a point where two rows cross on an
  edge, or one where three rows meet — or, where the function is flat, anywhere on a
  face; the candidates (plus the points of each edge and row crossing on the lines
  through ``x = 0``) are evaluated, batched over the parts.
* A part of one coordinate and more rows (a whole path's terms): the lower envelope of
  the rows is walked from the lower bound, row by row in decreasing slope, to where its
  slope stops being positive.

Among optimal points (within 1e-12 relative) the one with the smallest move, measured in
widths of its box, is returned: Clarabel, an interior-point method, returns a point inside
the optimal face, not an arbitrary vertex of it. Where the optimum is unique both give it,
Clarabel to its tolerance (1e-10), this module to round-off. Statuses are Clarabel's
names: ``Solved``, ``PrimalInfeasible`` (empty box), ``DualInfeasible`` (a group without
rows, or a moved coordinate without bounds).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from itertools import combinations

import numpy as np

from pipeline.planning.refine_program import Data, Layout, LinearProgram, Outcome
from pipeline.types import BoolArray, FloatArray, IntArray

# Parts with at most this many term rows are solved by enumerating vertices (C(T, 3) triples);
# parts with more are walked (one coordinate only).
SMALL_ROWS = 8
# Candidate points are evaluated for this many parts at a time (bounds the temporaries).
_CHUNK_VALUES = 1 << 21
# Optimal points within this relative distance of the best value count as ties.
_TIE = 1e-12


@dataclass(frozen=True)
class Parts:
    """How a program splits: per group, its coordinates and term rows; the rows bounding single coordinates.

    ``coordinate`` (G, 2): the columns of each group's coordinates (−1: none);
    ``small_rows`` (S, T): the term rows of the groups ``small`` (−1: padding), and
    ``small_slots`` (S, T, 2) the nonzero of each row at each of the group's coordinates (−1:
    none); ``walked`` the groups of one coordinate with more rows, ``walked_rows`` /
    ``walked_slots`` theirs. ``bound_slot`` / ``bound_row`` / ``bound_column``: the nonzeros of
    the rows that bound one coordinate; ``constant_rows`` rows without a nonzero (``0 ≤ b``).
    """

    coordinate: IntArray
    small: IntArray
    small_rows: IntArray
    small_slots: IntArray
    walked: IntArray
    walked_rows: list[IntArray]
    walked_slots: list[IntArray]
    bound_slot: IntArray
    bound_row: IntArray
    bound_column: IntArray
    constant_rows: IntArray
    grouped: BoolArray  # (X,) the coordinates some group's rows move
    unbounded: bool  # some group has no row: its z is unbounded


def split(program: LinearProgram) -> Parts | None:
    """The parts of ``program`` (see :class:`Parts`), or ``None`` when it does not split so."""
    moves = program.n_tool + program.n_beta
    groups = program.columns - moves
    counts = np.diff(program.csc_indptr)
    column = np.repeat(np.arange(program.columns), counts)
    row = program.csc_rows
    slot = np.arange(row.size)
    epigraph = column >= moves
    if np.any(np.bincount(row[epigraph], minlength=program.rows) > 1):
        return None
    row_group = np.full(program.rows, -1, dtype=np.int64)
    row_group[row[epigraph]] = column[epigraph] - moves
    in_term = ~epigraph & (row_group[row] >= 0)
    in_bound = ~epigraph & (row_group[row] < 0)
    # each coordinate moved by the rows of one group at most
    key = np.unique(column[in_term] * max(groups, 1) + row_group[row[in_term]])  # (column, group) pairs, sorted
    pairs = np.stack([key // max(groups, 1), key % max(groups, 1)])
    if pairs.shape[1] and np.any(np.bincount(pairs[0], minlength=moves) > 1):
        return None
    per_group = np.bincount(pairs[1], minlength=groups)
    if np.any(per_group > 2) or np.any(np.bincount(row[in_bound], minlength=program.rows) > 1):
        return None
    coordinate = np.full((groups, 2), -1, dtype=np.int64)
    order = np.lexsort((pairs[0], pairs[1]))  # by group, then column
    by_group = pairs[:, order]
    position = np.arange(by_group.shape[1]) - np.searchsorted(by_group[1], by_group[1])
    coordinate[by_group[1], position] = by_group[0]
    place = np.full(moves, -1, dtype=np.int64)  # each coordinate's position (0, 1) in its group
    place[by_group[0]] = position
    # the term rows of each group, and each row's nonzero at the group's two coordinates
    terms = np.flatnonzero(row_group >= 0)
    terms = terms[np.argsort(row_group[terms], kind="stable")]
    rows_per_group = np.bincount(row_group[terms], minlength=groups)
    row_slots = np.full((program.rows, 2), -1, dtype=np.int64)
    row_slots[row[in_term], place[column[in_term]]] = slot[in_term]
    starts = np.concatenate([[0], np.cumsum(rows_per_group)])
    small = np.flatnonzero(rows_per_group <= SMALL_ROWS)
    walked = np.flatnonzero(rows_per_group > SMALL_ROWS)
    if np.any(coordinate[walked, 1] >= 0):
        return None
    width = int(rows_per_group[small].max(initial=0))
    offset = np.arange(width)
    within = offset[None, :] < rows_per_group[small, None]
    index = np.where(within, starts[small, None] + offset[None, :], 0)
    small_rows = np.where(within, terms[index] if terms.size else -1, -1)
    small_slots = np.where(within[..., None], row_slots[np.maximum(small_rows, 0)], -1)
    walked_rows = [terms[starts[g] : starts[g + 1]] for g in walked]
    bounding = np.zeros(program.rows, dtype=bool)
    bounding[row[in_bound]] = True
    constant = np.flatnonzero((row_group < 0) & ~bounding)
    grouped = np.zeros(moves, dtype=bool)
    grouped[pairs[0]] = True
    return Parts(
        coordinate=coordinate,
        small=small,
        small_rows=small_rows,
        small_slots=small_slots,
        walked=walked,
        walked_rows=walked_rows,
        walked_slots=[row_slots[rows, 0] for rows in walked_rows],
        bound_slot=slot[in_bound],
        bound_row=row[in_bound],
        bound_column=column[in_bound],
        constant_rows=constant,
        grouped=grouped,
        unbounded=bool(np.any(rows_per_group == 0)),
    )


class ExactProgram:
    """A :class:`~pipeline.planning.refine_program.LinearProgram` that splits, solved exactly (module docstring)."""

    def __init__(self, program: LinearProgram, parts: Parts) -> None:
        self.program, self.parts, self.layout = program, parts, program.layout

    def solve(self, data: Data, solver_options: dict[str, float | int] | None = None) -> Outcome:
        """Solve at ``data`` (``solver_options`` are Clarabel's and unused); never raises."""
        del solver_options
        start = time.perf_counter()
        empty = np.zeros(0)
        program, parts = self.program, self.parts
        coefficient, rhs = program.coefficients(data)
        if not (np.all(np.isfinite(coefficient)) and np.all(np.isfinite(rhs))):
            return Outcome("not_solved", "linear program data not finite", empty, empty, empty, 0.0)

        def failed(status: str) -> Outcome:
            return Outcome(status, f"linear program {status}", empty, empty, empty, time.perf_counter() - start)

        moves = program.n_tool + program.n_beta
        if parts.unbounded:
            return failed("DualInfeasible")
        low, high = np.full(moves, -np.inf), np.full(moves, np.inf)
        a, b = coefficient[parts.bound_slot], rhs[parts.bound_row]
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = b / a
        up, down = a > 0, a < 0
        np.minimum.at(high, parts.bound_column[up], ratio[up])
        np.maximum.at(low, parts.bound_column[down], ratio[down])
        zero = ~(up | down)
        if np.any(b[zero] < 0) or np.any(rhs[parts.constant_rows] < 0) or np.any(low > high):
            return failed("PrimalInfeasible")
        if np.any(~np.isfinite(low[parts.grouped])) or np.any(~np.isfinite(high[parts.grouped])):
            return failed("DualInfeasible")
        x = np.zeros(program.columns)
        x[:moves] = np.clip(0.0, low, high)  # coordinates no row moves: the smallest move
        self._solve_small(coefficient, rhs, low, high, x)
        self._solve_walked(coefficient, rhs, low, high, x)
        return program.outcome("Solved", x, time.perf_counter() - start)

    def _solve_small(
        self, coefficient: FloatArray, rhs: FloatArray, low: FloatArray, high: FloatArray, x: FloatArray
    ) -> None:
        parts, moves = self.parts, self.program.n_tool + self.program.n_beta
        if parts.small.size == 0:
            return
        rows, slots = parts.small_rows, parts.small_slots
        value = np.where(rows >= 0, rhs[np.maximum(rows, 0)], np.inf)
        slope = np.where(slots >= 0, -coefficient[np.maximum(slots, 0)], 0.0)  # z ≤ b − a·x
        column = parts.coordinate[parts.small]
        has = column >= 0
        box_low = np.where(has, low[np.maximum(column, 0)], 0.0)
        box_high = np.where(has, high[np.maximum(column, 0)], 0.0)
        move, best = best_of_small(value, slope, box_low, box_high)
        x[column[has]] = move[has]
        x[moves + parts.small] = best

    def _solve_walked(
        self, coefficient: FloatArray, rhs: FloatArray, low: FloatArray, high: FloatArray, x: FloatArray
    ) -> None:
        parts, moves = self.parts, self.program.n_tool + self.program.n_beta
        for group, rows, slots in zip(parts.walked, parts.walked_rows, parts.walked_slots, strict=True):
            column = int(parts.coordinate[group, 0])
            slope = np.where(slots >= 0, -coefficient[np.maximum(slots, 0)], 0.0)
            box = (float(low[column]), float(high[column])) if column >= 0 else (0.0, 0.0)
            move, best = walk(rhs[rows], slope, *box)
            if column >= 0:
                x[column] = move
            x[moves + group] = best


def program_for(layout: Layout) -> LinearProgram | ExactProgram:
    """The program of ``layout``: solved exactly when it splits (module docstring), else by Clarabel."""
    program = LinearProgram(layout)
    parts = split(program)
    return program if parts is None else ExactProgram(program, parts)


def _vertices(rows: int) -> tuple[IntArray, IntArray, IntArray, IntArray, IntArray]:
    """Index pairs ``(i, j)`` and triples ``(i, j, k)`` of ``rows`` rows."""
    two = np.array(list(combinations(range(rows), 2)), dtype=np.int64).reshape(-1, 2)
    three = np.array(list(combinations(range(rows), 3)), dtype=np.int64).reshape(-1, 3)
    return two[:, 0], two[:, 1], three[:, 0], three[:, 1], three[:, 2]


def _candidates(
    value: FloatArray, slope: FloatArray, low: FloatArray, high: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Candidate points ``(N, K)`` per coordinate of parts ``(N,)`` with rows ``value (N, T)`` and slopes
    ``(N, T, 2)``: the box's corners and the points of ``x_i = 0``, the crossings of two rows on the box's
    edges and on those lines, and the points where three rows meet (NaN where undefined)."""
    i, j, p, q, r = _vertices(value.shape[1])
    levels = [np.stack([low[:, d], np.clip(0.0, low[:, d], high[:, d]), high[:, d]], axis=1) for d in (0, 1)]
    u = [np.repeat(levels[0], 3, axis=1)]
    w = [np.tile(levels[1], (1, 3))]
    c, s0, s1 = value, slope[..., 0], slope[..., 1]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for held in (0, 1):  # on a line of one coordinate held, the other where rows i and j cross
            level = levels[held][:, :, None]  # (N, 3, 1)
            s_held, s_free = (s0, s1) if held == 0 else (s1, s0)
            free = (c[:, None, j] - c[:, None, i] + (s_held[:, None, j] - s_held[:, None, i]) * level) / (
                s_free[:, None, i] - s_free[:, None, j]
            )
            held_values = np.broadcast_to(level, free.shape)
            n = free.shape[0]
            u.append((held_values if held == 0 else free).reshape(n, -1))
            w.append((free if held == 0 else held_values).reshape(n, -1))
        a11, a12, b1 = s0[:, p] - s0[:, q], s1[:, p] - s1[:, q], c[:, q] - c[:, p]
        a21, a22, b2 = s0[:, p] - s0[:, r], s1[:, p] - s1[:, r], c[:, r] - c[:, p]
        det = a11 * a22 - a12 * a21
        u.append((b1 * a22 - a12 * b2) / det)
        w.append((a11 * b2 - b1 * a21) / det)
    return np.concatenate(u, axis=1), np.concatenate(w, axis=1)


def best_of_small(
    value: FloatArray, slope: FloatArray, low: FloatArray, high: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """The maximiser ``(N, 2)`` and maximum ``(N,)`` of ``min_t(value + slope·x)`` over each part's box.

    ``value (N, T)`` (+inf pads a missing row), ``slope (N, T, 2)``, ``low``/``high (N, 2)``
    (a missing coordinate has ``low = high = 0``). Among points within :data:`_TIE` of the
    maximum, the one with the smallest move in box widths.
    """
    count, rows = value.shape
    move, best = np.zeros((count, 2)), np.zeros(count)
    per_part = max(1, (9 + 6 * rows * (rows - 1) // 2 + rows * (rows - 1) * (rows - 2) // 6) * rows)
    chunk = max(1, _CHUNK_VALUES // per_part)
    width = high - low
    scale = np.where(width > 0, 1.0 / np.where(width > 0, width, 1.0), 0.0)
    for start in range(0, count, chunk):
        part = slice(start, start + chunk)
        u, w = _candidates(value[part], slope[part], low[part], high[part])
        usable = np.isfinite(u) & np.isfinite(w)
        origin = [np.clip(0.0, low[part, d], high[part, d])[:, None] for d in (0, 1)]
        u = np.clip(np.where(usable, u, origin[0]), low[part, 0, None], high[part, 0, None])
        w = np.clip(np.where(usable, w, origin[1]), low[part, 1, None], high[part, 1, None])
        with np.errstate(invalid="ignore"):
            f = (
                value[part, None, :] + slope[part, None, :, 0] * u[..., None] + slope[part, None, :, 1] * w[..., None]
            ).min(axis=2)
        top = f.max(axis=1)
        near = f >= (top - _TIE * np.maximum(1.0, np.abs(top)))[:, None]
        size = np.maximum(np.abs(u) * scale[part, 0, None], np.abs(w) * scale[part, 1, None])
        pick = np.where(near, size, np.inf).argmin(axis=1)
        taken = np.arange(u.shape[0])
        move[part, 0], move[part, 1] = u[taken, pick], w[taken, pick]
        best[part] = f[taken, pick]
    return move, best


def walk(value: FloatArray, slope: FloatArray, low: float, high: float) -> tuple[float, float]:
    """The maximiser and maximum of ``min_r(value_r + slope_r·x)`` over ``[low, high]`` (one coordinate).

    From ``low`` along the lower envelope: the active row is the lowest (the smallest slope
    among equals); while its slope is positive, the next active row is the first of smaller
    slope to cross it. Each step lowers the active slope, so there are at most as many steps
    as distinct slopes. On a flat optimum, the point nearest 0.
    """
    x = low
    at = value + slope * x
    active = int(np.lexsort((slope, at))[0])
    while slope[active] > 0.0:
        lower = np.flatnonzero(slope < slope[active])
        if lower.size == 0:
            x = high
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            cross = np.maximum((value[lower] - value[active]) / (slope[active] - slope[lower]), x)
        first = int(np.lexsort((slope[lower], cross))[0])
        if not cross[first] < high:
            x = high
            break
        x, active = float(cross[first]), int(lower[first])
    if slope[active] == 0.0 and x < 0.0:  # flat from x to where a falling row crosses the active one
        falling = np.flatnonzero(slope < 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            cross = (value[falling] - value[active]) / -slope[falling]
        end = min(high, float(np.min(np.maximum(cross, x), initial=np.inf)))
        x = min(0.0, end)
    return x, float(np.min(value + slope * x))

"""The trust-region linear program of the refinement: structure built once, data refilled, Clarabel.

The path's redundancy moves by ``δa`` (tool rotation, rad, for the poses whose tool
rotation is free) and ``δβ`` (rad: one per pose in the varying mode, one shared in the
constant mode, none in the fixed mode). Every kept term ``r`` (pose ``p_r``) enters as

    s·t_r + s·∇t_r·(δa_{p_r}, δβ_{p_r}) ≥ z_{g(p_r)}                (s = +1 maximise, −1 minimise)

with one epigraph variable ``z`` for the whole path (``g ≡ 0``) or one per pose (poses
refined on their own: no limits between poses, ``g(p)`` the pose's group); the
objective maximises ``Σ z``. Between linked poses ``p − 1 → p`` the angular steps are
exact linear constraints and each joint step is linearised:

    |Δq_i + ∂q_i(p)·δ_p − ∂q_i(p − 1)·δ_{p−1}| ≤ room_i

Each coordinate moves inside a box (the trust region intersected with the tool
rotation grid's range). Terms that carry no load (``+inf``, e.g. λ_i of a joint the
wrench does not load) are simply not rows: huge constants make Clarabel report the
program unbounded.

The sparsity structure (row and column of every coefficient) is built once per
:class:`Layout`; each solve only computes the coefficients and right-hand sides and
hands the standard form ``min cᵀx, Ax + s = b, s ≥ 0`` to Clarabel. The program is not
written through cvxpy: with the installed cvxpy 1.9.3 / scipy 1.17, canonicalising it
with parameters (DPP) took 17 s at 300 poses on the SciPy backend and 29 s at 1,000
poses on the COO backend (the one cvxpy picks by itself from 1,000 parameter values,
and which failed outright on the previous formulation), against a 10 s budget for the
whole refinement of a 1,000-pose path; ``plan bench refine_long`` runs that cvxpy
program as its baseline. Every outcome other than a solution is returned as a status
with its reason, never raised.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import clarabel  # type: ignore[import-untyped]
import numpy as np
from scipy import sparse

from pipeline.types import FloatArray, IntArray

SOLVER_OPTIONS: dict[str, float | int] = {"tol_feas": 1e-10, "tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10}
# Clarabel statuses whose solution is used (the step is then checked exactly anyway).
_USABLE = ("Solved", "AlmostSolved")


@dataclass(frozen=True)
class Layout:
    """What moves and which rows the program holds.

    ``tool_index`` (poses whose tool rotation moves), ``beta_columns`` (0, 1 or P β
    variables), ``row_pose``/``row_term`` (R,) the kept terms, ``row_group`` (R,) the
    epigraph variable of each row (``groups`` of them), ``previous``/``following`` (L,)
    the linked transitions ``previous[l] → following[l]``, and which step limits apply.
    """

    poses: int
    joints: int
    tool_index: IntArray
    beta_columns: int
    row_pose: IntArray
    row_term: IntArray
    row_group: IntArray
    groups: int
    previous: IntArray
    following: IntArray
    tool_step_limited: bool
    beta_step_limited: bool
    joint_step_limited: bool


@dataclass(frozen=True)
class Data:
    """One iteration's numbers; signs already applied (``s·t``, ``s·∇t``).

    Rows (R,): ``value``, ``slope_tool``, ``slope_beta``. Per pose (P, n): ``q_tool``,
    ``q_beta`` (∂q/∂a, ∂q/∂β). Boxes (rad): ``tool_low``/``tool_high`` (T,),
    ``beta_low``/``beta_high`` (B,). Transitions (L,): ``tool_step``, ``beta_step``
    (the current steps), ``tool_room``, ``beta_room`` (their limits); (L, n):
    ``joint_step`` (current Δq) and ``joint_room``.
    """

    value: FloatArray
    slope_tool: FloatArray
    slope_beta: FloatArray
    q_tool: FloatArray
    q_beta: FloatArray
    tool_low: FloatArray
    tool_high: FloatArray
    beta_low: FloatArray
    beta_high: FloatArray
    tool_step: FloatArray
    beta_step: FloatArray
    tool_room: float
    beta_room: float
    joint_step: FloatArray
    joint_room: FloatArray

    def program_fields(self, layout: Layout) -> dict[str, FloatArray]:
        """The arrays both forms of the program read as they are: rows, boxes and the joint
        derivatives at each transition's two poses (``q_*_next``/``q_*_prev``, ``(L·n,)``)."""
        return {
            "value": self.value,
            "slope_tool": self.slope_tool,
            "slope_beta": self.slope_beta,
            "tool_low": self.tool_low,
            "tool_high": self.tool_high,
            "beta_low": self.beta_low,
            "beta_high": self.beta_high,
            "q_tool_next": self.q_tool[layout.following].ravel(),
            "q_tool_prev": self.q_tool[layout.previous].ravel(),
            "q_beta_next": self.q_beta[layout.following].ravel(),
            "q_beta_prev": self.q_beta[layout.previous].ravel(),
        }


@dataclass(frozen=True)
class Outcome:
    """A solve: ``status`` (cvxpy's, or "solver_error"), ``reason`` when not usable.

    When ``usable``: ``d_tool``/``d_beta`` (P,) per-pose moves (rad) and ``predicted``
    (groups,) the program's z (signed index units). ``seconds`` spent solving.
    """

    status: str
    reason: str
    d_tool: FloatArray
    d_beta: FloatArray
    predicted: FloatArray
    seconds: float

    @property
    def usable(self) -> bool:
        """True when the program returned a solution."""
        return not self.reason


class _Block:
    """Coefficients of the constraint matrix: rows, columns, and where each value comes from."""

    def __init__(self) -> None:
        self.rows: list[IntArray] = []
        self.columns: list[IntArray] = []
        self.sources: list[tuple[str, IntArray, float]] = []  # (data field, flat index, factor)

    def add(self, rows: IntArray, columns: IntArray, source: str, index: IntArray, factor: float) -> None:
        keep = columns >= 0
        self.rows.append(rows[keep])
        self.columns.append(columns[keep])
        self.sources.append((source, index[keep], factor))


class LinearProgram:
    """The program of one :class:`Layout` (see the module docstring)."""

    def __init__(self, layout: Layout) -> None:
        self.layout = lay = layout
        poses, joints, links = lay.poses, lay.joints, lay.previous.size
        n_tool, n_beta = lay.tool_index.size, lay.beta_columns
        tool_column = np.full(poses, -1, dtype=np.int64)
        tool_column[lay.tool_index] = np.arange(n_tool)
        if n_beta == poses:
            beta_column = n_tool + np.arange(poses)
        else:
            beta_column = np.full(poses, n_tool if n_beta else -1, dtype=np.int64)
        self.n_tool, self.n_beta, self.beta_column = n_tool, n_beta, beta_column
        self.columns = n_tool + n_beta + lay.groups
        block, rhs = _Block(), []  # rhs: (data field, index, factor) per row block, in row order
        row = 0

        def rows_of(count: int) -> IntArray:
            nonlocal row
            out = np.arange(row, row + count)
            row += count
            return out

        # z_g − s∇t·δ ≤ s·t per kept term.
        terms = rows_of(lay.row_pose.size)
        every = np.arange(terms.size)
        block.add(terms, n_tool + n_beta + lay.row_group, "one", every, 1.0)
        block.add(terms, tool_column[lay.row_pose], "slope_tool", every, -1.0)
        block.add(terms, beta_column[lay.row_pose], "slope_beta", every, -1.0)
        rhs.append(("value", every, 1.0))
        # Boxes: δ ≤ high, −δ ≤ −low.
        for name, count, first in (("tool", n_tool, 0), ("beta", n_beta, n_tool)):
            index = np.arange(count)
            block.add(rows_of(count), first + index, "one", index, 1.0)
            rhs.append((f"{name}_high", index, 1.0))
            block.add(rows_of(count), first + index, "one", index, -1.0)
            rhs.append((f"{name}_low", index, -1.0))
        if links:
            link = np.arange(links)
            steps = (
                ("tool", lay.tool_step_limited and n_tool > 0, tool_column),
                ("beta", lay.beta_step_limited and n_beta == poses, beta_column),
            )
            for name, limited, column in steps:
                if not limited:
                    continue
                for side in (1.0, -1.0):  # ±(step + δ_next − δ_prev) ≤ room
                    rows = rows_of(links)
                    block.add(rows, column[lay.following], "one", link, side)
                    block.add(rows, column[lay.previous], "one", link, -side)
                    rhs.append((f"{name}_room_{'plus' if side > 0 else 'minus'}", link, 1.0))
            if lay.joint_step_limited and (n_tool or n_beta):
                flat = np.arange(links * joints)  # l·n + i
                following = np.repeat(lay.following, joints)
                previous = np.repeat(lay.previous, joints)
                for side in (1.0, -1.0):
                    rows = rows_of(flat.size)
                    block.add(rows, tool_column[following], "q_tool_next", flat, side)
                    block.add(rows, tool_column[previous], "q_tool_prev", flat, -side)
                    block.add(rows, beta_column[following], "q_beta_next", flat, side)
                    block.add(rows, beta_column[previous], "q_beta_prev", flat, -side)
                    rhs.append((f"joint_room_{'plus' if side > 0 else 'minus'}", flat, 1.0))
        self.rows = row
        rows_all = np.concatenate(block.rows) if block.rows else np.zeros(0, dtype=np.int64)
        columns_all = np.concatenate(block.columns) if block.columns else np.zeros(0, dtype=np.int64)
        # Column-major order of the distinct (row, column) pairs: the CSC layout Clarabel takes.
        keys, self.slot = np.unique(columns_all * max(row, 1) + rows_all, return_inverse=True)
        self.csc_rows = (keys % max(row, 1)).astype(np.int64)
        self.csc_indptr = np.searchsorted(keys // max(row, 1), np.arange(self.columns + 1)).astype(np.int64)
        self.sources, self.rhs = block.sources, rhs
        self.cost = np.zeros(self.columns)
        self.cost[n_tool + n_beta :] = -1.0  # minimise −Σz

    def _fields(self, data: Data) -> dict[str, FloatArray]:
        lay = self.layout
        tool_room = max(data.tool_room, float(np.max(np.abs(data.tool_step), initial=0.0)))
        beta_room = max(data.beta_room, float(np.max(np.abs(data.beta_step), initial=0.0)))
        joint_step, joint_room = data.joint_step.ravel(), data.joint_room.ravel()
        return {
            **data.program_fields(lay),
            "one": np.ones(max(lay.row_pose.size, self.n_tool, self.n_beta, lay.previous.size * lay.joints, 1)),
            "tool_room_plus": tool_room - data.tool_step,
            "tool_room_minus": tool_room + data.tool_step,
            "beta_room_plus": beta_room - data.beta_step,
            "beta_room_minus": beta_room + data.beta_step,
            "joint_room_plus": joint_room - joint_step,
            "joint_room_minus": joint_room + joint_step,
        }

    def coefficients(self, data: Data) -> tuple[FloatArray, FloatArray]:
        """The nonzeros of ``A`` in CSC order (rows :attr:`csc_rows`, columns by :attr:`csc_indptr`) and
        the right-hand side ``b`` at ``data``."""
        fields = self._fields(data)
        parts = [factor * fields[name][index] for name, index, factor in self.sources]
        values = np.concatenate(parts) if parts else np.zeros(0)
        summed = np.bincount(self.slot, weights=values, minlength=self.csc_rows.size)
        coefficients: FloatArray = np.asarray(summed, dtype=float)
        rhs = [factor * fields[name][index] for name, index, factor in self.rhs]
        return coefficients, np.concatenate(rhs) if rhs else np.zeros(0)

    def matrices(self, data: Data) -> tuple[sparse.csc_matrix, FloatArray]:
        """The constraint matrix ``A`` (CSC) and right-hand side ``b`` at ``data``."""
        coefficients, rhs = self.coefficients(data)
        matrix = sparse.csc_matrix((coefficients, self.csc_rows, self.csc_indptr), shape=(self.rows, self.columns))
        return matrix, rhs

    def outcome(self, status: str, x: FloatArray, seconds: float) -> Outcome:
        """The outcome of a solution ``x`` (every column) with a usable ``status``: the per-pose moves."""
        lay = self.layout
        d_tool = np.zeros(lay.poses)
        d_tool[lay.tool_index] = x[: self.n_tool]
        d_beta = np.zeros(lay.poses)
        moved = self.beta_column >= 0
        d_beta[moved] = x[self.beta_column[moved]]
        return Outcome(status, "", d_tool, d_beta, x[self.n_tool + self.n_beta :], seconds)

    def solve(self, data: Data, solver_options: dict[str, float | int] | None = None) -> Outcome:
        """Solve with ``data``; never raises for a solver outcome (see :class:`Outcome`)."""
        empty = np.zeros(0)
        start = time.perf_counter()
        matrix, rhs = self.matrices(data)
        if not (np.all(np.isfinite(matrix.data)) and np.all(np.isfinite(rhs))):
            return Outcome("not_solved", "linear program data not finite", empty, empty, empty, 0.0)
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        for name, value in {**SOLVER_OPTIONS, **(solver_options or {})}.items():
            setattr(settings, name, value)
        quadratic = sparse.csc_matrix((self.columns, self.columns))
        try:
            cones = [clarabel.NonnegativeConeT(self.rows)]
            solution = clarabel.DefaultSolver(quadratic, self.cost, matrix, rhs, cones, settings).solve()
        except Exception as error:  # whatever Clarabel raises is a rejected step, with its reason
            return Outcome("solver_error", f"solver error: {error}", empty, empty, empty, time.perf_counter() - start)
        seconds = time.perf_counter() - start
        status = str(solution.status)
        x = np.asarray(solution.x, dtype=float)
        if status not in _USABLE or x.size != self.columns or not np.all(np.isfinite(x)):
            return Outcome(status, f"linear program {status}", empty, empty, empty, seconds)
        return self.outcome(status, x, seconds)

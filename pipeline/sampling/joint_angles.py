"""Joint angles of a task's redundancy grid, solved again on demand instead of stored.

The grid's joint angles ``(P, A, B, K, 7)`` float64 are its largest array (806 MB for
10,000 poses × 180 E1 values × 8 branches), yet the planner reads them only once per
transition, a few poses at a time (:mod:`pipeline.planning.transitions`), and at the
planned states. :class:`GridJointAngles` recomputes any block of poses from the
closed-form IK (:func:`pipeline.sampling.sampler.solve_states`, the sampler's own
code path, so the angles equal the sampled ones bit for bit — tested) at a cost of
about one IK solution per state and read. A grid whose angles take at most
:data:`KEPT_BYTES` keeps every pose it has solved, whole (a read of one tool rotation
solves them all), so that the planner's dynamic programmes (the plan and the best
constant read every pose) solve each pose once.

Angles are in rad, KUKA controller convention, NaN where the IK has no solution.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from pipeline.kinematics.branches import N_BRANCHES
from pipeline.robots import serial_arm
from pipeline.sampling.sampler import TaskArrays, solve_states
from pipeline.tasks.task import Task
from pipeline.types import FloatArray

# States (pose, rotation, parameter) solved per IK call, × 8 branches: bounds temporary memory.
_STATES_PER_CALL = 4_096
# Grids whose angles take at most this many bytes keep the poses they have solved (13 holes at
# 1° β × 5° tool rotation: 144 MiB); larger grids solve them again on every read.
KEPT_BYTES = 192 * 2**20


def keeps_angles(states: int, n_joints: int) -> bool:
    """Whether a grid of ``states`` (pose, tool rotation, parameter) states keeps its angles (all 8 branches)."""
    return states * N_BRANCHES * n_joints * 8 <= KEPT_BYTES


class GridJointAngles:
    """The joint angles of every grid state of ``task``, solved per block of poses.

    Behaves as a read-only ``(P, A, B, K, n)`` float64 array for :meth:`block` (whole
    poses) and :meth:`states` (one state per row); ``np.asarray`` solves the whole grid.
    ``solved`` ``(P, A, B, K, n)``: the angles the sampler solved, kept when the grid is
    small enough to keep its angles (they are the ones solving would give, bit for bit).
    ``bound_rad`` bounds ``|q_i|`` at every valid state (the largest joint range: the
    IK marks a state valid only within the ranges).
    """

    def __init__(
        self,
        task: Task,
        arrays: TaskArrays,
        parameter_rad: FloatArray,
        tool_rotation_rad: FloatArray,
        solved: FloatArray | None = None,
    ):
        self.task, self.arrays = task, arrays
        self.parameter_rad, self.tool_rotation_rad = parameter_rad, tool_rotation_rad
        self.n_joints = int(task.robot.n_joints)
        self.shape = (len(task.poses), tool_rotation_rad.size, parameter_rad.size, N_BRANCHES, self.n_joints)
        self.ndim = 5
        self.dtype = np.dtype(np.float64)
        self.bound_rad = float(np.max(serial_arm(task.robot).q_max_rad))
        self._kept: dict[int, FloatArray] = {}  # pose → (A, B, K, n), when the grid is small enough
        if solved is not None and self._keeps:  # the sampler's angles (P, A, B, K, n)
            if solved.shape != self.shape:
                raise ValueError(f"solved angles must have shape {self.shape}, got {solved.shape}")
            self._kept = {p: solved[p] for p in range(self.shape[0])}

    @property
    def _keeps(self) -> bool:
        """Whether this grid (or head of one) keeps the poses it has solved."""
        return keeps_angles(int(np.prod(self.shape[:3])), self.n_joints)

    @property
    def nbytes(self) -> int:
        """Bytes the array would take if it were stored."""
        return int(np.prod(self.shape)) * 8

    def _solve(self, poses: np.ndarray, a: np.ndarray, b: np.ndarray) -> FloatArray:
        """Angles ``(N, K, n)`` of the states ``(poses, a, b)`` ``(N,)``."""
        out = np.empty((poses.size, N_BRANCHES, self.n_joints))
        for start in range(0, poses.size, _STATES_PER_CALL):
            rows = slice(start, start + _STATES_PER_CALL)
            sol, _ = solve_states(
                self.task, self.arrays, poses[rows], self.tool_rotation_rad[a[rows]], self.parameter_rad[b[rows]]
            )
            out[rows] = sol.q
        return out

    def _poses(self, poses: np.ndarray) -> FloatArray:
        """Angles of whole ``poses`` (m,), shape ``(m, A, B, K, n)``."""
        grid = np.meshgrid(poses, np.arange(self.shape[1]), np.arange(self.shape[2]), indexing="ij")
        q = self._solve(*(g.ravel() for g in grid))
        return q.reshape((poses.size,) + self.shape[1:])

    def _keep(self, poses: Iterable[int]) -> None:
        """Solve and keep the ``poses`` not kept yet."""
        missing = [p for p in poses if p not in self._kept]
        if missing:
            self._kept.update(zip(missing, self._poses(np.array(missing, dtype=np.int64)), strict=True))

    def block(self, start: int, stop: int) -> FloatArray:
        """Angles of poses ``start … stop − 1``, shape ``(m, A, B, K, n)``."""
        poses = np.arange(start, max(start, min(stop, self.shape[0])))
        if not self._keeps:
            return self._poses(poses)
        self._keep(poses.tolist())
        if poses.size == 0:
            return np.empty((0,) + self.shape[1:])
        return np.stack([self._kept[p] for p in poses.tolist()])

    def states(self, poses: np.ndarray, a: np.ndarray, b: np.ndarray, k: np.ndarray) -> FloatArray:
        """Angles ``(N, n)`` of the states ``(poses, a, b, k)`` ``(N,)``: read where the poses are kept, else
        each ``(pose, a, b)`` solved once (the inverse kinematics gives every branch of it)."""
        poses, a, b, k = (np.asarray(x, dtype=np.int64).ravel() for x in (poses, a, b, k))
        distinct = np.unique(poses).tolist() if self._kept else []
        if self._kept and all(p in self._kept for p in distinct):
            kept = np.empty((poses.size, self.n_joints))
            order = np.argsort(poses, kind="stable")
            bounds = np.searchsorted(poses[order], distinct + [self.shape[0]])
            for p, low, high in zip(distinct, bounds[:-1], bounds[1:], strict=True):
                rows = order[low:high]
                kept[rows] = self._kept[p][a[rows], b[rows], k[rows]]
            return kept
        _, rotations, parameters = self.shape[:3]
        columns, row = np.unique((poses * rotations + a) * parameters + b, return_inverse=True)
        pose_of, rest = np.divmod(columns, rotations * parameters)
        solved = self._solve(pose_of, rest // parameters, rest % parameters)
        out: FloatArray = solved[row, k]
        return out

    def head(self, poses: int) -> GridJointAngles:
        """The angles of the first ``poses`` poses."""
        out = GridJointAngles(self.task, self.arrays, self.parameter_rad, self.tool_rotation_rad)
        out.shape = (poses,) + self.shape[1:]
        return out

    def rotation_block(self, start: int, stop: int, rotation: int) -> FloatArray:
        """Angles of poses ``start … stop − 1`` at tool rotation index ``rotation``, ``(m, 1, B, K, n)``."""
        stop = min(stop, self.shape[0])
        if self._keeps and stop > start:
            # Kept grids solve whole poses once: the column problem of the best constant reads
            # every tool rotation of them, and the plan every state.
            self._keep(range(start, stop))
            return np.stack([self._kept[p][rotation : rotation + 1] for p in range(start, stop)])
        poses, parameters = np.meshgrid(np.arange(start, max(start, stop)), np.arange(self.shape[2]), indexing="ij")
        q = self._solve(poses.ravel(), np.full(poses.size, rotation, dtype=np.int64), parameters.ravel())
        return q.reshape((max(0, stop - start), 1) + self.shape[2:])

    def __array__(self, dtype: Any = None, copy: Any = None) -> FloatArray:
        q = self.block(0, self.shape[0])
        return q if dtype is None else q.astype(dtype)

    def __getitem__(self, key: Any) -> Any:
        if isinstance(key, slice) and key.step in (None, 1):
            start, stop, _ = key.indices(self.shape[0])
            return self.block(start, stop)
        return np.asarray(self)[key]

"""The path problem: per-pose redundancy grids, their values and the limits between poses.

A path visits one state per pose. A state is ``(a, b, k)``: tool rotation index ``a``
(rotation about the TCP z axis, not periodic), redundancy parameter index ``b`` (swivel
angle β or joint-3 angle E1, periodic over 2π) and IK branch ``k``. Arrays are laid
out ``(P, A, B, K)`` (``(P, A, B, K, n)`` for joint angles).

Limits between consecutive poses ``p - 1`` and ``p`` (skipped when
``segment_break[p]``):

* parameter step: the periodic distance ``|wrap(β_p − β_{p−1})|`` is at most
  ``max_parameter_step_rad`` (+ :data:`ANGLE_STEP_TOLERANCE_RAD`);
* tool-rotation step: ``|a_p − a_{p−1}|`` (rad) is at most
  ``max_tool_rotation_step_rad`` (+ :data:`ANGLE_STEP_TOLERANCE_RAD`);
* joint step: the ∞-norm ``max_i |q_i(p) − q_i(p − 1)|`` (rad), evaluated in float64
  without tolerance, is at most ``max_joint_step_rad``;
* branch: ``k`` stays the same unless ``allow_branch_change``.

The grids are uniform, so the two angular limits are whole numbers of grid steps
(:attr:`PathProblem.parameter_radius`, :attr:`PathProblem.tool_rotation_radius`).

The motion of a transition is ``|Δb|·δβ + |Δa|·δa + branch_change_cost_rad·[k changes]``
(rad), with ``|Δb|`` the periodic index distance and ``δβ``, ``δa`` the grid spacings;
the total motion of a path sums it over every transition, segment breaks included.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from pipeline.exceptions import InputError
from pipeline.sampling.grid import JointAngleSource
from pipeline.types import BoolArray, FloatArray, IntArray

# Slack added to the two angular step limits so that a step of exactly n grid spacings
# passes a limit of n spacings despite rounding of the grid values (rad).
ANGLE_STEP_TOLERANCE_RAD = 1e-9
# Largest deviation of a grid from uniform spacing that is accepted (rad).
GRID_TOLERANCE_RAD = 1e-9
# Largest joint angle accepted (rad): far beyond any joint range, and small enough for
# the float32 joint-step screening of pipeline.planning.transitions to stay tight.
MAX_JOINT_ANGLE_RAD = 1e3
# Poses per chunk when checking the value and joint-angle arrays, to bound temporary memory.
_VALIDATION_POSES_PER_CHUNK = 8


def _error(message: str, name: str) -> InputError:
    return InputError(message, field=name)


@dataclass(frozen=True, eq=False)
class PathProblem:
    """One planning problem over a layered redundancy grid (see the module docstring).

    ``values`` is the objective index of every state (NaN allowed where not valid);
    ``maximise`` says whether the worst value along the path is to be maximised
    (force capacity, stiffness) or minimised (condition number). ``valid`` marks the
    states that are reachable, inside joint limits and pass the task's constraints.
    ``q`` holds the joint angles (rad, controller convention) used by the joint-step
    limit: an array, or a :class:`~pipeline.sampling.grid.JointAngleSource` that solves
    them on demand (then ``joint_bound_rad`` is its bound); read them through
    :meth:`q_block` and :meth:`q_states`. ``parameter_rad`` (B,) is a uniform periodic grid (spacing 2π/B, ascending);
    ``tool_rotation_rad`` (A,) a uniform ascending grid (A = 1 for 6-DOF poses).
    ``segment_break[p]`` frees the transition into pose ``p`` from every limit.
    ``branch_change_cost_rad`` is the motion charged for a branch change.
    ``joint_bound_rad`` (computed) is the largest ``|q_i|`` over valid states.
    """

    values: FloatArray
    maximise: bool
    valid: BoolArray
    q: FloatArray | JointAngleSource
    parameter_rad: FloatArray
    tool_rotation_rad: FloatArray
    max_parameter_step_rad: float
    max_tool_rotation_step_rad: float
    max_joint_step_rad: float
    allow_branch_change: bool
    segment_break: BoolArray
    branch_change_cost_rad: float = math.pi
    joint_bound_rad: float = field(init=False, repr=False)  # max |q| over valid states (rad)

    def __post_init__(self) -> None:
        values = np.asarray(self.values, dtype=np.float64)
        if values.ndim != 4 or min(values.shape) < 1:
            raise _error(f"values must have shape (P, A, B, K) with every size ≥ 1, got {values.shape}", "values")
        poses, rotations, parameters, _ = values.shape
        valid = np.asarray(self.valid, dtype=bool)
        if valid.shape != values.shape:
            raise _error(f"valid must have shape {values.shape}, got {valid.shape}", "valid")
        lazy = not isinstance(self.q, np.ndarray) and hasattr(self.q, "block")
        q: FloatArray | JointAngleSource = self.q if lazy else np.ascontiguousarray(self.q, dtype=np.float64)
        if len(q.shape) != 5 or tuple(q.shape[:4]) != values.shape or q.shape[4] < 1:
            raise _error(f"q must have shape {values.shape + ('n',)}, got {q.shape}", "q")
        parameter = np.asarray(self.parameter_rad, dtype=np.float64)
        if parameter.shape != (parameters,):
            raise _error(f"parameter_rad must have shape ({parameters},), got {parameter.shape}", "parameter_rad")
        uniform = parameter[0] + 2.0 * np.pi * np.arange(parameters) / parameters
        if not np.all(np.abs(parameter - uniform) <= GRID_TOLERANCE_RAD):
            raise _error("parameter_rad must be a uniform ascending grid of spacing 2π/B", "parameter_rad")
        rotation = np.asarray(self.tool_rotation_rad, dtype=np.float64)
        if rotation.shape != (rotations,) or not np.all(np.isfinite(rotation)):
            raise _error(f"tool_rotation_rad must be {rotations} finite values", "tool_rotation_rad")
        if rotations > 1:
            spacing = (rotation[-1] - rotation[0]) / (rotations - 1)
            uniform = rotation[0] + spacing * np.arange(rotations)
            if spacing <= 0 or not np.all(np.abs(rotation - uniform) <= GRID_TOLERANCE_RAD):
                raise _error("tool_rotation_rad must be a uniform ascending grid", "tool_rotation_rad")
        for name in ("max_parameter_step_rad", "max_tool_rotation_step_rad", "max_joint_step_rad"):
            limit = float(getattr(self, name))
            if not limit >= 0.0:
                raise _error(f"{name} must be ≥ 0 (may be inf), got {limit}", name)
            object.__setattr__(self, name, limit)
        cost = float(self.branch_change_cost_rad)
        if not (math.isfinite(cost) and cost >= 0.0):
            raise _error(f"branch_change_cost_rad must be finite and ≥ 0, got {cost}", "branch_change_cost_rad")
        segment_break = np.asarray(self.segment_break, dtype=bool)
        if segment_break.shape != (poses,):
            raise _error(f"segment_break must have shape ({poses},), got {segment_break.shape}", "segment_break")
        bound = 0.0
        for start in range(0, poses, _VALIDATION_POSES_PER_CHUNK):
            chunk = slice(start, start + _VALIDATION_POSES_PER_CHUNK)
            if not np.all(np.isfinite(values[chunk][valid[chunk]])):
                raise _error("values must be finite at every valid state", "values")
            if not isinstance(q, np.ndarray):
                continue
            inside = q[chunk][valid[chunk]]
            largest = float(np.abs(inside).max()) if inside.size else 0.0
            if not largest <= MAX_JOINT_ANGLE_RAD:  # also catches NaN
                raise _error(f"q must be finite and within ±{MAX_JOINT_ANGLE_RAD:g} rad at every valid state", "q")
            bound = max(bound, largest)
        if not isinstance(q, np.ndarray):
            bound = float(q.bound_rad)
            if not bound <= MAX_JOINT_ANGLE_RAD:
                raise _error(f"q must be within ±{MAX_JOINT_ANGLE_RAD:g} rad at every valid state", "q")
        object.__setattr__(self, "joint_bound_rad", bound)
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "maximise", bool(self.maximise))
        object.__setattr__(self, "valid", valid)
        object.__setattr__(self, "q", q)
        object.__setattr__(self, "parameter_rad", parameter)
        object.__setattr__(self, "tool_rotation_rad", rotation)
        object.__setattr__(self, "allow_branch_change", bool(self.allow_branch_change))
        object.__setattr__(self, "segment_break", segment_break)
        object.__setattr__(self, "branch_change_cost_rad", cost)

    @cached_property
    def n_poses(self) -> int:
        """P, the number of poses (layers)."""
        return int(self.values.shape[0])

    @cached_property
    def state_shape(self) -> tuple[int, int, int]:
        """``(A, B, K)``: tool rotations, parameter values and branches per pose."""
        _, rotations, parameters, branches = self.values.shape
        return int(rotations), int(parameters), int(branches)

    @cached_property
    def n_states(self) -> int:
        """A·B·K, the number of states per pose."""
        rotations, parameters, branches = self.state_shape
        return rotations * parameters * branches

    @cached_property
    def n_joints(self) -> int:
        """Length of each joint vector in ``q``."""
        return int(self.q.shape[4])

    @cached_property
    def parameter_spacing_rad(self) -> float:
        """δβ = 2π/B (rad)."""
        return 2.0 * math.pi / self.state_shape[1]

    @cached_property
    def tool_rotation_spacing_rad(self) -> float:
        """δa, the tool-rotation grid spacing (rad); 0 when A = 1."""
        rotations = self.state_shape[0]
        if rotations == 1:
            return 0.0
        return float((self.tool_rotation_rad[-1] - self.tool_rotation_rad[0]) / (rotations - 1))

    @cached_property
    def parameter_radius(self) -> int:
        """Largest allowed parameter step in grid steps, at most B // 2 (the whole circle)."""
        parameters = self.state_shape[1]
        steps = (self.max_parameter_step_rad + ANGLE_STEP_TOLERANCE_RAD) / self.parameter_spacing_rad
        return int(min(math.floor(steps), parameters // 2)) if math.isfinite(steps) else parameters // 2

    @cached_property
    def tool_rotation_radius(self) -> int:
        """Largest allowed tool-rotation step in grid steps, at most A − 1."""
        rotations = self.state_shape[0]
        if rotations == 1:
            return 0
        steps = (self.max_tool_rotation_step_rad + ANGLE_STEP_TOLERANCE_RAD) / self.tool_rotation_spacing_rad
        return int(min(math.floor(steps), rotations - 1)) if math.isfinite(steps) else rotations - 1

    def q_block(self, start: int, stop: int, rotation: int | None = None) -> FloatArray:
        """Joint angles (rad) of poses ``start … stop − 1``, ``(m, A, B, K, n)`` (``A = 1`` at ``rotation``).

        A view of ``q`` when it is stored, solved on demand otherwise.
        """
        if isinstance(self.q, np.ndarray):
            return self.q[start:stop] if rotation is None else self.q[start:stop, rotation : rotation + 1]
        return self.q.block(start, stop) if rotation is None else self.q.rotation_block(start, stop, rotation)

    def q_states(self, poses: IntArray, a: IntArray, b: IntArray, k: IntArray) -> FloatArray:
        """Joint angles (rad) ``(N, n)`` of the states ``(poses, a, b, k)`` ``(N,)``."""
        if isinstance(self.q, np.ndarray):
            out: FloatArray = self.q[poses, a, b, k]
            return out
        return self.q.states(poses, a, b, k)

    def motion_rad(self, source: IntArray, target: IntArray) -> FloatArray:
        """Motion (rad) of transitions between states ``(..., 3)`` = (a, b, k) (module docstring)."""
        source = np.asarray(source, dtype=np.int64)
        target = np.asarray(target, dtype=np.int64)
        parameters = self.state_shape[1]
        db = np.abs(target[..., 1] - source[..., 1]) % parameters
        db = np.minimum(db, parameters - db)
        da = np.abs(target[..., 0] - source[..., 0])
        change = target[..., 2] != source[..., 2]
        out: FloatArray = (
            db * self.parameter_spacing_rad + da * self.tool_rotation_spacing_rad
        ) + change * self.branch_change_cost_rad
        return out

    def path_motion_rad(self, path: IntArray) -> float:
        """Total motion (rad) of a path ``(P, 3)`` of (a, b, k): the sum over its transitions."""
        path = np.asarray(path, dtype=np.int64)
        return float(np.sum(self.motion_rad(path[:-1], path[1:])))

    def nearest_parameter_index(self, value_rad: float) -> int:
        """Index of the grid parameter nearest to ``value_rad`` on the circle (lowest on a tie)."""
        distance = np.abs(np.angle(np.exp(1j * (self.parameter_rad - value_rad))))
        return int(np.argmin(distance))

    def nearest_tool_rotation_index(self, value_rad: float) -> int:
        """Index of the grid tool rotation nearest to ``value_rad`` (lowest on a tie)."""
        return int(np.argmin(np.abs(self.tool_rotation_rad - value_rad)))

    def head(self, poses: int) -> PathProblem:
        """The same problem restricted to its first ``poses`` poses (views, no copies)."""
        if not 1 <= poses <= self.n_poses:
            raise _error(f"head needs 1 ≤ poses ≤ {self.n_poses}, got {poses}", "poses")
        return replace(
            self,
            values=self.values[:poses],
            valid=self.valid[:poses],
            q=self.q[:poses] if isinstance(self.q, np.ndarray) else self.q.head(poses),
            segment_break=self.segment_break[:poses],
        )

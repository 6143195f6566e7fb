"""The sampled redundancy grid of a task: every index at every grid state."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from pipeline.types import FloatArray


class JointAngleSource(Protocol):
    """Joint angles ``(P, A, B, K, n)`` (rad) computed on demand instead of stored.

    ``bound_rad`` bounds ``|q_i|`` at every valid state; :meth:`block` gives whole
    poses, :meth:`rotation_block` one tool rotation of them, :meth:`states` one
    state per row.
    """

    shape: tuple[int, int, int, int, int]
    bound_rad: float

    @property
    def nbytes(self) -> int: ...

    def block(self, start: int, stop: int) -> FloatArray: ...

    def rotation_block(self, start: int, stop: int, rotation: int) -> FloatArray: ...

    def states(self, poses: np.ndarray, a: np.ndarray, b: np.ndarray, k: np.ndarray) -> FloatArray: ...

    def head(self, poses: int) -> JointAngleSource: ...

    def __array__(self, dtype: Any = None, copy: Any = None) -> FloatArray: ...

    def __getitem__(self, key: Any) -> Any: ...


class IndexSource(Protocol):
    """One index ``(P, A, B, K)`` evaluated on demand instead of stored
    (:class:`~pipeline.sampling.grid_index.SolvedIndex`): whole poses by ``[p]`` or
    ``[start:stop]``, single states by ``[p, a, b, k]`` with integer arrays, everything by ``np.asarray``."""

    shape: tuple[int, int, int, int]
    dtype: np.dtype[Any]

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray: ...

    def __getitem__(self, key: Any) -> Any: ...


@dataclass(frozen=True)
class SampledGrid:
    """Every index at every grid state of a task, shape ``(P, A, B, K)`` unless stated.

    ``valid`` = reachable, finite and inside joint limits. ``allowed`` (None for the
    planar seed arm) = valid, statically feasible and inside the task's constraints
    (:func:`~pipeline.sampling.constraints.states_allowed`), applied while sampling.
    An index the sampler was not asked to keep is an :class:`IndexSource`: it is
    evaluated again, exactly, where it is read.
    """

    parameter_rad: FloatArray  # (B,) β or E1 values
    tool_rotation_rad: FloatArray  # (A,)
    q: FloatArray | JointAngleSource  # (P, A, B, K, 7); solved on demand for 7-DOF arms
    valid: np.ndarray
    reachable: np.ndarray  # (P, A, B)
    singular: np.ndarray | IndexSource
    lambda_sat: FloatArray | IndexSource
    saturating_joint: np.ndarray | IndexSource
    gravity_infeasible: np.ndarray | IndexSource
    stiffness_n_per_m: FloatArray | IndexSource
    condition_number: FloatArray | IndexSource
    deflection_m: FloatArray | IndexSource
    # Smallest signed distance to the cell and to the robot itself (m) and its pair
    # (pipeline.collision.cell.CellModel.pair_names); NaN / -1 when the task has no
    # environment, None for arms without a collision model.
    clearance_m: FloatArray | IndexSource | None = None
    clearance_pair: np.ndarray | IndexSource | None = None
    allowed: np.ndarray | None = None

    @property
    def shape(self) -> tuple[int, int, int, int]:
        """``(P, A, B, K)``."""
        p, a, b, k = self.valid.shape
        return p, a, b, k

"""Joint angles of the planner benchmarks' synthetic problems, computed on demand.

``q_{p,a,b,k,i} = offset_{k,i} + amplitude_{k,i} sin(β_b + phase_{k,i} + drift_i p) + coupling_i a_a``
(rad): smooth in β, tool rotation ``a`` and pose ``p``, one sinusoid per branch and
joint. As a :class:`~pipeline.sampling.grid.JointAngleSource` it gives whole poses,
one tool rotation of them or single states, so a problem of 10⁴ poses × 360 β × 8
branches never holds its 1.6 GB of angles.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from pipeline.types import FloatArray, IntArray


@dataclass(eq=False)
class SyntheticAngles:
    """The angles ``(P, A, B, K, n)`` of the formula above; ``bound_rad`` bounds ``|q_i|`` at valid states."""

    offset: FloatArray  # (K, n) rad
    amplitude: FloatArray  # (K, n) rad
    phase: FloatArray  # (K, n) rad
    drift: FloatArray  # (n,) rad per pose
    coupling: FloatArray  # (n,) rad per rad of tool rotation
    parameter_rad: FloatArray  # (B,)
    tool_rotation_rad: FloatArray  # (A,)
    poses: int
    bound_rad: float

    shape: tuple[int, int, int, int, int] = field(init=False)  # (P, A, B, K, n)

    def __post_init__(self) -> None:
        branches, joints = self.offset.shape
        self.shape = (self.poses, self.tool_rotation_rad.size, self.parameter_rad.size, branches, joints)
        angle = self.parameter_rad[:, None, None] + self.phase  # (B, K, n)
        self._sine, self._cosine = np.sin(angle), np.cos(angle)

    @property
    def nbytes(self) -> int:
        """Bytes the array would take if it were stored."""
        return int(np.prod(self.shape)) * 8

    def _at(self, pose: FloatArray, rotation: FloatArray, parameter: IntArray | slice) -> FloatArray:
        """Angles at broadcast ``pose``, ``rotation`` (rad) and parameter index arrays, branches and joints last.

        The sine of a sum is expanded, ``sin(β + φ + d p) = sin(β + φ) cos(d p) + cos(β + φ) sin(d p)``,
        with the first factors tabulated once per (β, branch, joint): no sine per angle.
        """
        turn = self.drift * pose[..., None, None]
        sine = self._sine if isinstance(parameter, slice) else self._sine[parameter]
        cosine = self._cosine if isinstance(parameter, slice) else self._cosine[parameter]
        # offset + amplitude (sin·cos(turn) + cos·sin(turn)) + coupling·rotation, in place.
        tool = self.coupling * rotation[..., None, None]
        out: FloatArray = np.empty(np.broadcast_shapes(turn.shape, sine.shape, tool.shape))
        np.multiply(sine, np.cos(turn), out=out)
        out += cosine * np.sin(turn)
        out *= self.amplitude
        out += self.offset
        out += tool
        return out

    def block(self, start: int, stop: int) -> FloatArray:
        """Angles of poses ``start … stop − 1``, ``(m, A, B, K, n)``."""
        pose = np.arange(start, min(stop, self.poses), dtype=float)[:, None, None]
        return self._at(pose, self.tool_rotation_rad[None, :, None], slice(None))

    def rotation_block(self, start: int, stop: int, rotation: int) -> FloatArray:
        """Angles of poses ``start … stop − 1`` at tool rotation index ``rotation``, ``(m, 1, B, K, n)``."""
        pose = np.arange(start, min(stop, self.poses), dtype=float)[:, None, None]
        rotations = self.tool_rotation_rad[rotation : rotation + 1][None, :, None]
        return self._at(pose, rotations, slice(None))

    def states(self, poses: np.ndarray, a: np.ndarray, b: np.ndarray, k: np.ndarray) -> FloatArray:
        """Angles ``(N, n)`` of the states ``(poses, a, b, k)`` ``(N,)``."""
        poses, a, b, k = (np.asarray(x, dtype=np.int64).ravel() for x in (poses, a, b, k))
        every = self._at(poses.astype(float), self.tool_rotation_rad[a], b)  # (N, K, n)
        out: FloatArray = every[np.arange(poses.size), k]
        return out

    def head(self, poses: int) -> SyntheticAngles:
        """The angles of the first ``poses`` poses."""
        return replace(self, poses=poses)

    def __array__(self, dtype: Any = None, copy: Any = None) -> FloatArray:
        q = self.block(0, self.poses)
        return q if dtype is None else q.astype(dtype)

    def __getitem__(self, key: Any) -> Any:
        if isinstance(key, slice) and key.step in (None, 1):
            start, stop, _ = key.indices(self.poses)
            return self.block(start, stop)
        return np.asarray(self)[key]

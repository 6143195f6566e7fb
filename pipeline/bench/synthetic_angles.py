"""Joint angles of the planner benchmarks' synthetic problems, computed on demand.

``q_{p,a,b,k,i} = offset_{k,i} + amplitude_{k,i} sin(β_b + phase_{k,i} + drift_i p) + coupling_i a_a``
(rad): smooth in β, tool rotation ``a`` and pose ``p``, one sinusoid per branch and
joint. As a :class:`~pipeline.sampling.grid.JointAngleSource` it gives whole poses,
one tool rotation of them or single states, so a problem of 10⁴ poses × 360 β × 8
branches never holds its 1.6 GB of angles.

Blocks of poses, single states, and the joint-range check of
:func:`pipeline.bench.dp.synthetic_problem` come from compiled loops (:func:`_block_angles`,
:func:`_state_angles`, :func:`_block_inside`) that evaluate each angle by one expression
(:func:`_angle`) from the same tabulated factors, so every view gives the same angles bit
for bit (tested). The sine of a sum is expanded, ``sin(β + φ + d p) = sin(β + φ) cos(d p) +
cos(β + φ) sin(d p)``, with the first factors tabulated once per (β, branch, joint).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numba
import numpy as np

from pipeline.types import BoolArray, FloatArray


@numba.njit(cache=True, nogil=True, inline="always")
def _angle(
    sine: np.ndarray,
    cosine: np.ndarray,
    cos_turn: np.ndarray,
    sin_turn: np.ndarray,
    amplitude: np.ndarray,
    offset: np.ndarray,
    tool: np.ndarray,
    p: int,
    a: int,
    b: int,
    k: int,
    i: int,
) -> float:
    """``((sin·cos(turn) + cos·sin(turn)) · amplitude + offset) + tool`` of one angle (rad), in this order."""
    wave = sine[b, k, i] * cos_turn[p, i] + cosine[b, k, i] * sin_turn[p, i]
    angle: float = wave * amplitude[k, i] + offset[k, i] + tool[a, i]
    return angle


@numba.njit(cache=True, nogil=True)
def _block_angles(
    sine: np.ndarray,
    cosine: np.ndarray,
    cos_turn: np.ndarray,
    sin_turn: np.ndarray,
    amplitude: np.ndarray,
    offset: np.ndarray,
    tool: np.ndarray,
    out: np.ndarray,
) -> None:
    """Angles ``out (m, A, B, K, n)`` (rad) from ``sine, cosine (B, K, n)``, ``cos_turn, sin_turn (m, n)``,
    ``amplitude, offset (K, n)`` and ``tool (A, n)``."""
    m, rotations, parameters, branches, joints = out.shape
    for p in range(m):
        for a in range(rotations):
            for b in range(parameters):
                for k in range(branches):
                    for i in range(joints):
                        out[p, a, b, k, i] = _angle(
                            sine, cosine, cos_turn, sin_turn, amplitude, offset, tool, p, a, b, k, i
                        )


@numba.njit(cache=True, nogil=True, parallel=True)
def _state_angles(
    sine: np.ndarray,
    cosine: np.ndarray,
    cos_turn: np.ndarray,
    sin_turn: np.ndarray,
    amplitude: np.ndarray,
    offset: np.ndarray,
    tool: np.ndarray,
    p: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    k: np.ndarray,
    out: np.ndarray,
) -> None:
    """Angles ``out (N, n)`` (rad) of the states ``(p, a, b, k)`` ``(N,)``, ``p`` a row of ``cos_turn, sin_turn``
    (states in parallel)."""
    for j in numba.prange(out.shape[0]):
        for i in range(out.shape[1]):
            out[j, i] = _angle(sine, cosine, cos_turn, sin_turn, amplitude, offset, tool, p[j], a[j], b[j], k[j], i)


@numba.njit(cache=True, nogil=True)
def _block_inside(
    sine: np.ndarray,
    cosine: np.ndarray,
    cos_turn: np.ndarray,
    sin_turn: np.ndarray,
    amplitude: np.ndarray,
    offset: np.ndarray,
    tool: np.ndarray,
    limit: np.ndarray,
    out: np.ndarray,
) -> None:
    """``out (m, A, B, K)``: every angle of the state within ``|q_i| <= limit_i`` (rad), the angles as
    :func:`_block_angles` gives them (a NaN angle is outside)."""
    m, rotations, parameters, branches = out.shape
    joints = limit.shape[0]
    for p in range(m):
        for a in range(rotations):
            for b in range(parameters):
                for k in range(branches):
                    inside = True
                    for i in range(joints):
                        q = _angle(sine, cosine, cos_turn, sin_turn, amplitude, offset, tool, p, a, b, k, i)
                        if not abs(q) <= limit[i]:
                            inside = False
                            break
                    out[p, a, b, k] = inside


# The compiled loops' arguments: sine, cosine, cos(turn), sin(turn), amplitude, offset, tool term.
_Factors = tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]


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

    def _factors(self, poses: FloatArray, rotations: FloatArray) -> _Factors:
        """The compiled loops' arguments for the pose numbers ``poses (m,)`` at ``rotations (A',)`` (rad):
        the cosine and sine of each pose's turn ``(m, n)`` and the tool's term ``(A', n)``."""
        turn = self.drift * poses[:, None]
        tool = self.coupling * rotations[:, None]
        return (self._sine, self._cosine, np.cos(turn), np.sin(turn), self.amplitude, self.offset, tool)

    def _range(self, start: int, stop: int) -> FloatArray:
        return np.arange(start, min(stop, self.poses), dtype=float)

    def _block(self, start: int, stop: int, rotations: FloatArray) -> FloatArray:
        """Angles of poses ``start … stop − 1`` at ``rotations (A',)``, ``(m, A', B, K, n)``."""
        factors = self._factors(self._range(start, stop), rotations)
        out: FloatArray = np.empty((factors[2].shape[0], rotations.size) + self.shape[2:])
        _block_angles(*factors, out)
        return out

    def block(self, start: int, stop: int) -> FloatArray:
        """Angles of poses ``start … stop − 1``, ``(m, A, B, K, n)``."""
        return self._block(start, stop, self.tool_rotation_rad)

    def rotation_block(self, start: int, stop: int, rotation: int) -> FloatArray:
        """Angles of poses ``start … stop − 1`` at tool rotation index ``rotation``, ``(m, 1, B, K, n)``."""
        return self._block(start, stop, self.tool_rotation_rad[rotation : rotation + 1])

    def block_inside(self, start: int, stop: int, limit_rad: FloatArray) -> BoolArray:
        """Whether every angle of each state of poses ``start … stop − 1`` is within ``|q_i| <= limit_rad[i]``,
        ``(m, A, B, K)``: the check of :meth:`block` without its angles."""
        factors = self._factors(self._range(start, stop), self.tool_rotation_rad)
        out: BoolArray = np.empty((factors[2].shape[0],) + self.shape[1:4], dtype=bool)
        _block_inside(*factors, np.asarray(limit_rad, dtype=float), out)
        return out

    def states(self, poses: np.ndarray, a: np.ndarray, b: np.ndarray, k: np.ndarray) -> FloatArray:
        """Angles ``(N, n)`` of the states ``(poses, a, b, k)`` ``(N,)``."""
        poses, a, b, k = (np.asarray(x, dtype=np.int64).ravel() for x in (poses, a, b, k))
        out: FloatArray = np.empty((poses.size, self.shape[4]))
        if poses.size == 0:
            return out
        low = int(poses.min())  # the factors of every pose from the first to the last asked
        factors = self._factors(np.arange(low, int(poses.max()) + 1, dtype=float), self.tool_rotation_rad)
        _state_angles(*factors, poses - low, a, b, k, out)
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

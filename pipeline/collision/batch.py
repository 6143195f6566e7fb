"""Batched conservative clearance: the smallest signed distance over the checked pairs, per configuration.

:class:`BatchClearance` prepares the arm, its tool and the environment as flat arrays
and hands whole batches ``q (N, 7)`` to the compiled kernels of
:mod:`pipeline.collision.kernels` (forward kinematics, capsule placement, bounding-sphere
broad phase and the pair values, all in one loop over the configurations). Every body
is a capsule (segment + radius); every pair gets a value that never exceeds its exact
distance when the pair is separated and is negative when it penetrates:

- capsule–capsule, capsule–sphere, capsule–half-space and capsule–box values are exact;
- capsule–cylinder values are exact or, where the nearest point is on a rim, at most
  :data:`~pipeline.collision.codes.TANGENT_TOL_M` below the exact one;
- a mesh is bounded by the box of its vertices in its own frame (which holds its convex
  hull), understating by at most the box's farthest corner from the hull.

:attr:`BatchClearance.slack_m` is how much the minimum may understate the exact one
(adding, for a tool mesh, how far the tool's capsule reaches beyond the mesh's hull), so
a caller lets coal decide states within that of a threshold.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pipeline.collision import codes
from pipeline.collision.bodies import RobotBodies, environment_pairs, robot_bodies
from pipeline.robots.model import SerialArm, Tool
from pipeline.tasks.environment import Environment, Obstacle, ObstacleKind
from pipeline.types import FloatArray, IntArray

_KIND = {
    ObstacleKind.HALFSPACE: codes.HALFSPACE,
    ObstacleKind.SPHERE: codes.SPHERE,
    ObstacleKind.BOX: codes.BOX,
    ObstacleKind.CYLINDER: codes.CYLINDER,
    ObstacleKind.MESH: codes.MESH,
}


@dataclass(frozen=True)
class PairTable:
    """The checked pairs, in one order shared by the batched and the exact model.

    Pair ``k`` is self pair ``k`` for ``k < n_self``; then ``(body[k], obstacle[k])``.
    """

    names: tuple[tuple[str, str], ...]
    n_self: int
    env_body: np.ndarray  # (E,) body index of environment pair k - n_self
    env_obstacle: np.ndarray  # (E,) obstacle index


@dataclass(frozen=True)
class Clearance:
    """Clearance of N configurations: smallest signed distance (m, NaN for NaN q) and its pair (−1 none)."""

    distance_m: FloatArray  # (N,)
    pair: np.ndarray  # (N,) int index into PairTable.names


@dataclass(frozen=True)
class ObstacleArrays:
    """The obstacles as the kernels take them (layout in :mod:`pipeline.collision.kernels`); ``excess_m``
    bounds how far a mesh's box reaches beyond its hull (the largest over the meshes, m)."""

    kind: IntArray
    rot: FloatArray
    origin: FloatArray
    size: FloatArray
    ball: FloatArray
    excess_m: float


def obstacle_arrays(obstacles: tuple[Obstacle, ...]) -> ObstacleArrays:
    """Kind, frame, size and bounding balls of ``obstacles`` (base frame, m)."""
    count = len(obstacles)
    kind = np.array([_KIND[o.kind] for o in obstacles], dtype=np.int64)
    rot, origin = np.zeros((count, 3, 3)), np.zeros((count, 3))
    size, ball = np.zeros((count, 3)), np.zeros((count, 4))
    excess = 0.0
    for k, obstacle in enumerate(obstacles):
        r, p = obstacle.pose[:3, :3], obstacle.pose[:3, 3]
        rot[k], origin[k], ball[k, :3] = r, p, p
        dims = np.asarray(obstacle.size_m, dtype=float)
        if obstacle.kind is ObstacleKind.HALFSPACE:
            size[k], ball[k, 3] = r[:, 2], float(r[:, 2] @ p)  # normal z of its frame; offset
        elif obstacle.kind is ObstacleKind.SPHERE:
            size[k, 0] = ball[k, 3] = dims[0]
        elif obstacle.kind is ObstacleKind.BOX:
            size[k] = dims / 2
            ball[k, 3] = np.linalg.norm(dims / 2)
        elif obstacle.kind is ObstacleKind.CYLINDER:
            size[k, :2] = dims[0], dims[1] / 2
            ball[k, 3] = np.hypot(dims[0], dims[1] / 2)
        else:  # a mesh: its vertices' box, and the ball about their mean (in the hull) through the farthest
            vertices = np.asarray(obstacle.vertices_m, dtype=float)
            lo, hi = vertices.min(axis=0), vertices.max(axis=0)
            mean = vertices.mean(axis=0)
            origin[k], size[k] = p + r @ ((lo + hi) / 2), (hi - lo) / 2
            ball[k, :3], ball[k, 3] = p + r @ mean, np.linalg.norm(vertices - mean, axis=1).max()
            # The box's distance to the hull is largest at a corner, and at most that corner's nearest vertex.
            corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
            nearest = np.linalg.norm(corners[:, None, :] - vertices[None, :, :], axis=-1).min(axis=1)
            excess = max(excess, float(nearest.max()))
    return ObstacleArrays(kind, rot, origin, size, ball, excess)


def _kernels() -> tuple[Callable[..., None], Callable[..., None], Callable[..., None]]:
    """The compiled kernels (clearance on numba's threads, clearance on this one, pair values), imported on
    first use: loading numba takes about a second, which commands that compute no clearance (and every
    error exit) do not pay."""
    from pipeline.collision import kernels

    return kernels.clearance, kernels.clearance_rows, kernels.pair_values


def quarter_turn_columns(rotations: FloatArray) -> IntArray:
    """``(n, 3)``: for each rotation ``(n, 3, 3)`` that is a signed permutation (entries exactly 0 and ±1),
    the row of each column's non-zero entry; −1 in every column of any other rotation (see
    :mod:`pipeline.collision.kernels`)."""
    magnitude = np.abs(rotations)
    rows = np.argmax(magnitude, axis=1).astype(np.int64)
    ones = (magnitude.sum(axis=1) == 1.0).all(axis=1) & (magnitude.sum(axis=2) == 1.0).all(axis=1)
    signed = ((magnitude == 0.0) | (magnitude == 1.0)).all(axis=(1, 2)) & ones
    rows[~signed] = -1
    return np.ascontiguousarray(rows)


PARALLEL_FROM = 2048  # configurations from which a batch is spread over numba's threads (smaller: one thread)


class BatchClearance:
    """Conservative clearance of an arm with its tool in an environment, compiled and batched over configurations."""

    def __init__(self, arm: SerialArm, tool: Tool, environment: Environment) -> None:
        self.arm = arm
        self.bodies: RobotBodies = robot_bodies(arm, tool)
        self.environment = environment
        bodies, obstacles = self.bodies, environment.obstacles
        env_body, env_obstacle = np.nonzero(environment_pairs(bodies, environment))
        names = [(bodies.names[i], bodies.names[j]) for i, j in bodies.self_pairs]
        names += [(bodies.names[m], obstacles[o].name) for m, o in zip(env_body, env_obstacle, strict=True)]
        n_self = len(bodies.self_pairs)
        self.pairs = PairTable(tuple(names), n_self, env_body, env_obstacle)
        self.obstacles = obstacle_arrays(obstacles)
        cylinders = any(o.kind is ObstacleKind.CYLINDER for o in obstacles)
        self.slack_m = (codes.TANGENT_TOL_M if cylinders else 0.0) + self.obstacles.excess_m + bodies.tool_excess_m
        if (np.diff(bodies.frame) < 0).any():
            raise ValueError(f"the bodies must be in increasing order of frame (got frames {bodies.frame.tolist()})")
        half_length = np.linalg.norm(bodies.b - bodies.a, axis=-1) / 2
        size = np.stack([bodies.radius, half_length, half_length + bodies.radius], axis=1)
        pairs = np.concatenate([bodies.self_pairs.reshape(-1, 2), np.stack([env_body, env_obstacle], axis=1)])
        self._chain = (np.array(arm.origin_rotations(), dtype=float), np.array(arm.origin_translations(), dtype=float))
        o = self.obstacles
        n_bodies = len(bodies.names)
        chain = (
            *self._chain,
            quarter_turn_columns(self._chain[0]),
            np.ascontiguousarray(bodies.frame, dtype=np.int64),
            np.ascontiguousarray(np.stack([bodies.a, bodies.b], axis=1), dtype=float),
            np.ascontiguousarray(size, dtype=float),
            np.ascontiguousarray(pairs, dtype=np.int64),
            n_self,
        )
        self._values_model = (*chain, o.kind, o.rot, o.origin, o.size, o.ball)
        # Closed-form pairs in the order the kernel values them: self pairs nearest in the chain first (most
        # often the nearest), then half-spaces, then spheres.
        i, j = bodies.self_pairs.reshape(-1, 2).T
        kinds = o.kind[env_obstacle]
        closed = np.concatenate([
            np.argsort(bodies.frame[j] - bodies.frame[i], kind="stable"),
            n_self + np.flatnonzero(kinds == codes.HALFSPACE),
            n_self + np.flatnonzero(kinds == codes.SPHERE),
        ]).astype(np.int64)  # fmt: skip
        self._clearance_model = (*self._values_model, closed)
        self._no_values = np.empty((0, len(names)))
        self._unplaced = np.empty((0, n_bodies, 2, 3))

    def _configurations(self, q: FloatArray) -> FloatArray:
        return np.ascontiguousarray(np.asarray(q, dtype=float).reshape(-1, self.arm.n_joints))

    def evaluate(self, q: FloatArray, threads: int | None = None) -> Clearance:
        """Clearance of configurations ``q (..., 7)`` (rad); leading shape kept. A batch of at least
        :data:`PARALLEL_FROM` configurations runs on ``threads`` of numba's threads (default: all of
        them, ``numba.config.NUMBA_NUM_THREADS``, whatever another stage set before); the result does
        not depend on it."""
        q = np.asarray(q, dtype=float)
        lead = q.shape[:-1]
        flat = self._configurations(q)
        distance = np.empty(flat.shape[0])
        pair = np.empty(flat.shape[0], dtype=np.int64)
        if not self.pairs.names:
            distance[:] = np.where(np.isfinite(flat).all(axis=-1), np.inf, np.nan)
            pair[:] = -1
        else:
            n = flat.shape[0]
            if n >= PARALLEL_FROM:
                spread = _kernels()[0]
                import numba  # loaded with the kernels

                numba.set_num_threads(threads or numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]
                spread(flat, *self._clearance_model, distance, pair)
            else:
                _kernels()[1](0, n, flat, *self._clearance_model, distance, pair)
        return Clearance(distance.reshape(lead), pair.reshape(lead))

    def pair_distances(self, q: FloatArray) -> FloatArray:
        """Conservative signed distance of every checked pair, ``(N, pairs)`` (m), of configurations ``q (N, 7)``."""
        flat = self._configurations(q)
        values = np.empty((flat.shape[0], len(self.pairs.names)))
        if flat.shape[0]:
            _kernels()[2](flat, *self._values_model, values, self._unplaced)
        return values

    def segments(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """World segment ends ``(N, M, 3)`` of every body at configurations ``q (N, 7)`` (NaN for a non-finite q)."""
        flat = self._configurations(q)
        n, m = flat.shape[0], len(self.bodies.names)
        placed = np.empty((n, m, 2, 3))
        if n:
            _kernels()[2](flat, *self._values_model, self._no_values, placed)
        return placed[:, :, 0], placed[:, :, 1]

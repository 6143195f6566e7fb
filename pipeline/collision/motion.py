"""The joint motion between consecutive planned states, checked for collision.

The controller moves between two planned configurations by joint interpolation
(``q(t) = q_a + t (q_b − q_a)``, PTP). :func:`check_motion` evaluates every
intermediate configuration at a resolution of at most :data:`MOTION_RESOLUTION_RAD`
of joint motion (the largest joint step between two checks) with the batched bound,
and lets coal decide every configuration whose bound is below the clearance limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pipeline.collision.cell import cell_model
from pipeline.tasks.task import Task
from pipeline.types import FloatArray

MOTION_RESOLUTION_RAD = math.radians(1.0)


@dataclass(frozen=True)
class MotionStep:
    """The motion from pose ``start`` to pose ``start + 1``: its worst clearance (m), pair, and where.

    ``at`` is the fraction of the motion (0 at pose ``start``, 1 at the next) of the worst check.
    """

    start: int
    checks: int
    clearance_m: float
    pair: str
    at: float = 0.0


@dataclass(frozen=True)
class MotionCheck:
    """Every motion of a plan; ``colliding`` lists those whose worst clearance is below the limit."""

    resolution_rad: float
    limit_m: float
    steps: tuple[MotionStep, ...]

    @property
    def colliding(self) -> tuple[MotionStep, ...]:
        """The motions that come closer than the limit."""
        return tuple(s for s in self.steps if s.clearance_m < self.limit_m)


def check_motion(task: Task, q: FloatArray, resolution_rad: float = MOTION_RESOLUTION_RAD) -> MotionCheck | None:
    """Check the motions between the planned configurations ``q (P, 7)``; ``None`` without an environment."""
    model = cell_model(task)
    if model is None:
        return None
    q = np.asarray(q, dtype=float)
    steps = []
    for start in range(q.shape[0] - 1):
        delta = q[start + 1] - q[start]
        count = max(1, math.ceil(float(np.abs(delta).max()) / resolution_rad))
        t = np.linspace(0.0, 1.0, count + 1)
        path = q[start] + t[:, None] * delta
        bound = model.batch.evaluate(path)
        distance, pair = bound.distance_m.copy(), bound.pair.copy()
        near = distance < model.limit_m
        if near.any():
            distance[near], pair[near] = model.exact.clearance(path[near])
        worst = int(np.argmin(distance))
        name = " vs ".join(model.pair_names[pair[worst]]) if pair[worst] >= 0 else ""
        steps.append(MotionStep(start, count + 1, float(distance[worst]), name, float(t[worst])))
    return MotionCheck(resolution_rad, model.limit_m, tuple(steps))

"""The robot's collision bodies and the pairs that are checked, as arrays.

Bodies are the link capsules of :mod:`pipeline.robots.collision` plus the tool: the
capsule of radius ``Tool.collision_radius_m`` (0 when not given) from the flange origin
to the TCP point, carried by link 7 — or, for a tool with a collision mesh, a capsule
holding the mesh's vertices (:func:`bounding_capsule`; the exact model uses the mesh's
hull, which the capsule holds, so the capsule's distances never exceed the hull's and
fall short of them by at most :attr:`RobotBodies.tool_excess_m`). Body ``k`` rides on
frame ``frame[k]`` (0 = base, i = link i) with its segment ``a[k]``–``b[k]`` in that frame (m).

Checked pairs:

- self-collision: bodies on links that are not adjacent (link numbers differ by 2 or
  more; the tool counts as link 8), not both in one filter group (the wrist group 5, 6,
  7, which holds the tool too), and not already touching at q = 0 (the rule MoveIt's
  setup assistant applies to pairs in contact in the default pose);
- environment: every moving body (links 1-7, the tool) against every obstacle, except
  the bodies the obstacle allows (``Obstacle.allowed``). The base, which does not move,
  is checked once against the environment (:func:`pipeline.collision.exact.base_contacts`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.robots.collision import ARM_COLLISION, ArmCollision
from pipeline.robots.model import SerialArm, Tool
from pipeline.tasks.environment import Environment
from pipeline.types import FloatArray

TOOL_LINK = 8  # the tool's place in the chain for the adjacency rule


@dataclass(frozen=True)
class RobotBodies:
    """Collision capsules of an arm and its tool, and the pairs checked among them."""

    names: tuple[str, ...]  # "link_0" ... "link_7", "tool"
    frame: np.ndarray  # (M,) int: 0 = base, i = link i's frame
    a: FloatArray  # (M, 3) segment start in its frame (m)
    b: FloatArray  # (M, 3) segment end in its frame (m)
    radius: FloatArray  # (M,) m
    self_pairs: np.ndarray  # (S, 2) int: body indices checked against each other
    tool_excess_m: float = 0.0  # how far the tool's capsule may reach beyond its mesh's hull (m)


def bounding_capsule(vertices: FloatArray, candidates: int = 21) -> tuple[FloatArray, FloatArray, float, float]:
    """A capsule holding points ``vertices (V, 3)``: segment ends, radius (m), and its excess over their hull.

    The axis is the points' principal axis through their mean; of ``candidates`` segments
    spanning less and less of the points' extent along it, the one whose capsule (radius:
    the largest distance of a point to the segment) has the least volume is kept. The
    excess bounds how far a point of the capsule can be from the hull: the distance to
    the hull is convex along the segment, so at most that of an end (itself at most its
    distance to the nearest point) plus the radius.
    """
    from pipeline.collision.primitives import segment_segment_distance  # loads numba: only when needed

    mean = vertices.mean(axis=0)
    centred = vertices - mean
    axis = np.linalg.svd(centred, full_matrices=False)[2][0] if len(vertices) > 1 else np.array([0.0, 0.0, 1.0])
    t = centred @ axis
    lo, hi = float(t.min()), float(t.max())
    best: tuple[float, FloatArray, FloatArray, float] | None = None
    for shrink in np.linspace(0.0, (hi - lo) / 2, candidates):
        a, b = mean + (lo + shrink) * axis, mean + (hi - shrink) * axis
        n = len(vertices)
        radius = float(segment_segment_distance(vertices, vertices, np.broadcast_to(a, (n, 3)),
                                                np.broadcast_to(b, (n, 3))).max())  # fmt: skip
        length = float(np.linalg.norm(b - a))
        volume = np.pi * radius**2 * length + 4.0 / 3.0 * np.pi * radius**3
        if best is None or volume < best[0]:
            best = (volume, a, b, radius)
    assert best is not None
    _, a, b, radius = best
    excess = max(float(np.linalg.norm(vertices - end, axis=1).min()) for end in (a, b)) + radius
    return a, b, radius, excess


def _chain_place(name: str) -> int:
    return TOOL_LINK if name == "tool" else int(name.split("_")[1])


def robot_bodies(arm: SerialArm, tool: Tool) -> RobotBodies:
    """The bodies of ``arm`` (registered in :data:`ARM_COLLISION`) with ``tool``."""
    model: ArmCollision = ARM_COLLISION[arm.name]
    names = [f"link_{c.link}" for c in model.capsules]
    frame = [c.link for c in model.capsules]
    a = [c.a_m for c in model.capsules]
    b = [c.b_m for c in model.capsules]
    radius = [c.radius_m for c in model.capsules]
    flange = np.array([0.0, 0.0, arm.flange_offset_m])
    tip = flange + tool.tcp_matrix[:3, 3]
    excess = 0.0
    if tool.collision_mesh is not None:
        start, end, tool_radius, excess = bounding_capsule(np.asarray(tool.collision_mesh.vertices_m, dtype=float))
        start, end = start + flange, end + flange
    else:
        start, end, tool_radius = flange, tip, tool.collision_radius_m or 0.0
    names.append("tool")
    frame.append(arm.n_joints)
    a.append(tuple(start))
    b.append(tuple(end))
    radius.append(tool_radius)
    arr_a, arr_b, arr_r = np.asarray(a, float), np.asarray(b, float), np.asarray(radius, float)
    groups = [set(g) | ({TOOL_LINK} if arm.n_joints in g else set()) for g in model.filter_groups]
    candidates = []
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            li, lj = _chain_place(names[i]), _chain_place(names[j])
            if abs(li - lj) < 2 or any(li in g and lj in g for g in groups):
                continue
            candidates.append((i, j))
    pairs = np.asarray(candidates, dtype=np.int64).reshape(-1, 2)
    # Drop pairs touching at q = 0.
    from pipeline.collision.primitives import segment_segment_distance  # loads numba: only when needed
    from pipeline.kinematics.forward import chain_frames

    frames = chain_frames(arm, np.zeros(arm.n_joints))
    rot = np.concatenate([np.eye(3)[None], frames.rotations])
    pos = np.concatenate([np.zeros((1, 3)), frames.positions])
    fr = np.asarray(frame)
    wa = np.einsum("mij,mj->mi", rot[fr], arr_a) + pos[fr]
    wb = np.einsum("mij,mj->mi", rot[fr], arr_b) + pos[fr]
    gap = segment_segment_distance(wa[pairs[:, 0]], wb[pairs[:, 0]], wa[pairs[:, 1]], wb[pairs[:, 1]])
    apart = gap - arr_r[pairs[:, 0]] - arr_r[pairs[:, 1]] > 0
    return RobotBodies(tuple(names), fr, arr_a, arr_b, arr_r, pairs[apart], excess)


def environment_pairs(bodies: RobotBodies, environment: Environment) -> np.ndarray:
    """``(M, O)`` bool: moving body ``m`` is checked against obstacle ``o``."""
    moving = bodies.frame > 0
    allowed = np.array(
        [[name in obstacle.allowed for obstacle in environment.obstacles] for name in bodies.names], dtype=bool
    ).reshape(len(bodies.names), len(environment.obstacles))
    out: np.ndarray = moving[:, None] & ~allowed
    return out

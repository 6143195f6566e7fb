"""The compiled kernels: forward kinematics against chain_frames, segment–box/cylinder against brute force."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pipeline.collision import kernels, primitives
from pipeline.collision.batch import BatchClearance, quarter_turn_columns
from pipeline.collision.codes import TANGENT_TOL_M
from pipeline.geometry import rpy_matrix
from pipeline.kinematics.forward import chain_frames
from pipeline.robots import ROBOTS
from pipeline.robots.model import SerialArm
from pipeline.tasks.environment import Environment, Obstacle, ObstacleKind

from .test_batch import TOOL, random_cell


@pytest.mark.parametrize("robot", ["iiwa14", "iiwa7"])
def test_kernel_forward_kinematics_equals_chain_frames_to_1e12(robot: str) -> None:
    """The segment ends the kernel places (both ends of every body, base and links 1-7, tool) against
    the same points placed with :func:`chain_frames`; three bodies with points off their frame's axes."""
    arm = ROBOTS[robot]
    q = np.random.default_rng(3).uniform(-1.0, 1.0, (257, 7)) * np.asarray(arm.q_max_rad)
    ref = chain_frames(arm, q)
    batch = BatchClearance(arm, TOOL, Environment(()))
    a, b = batch.segments(q)
    bodies = batch.bodies
    rot = np.concatenate([np.broadcast_to(np.eye(3), (257, 1, 3, 3)), ref.rotations], axis=1)[:, bodies.frame]
    pos = np.concatenate([np.zeros((257, 1, 3)), ref.positions], axis=1)[:, bodies.frame]
    np.testing.assert_allclose(a, np.einsum("nmij,mj->nmi", rot, bodies.a) + pos, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b, np.einsum("nmij,mj->nmi", rot, bodies.b) + pos, rtol=0, atol=1e-12)
    assert a.shape == (257, len(bodies.names), 3)
    q[5, 3] = np.nan
    assert np.isnan(batch.segments(q)[0][5]).all()
    # Every frame with points along each of its axes: its whole rotation, not only the bodies' offsets.
    frames = np.repeat(np.arange(8), 2)
    ends = np.tile(np.array([[[0.3, 0.0, 0.0], [0.0, 0.2, 0.0]], [[0.0, 0.0, 0.4], [0.1, -0.2, 0.3]]]), (8, 1, 1))
    q[5, 3] = 0.0
    ref = chain_frames(arm, q)
    rot = np.concatenate([np.broadcast_to(np.eye(3), (257, 1, 3, 3)), ref.rotations], axis=1)[:, frames]
    pos = np.concatenate([np.zeros((257, 1, 3)), ref.positions], axis=1)[:, frames]
    expected = np.einsum("nmij,mej->nmei", rot, ends) + pos[:, :, None, :]
    rotations = np.array(arm.origin_rotations())
    columns = quarter_turn_columns(rotations)
    assert (columns >= 0).all()  # the iiwa's origins are quarter turns: the permuted path
    cases = [("permuted", columns), ("multiplied", np.full((7, 3), -1))]
    placed = {name: _placed(arm, q, frames, ends, cols) for name, cols in cases}
    np.testing.assert_allclose(placed["permuted"], expected, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(placed["permuted"], placed["multiplied"])  # the same numbers, bit for bit


def _placed(arm: SerialArm, q: np.ndarray, frames: np.ndarray, ends: np.ndarray, columns: np.ndarray) -> np.ndarray:
    """Segment ends ``ends`` of frames ``frames`` placed by the compiled kernel, with origin columns ``columns``."""
    placed = np.empty((q.shape[0], frames.size, 2, 3))
    no_pairs = np.empty((0, 2), dtype=np.int64)
    kernels.pair_values(
        q, np.array(arm.origin_rotations()), np.array(arm.origin_translations()),
        np.ascontiguousarray(columns, dtype=np.int64), frames, ends, np.zeros((frames.size, 3)), no_pairs, 0,
        np.empty(0, dtype=np.int64), np.empty((0, 3, 3)), np.empty((0, 3)), np.empty((0, 3)), np.empty((0, 4)),
        np.empty((0, 0)), placed,
    )  # fmt: skip
    return placed


def test_quarter_turn_columns_only_for_signed_permutations() -> None:
    """Signed permutations get each column's row; a rotation with any other entry gets −1 everywhere
    (it is multiplied out), and the kernel places frames after such an origin as chain_frames does."""
    quarter = np.array([[[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]], [[0.0, 1.0, 0.0], [0.0, 0.0, -1.0],
                                                                               [-1.0, 0.0, 0.0]]])  # fmt: skip
    np.testing.assert_array_equal(quarter_turn_columns(quarter), [[0, 2, 1], [2, 0, 1]])
    near = quarter.copy()
    near[0, 1, 2] = 1.0 - 2.0**-52  # one ulp off: not a signed permutation, multiplied out
    columns = quarter_turn_columns(np.concatenate([near, rpy_matrix((0.3, -0.2, 1.1))[None]]))
    np.testing.assert_array_equal(columns, [[-1, -1, -1], [2, 0, 1], [-1, -1, -1]])
    arm = dataclasses.replace(ROBOTS["iiwa14"], joint_rpy_rad=((0.3, -0.2, 1.1), *ROBOTS["iiwa14"].joint_rpy_rad[1:]))
    cols = quarter_turn_columns(np.array(arm.origin_rotations()))
    assert (cols[0] == -1).all() and (cols[1:] >= 0).all()
    q = np.random.default_rng(5).uniform(-1.0, 1.0, (33, 7)) * np.asarray(arm.q_max_rad)
    frames = np.repeat(np.arange(8), 2)
    ends = np.tile(np.array([[[0.3, 0.0, 0.0], [0.0, 0.2, 0.0]], [[0.0, 0.0, 0.4], [0.1, -0.2, 0.3]]]), (8, 1, 1))
    ref = chain_frames(arm, q)
    rot = np.concatenate([np.broadcast_to(np.eye(3), (33, 1, 3, 3)), ref.rotations], axis=1)[:, frames]
    pos = np.concatenate([np.zeros((33, 1, 3)), ref.positions], axis=1)[:, frames]
    expected = np.einsum("nmij,mej->nmei", rot, ends) + pos[:, :, None, :]
    np.testing.assert_allclose(_placed(arm, q, frames, ends, cols), expected, rtol=0, atol=1e-12)


def _brute(sdf: object, local: np.ndarray, samples: int = 20001) -> np.ndarray:
    t = np.linspace(0.0, 1.0, samples)
    points = local[:, None, :3] + t[None, :, None] * (local[:, None, 3:] - local[:, None, :3])
    out: np.ndarray = sdf(points).min(axis=1)  # type: ignore[operator]
    return out


def _box_sdf(p: np.ndarray, half: np.ndarray) -> np.ndarray:
    g = np.abs(p) - half
    return np.where(g.max(axis=-1) > 0, np.linalg.norm(np.maximum(g, 0), axis=-1), g.max(axis=-1))


def _cylinder_sdf(p: np.ndarray, radius: float, half_length: float) -> np.ndarray:
    radial, axial = np.hypot(p[..., 0], p[..., 1]) - radius, np.abs(p[..., 2]) - half_length
    outside = np.hypot(np.maximum(radial, 0), np.maximum(axial, 0))
    return np.where((radial > 0) | (axial > 0), outside, np.maximum(radial, axial))


@pytest.mark.parametrize("shape", ["box", "cylinder"])
def test_segment_primitive_distance_is_a_tight_lower_bound(shape: str) -> None:
    """Exact (to the tangent tolerance) where the segment is outside; negative where it enters."""
    rng = np.random.default_rng(11)
    local = rng.uniform(-0.6, 0.6, (400, 6))
    local[:40, 3:] = local[:40, :3]  # points
    local[40:80, 5] = local[40:80, 2]  # level with an end face (cylinder) / parallel to a face (box)
    local[80:120, :2] = local[80:120, 3:5] = rng.uniform(-0.1, 0.1, (40, 2))  # along the axis
    size = np.array([[0.15, 0.25, 0.1]]) if shape == "box" else np.array([[0.12, 0.3, 0.0]])
    ts = np.empty(8)
    if shape == "box":
        closed = np.array([primitives.segment_box(*row, *size[0], ts) for row in local])
    else:
        closed = np.array([primitives.segment_cylinder(*row, *size[0, :2], ts) for row in local])
    if shape == "box":
        brute = _brute(lambda p: _box_sdf(p, size[0]), local)
    else:
        brute = _brute(lambda p: _cylinder_sdf(p, size[0, 0], size[0, 1]), local)
    outside = brute > 0
    assert outside.sum() > 250 and (~outside).sum() > 20
    assert (closed[outside] <= brute[outside] + 1e-12).all()
    # 20,001 samples of a segment at most 2.1 m long: the brute minimum is within 1e-4 m.
    assert (brute[outside] - closed[outside] <= 1e-4 + TANGENT_TOL_M).all()
    assert (closed[~outside] <= 1e-12).all()


def test_pruned_minimum_equals_the_minimum_of_every_pair_and_nan_stays_nan() -> None:
    arm = ROBOTS["iiwa14"]
    batch = BatchClearance(arm, TOOL, random_cell(4))
    q = np.random.default_rng(9).uniform(-1.0, 1.0, (500, 7)) * np.asarray(arm.q_max_rad)
    q[3, 2], q[7, 0] = np.nan, np.inf
    every = batch.pair_distances(q)
    c = batch.evaluate(q)
    finite = np.isfinite(q).all(axis=1)
    assert np.isnan(c.distance_m[~finite]).all() and (c.pair[~finite] == -1).all()
    assert np.isnan(every[~finite]).all()
    np.testing.assert_array_equal(c.distance_m[finite], every[finite].min(axis=1))
    np.testing.assert_array_equal(every[finite][np.arange(finite.sum()), c.pair[finite]], c.distance_m[finite])
    assert batch.evaluate(q.reshape(20, 25, 7)).distance_m.shape == (20, 25)


def test_threads_and_chunks_do_not_change_the_result() -> None:
    """Spread over numba's threads or on one, in one call or split at a chunk's start: the same values and
    pairs, each the minimum of every pair's value."""
    arm = ROBOTS["iiwa14"]
    batch = BatchClearance(arm, TOOL, random_cell(2))
    count = 3 * kernels.CHUNK + 5
    q = np.ascontiguousarray(np.random.default_rng(21).uniform(-1.0, 1.0, (count, 7)) * np.asarray(arm.q_max_rad))
    model = batch._clearance_model
    spread = np.empty(count), np.empty(count, dtype=np.int64)
    kernels.clearance(q, *model, *spread)
    one = np.empty(count), np.empty(count, dtype=np.int64)
    kernels.clearance_rows(0, kernels.CHUNK, q, *model, *one)
    kernels.clearance_rows(kernels.CHUNK, count, q, *model, *one)
    np.testing.assert_array_equal(spread[0], one[0])
    np.testing.assert_array_equal(spread[1], one[1])
    every = batch.pair_distances(q)
    np.testing.assert_array_equal(spread[0], every.min(axis=1))
    np.testing.assert_array_equal(every[np.arange(count), spread[1]], spread[0])


def test_lane_skips_are_exact_near_a_mesh_box_and_in_blocks_cut_short() -> None:
    """A wedge (a tetrahedron whose vertices' box is far larger than its hull; the nearest obstacle in most
    configurations) beside a sphere and a tilted post, at configurations that fill whole blocks and a last
    short one: the minimum is the minimum of every pair's value, and a slice of the batch starting inside a
    block gets the same values and pairs as the whole."""
    arm = ROBOTS["iiwa14"]
    tetra = np.array([[-0.4, -0.02, 0.0], [0.4, 0.02, 0.0], [0.0, 0.3, -0.25], [0.05, -0.3, 0.25]])
    faces = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
    pose = np.eye(4)
    pose[:3, 3] = (0.45, 0.1, 0.6)
    post = np.eye(4)
    post[:3, :3] = rpy_matrix((0.4, 0.0, 0.3))
    post[:3, 3] = (-0.3, 0.35, 0.7)
    ball = np.eye(4)
    ball[:3, 3] = (0.1, -0.45, 0.9)
    cell = Environment(
        (
            Obstacle("table", ObstacleKind.HALFSPACE, np.eye(4), (), frozenset({"link_0"})),
            Obstacle("wedge", ObstacleKind.MESH, pose, (), frozenset(), tetra, faces),
            Obstacle("post", ObstacleKind.CYLINDER, post, (0.06, 0.8), frozenset()),
            Obstacle("ball", ObstacleKind.SPHERE, ball, (0.12,), frozenset()),
        )
    )
    batch = BatchClearance(arm, TOOL, cell)
    q = np.random.default_rng(31).uniform(-1.0, 1.0, (2 * kernels.CHUNK + 37, 7)) * np.asarray(arm.q_max_rad)
    every = batch.pair_distances(q)
    c = batch.evaluate(q)
    np.testing.assert_array_equal(c.distance_m, every.min(axis=1))
    np.testing.assert_array_equal(every[np.arange(q.shape[0]), c.pair], c.distance_m)
    assert (c.pair >= batch.pairs.n_self).any() and (c.pair < batch.pairs.n_self).any()
    part = batch.evaluate(q[5:70])
    np.testing.assert_array_equal(part.distance_m, c.distance_m[5:70])
    np.testing.assert_array_equal(part.pair, c.pair[5:70])

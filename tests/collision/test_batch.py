"""The batched clearance model against Pinocchio + coal on random seeded configurations and cells."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.collision.batch import PARALLEL_FROM, BatchClearance
from pipeline.collision.exact import ExactClearance
from pipeline.collision.primitives import segment_segment_distance
from pipeline.robots import ROBOTS
from pipeline.robots.model import Tool, tcp_from_offset_tilt
from pipeline.tasks.environment import Environment, Obstacle, ObstacleKind

# coal's GJK/EPA agree with closed forms to about 1e-9 m on these shapes; the stated margin.
MARGIN_M = 1e-6
TOOL = Tool(name="drill", tcp=tcp_from_offset_tilt(0.05, np.radians(20.0), 0.20), collision_radius_m=0.03)


def _pose(rng: np.random.Generator, centre: np.ndarray) -> np.ndarray:
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = rng.uniform(-np.pi, np.pi)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    out = np.eye(4)
    out[:3, :3] = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
    out[:3, 3] = centre
    return out


def random_cell(seed: int) -> Environment:
    """Ten primitives around the arm: a table, boxes, cylinders, spheres, a mesh (a cube's hull)."""
    rng = np.random.default_rng(seed)
    obstacles = [Obstacle("table", ObstacleKind.HALFSPACE, np.eye(4), (), frozenset({"link_0"}))]
    kinds = [ObstacleKind.BOX] * 3 + [ObstacleKind.CYLINDER] * 3 + [ObstacleKind.SPHERE] * 2 + [ObstacleKind.MESH]
    cube = np.array([[x, y, z] for x in (-0.1, 0.1) for y in (-0.05, 0.07) for z in (-0.08, 0.12)])
    faces = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                      [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])  # fmt: skip
    for k, kind in enumerate(kinds):
        radius = rng.uniform(0.35, 0.9)
        angle = rng.uniform(-np.pi, np.pi)
        centre = np.array([radius * np.cos(angle), radius * np.sin(angle), rng.uniform(0.2, 1.2)])
        size: tuple[float, ...] = {
            ObstacleKind.BOX: tuple(rng.uniform(0.05, 0.4, 3)),
            ObstacleKind.CYLINDER: (rng.uniform(0.03, 0.15), rng.uniform(0.1, 0.5)),
            ObstacleKind.SPHERE: (rng.uniform(0.03, 0.15),),
            ObstacleKind.MESH: (),
        }[kind]
        mesh = kind is ObstacleKind.MESH
        obstacles.append(Obstacle(f"o{k}", kind, _pose(rng, centre), size, frozenset(),
                                  cube if mesh else None, faces if mesh else None))  # fmt: skip
    return Environment(tuple(obstacles))


@pytest.mark.parametrize("robot", ["iiwa14", "iiwa7"])
@pytest.mark.parametrize("seed", [0, 1])
def test_batched_model_never_reports_more_clearance_than_coal(robot: str, seed: int) -> None:
    arm = ROBOTS[robot]
    batch = BatchClearance(arm, TOOL, random_cell(seed))
    exact = ExactClearance(batch, TOOL)
    rng = np.random.default_rng(100 + seed)
    q = rng.uniform(-1.0, 1.0, (300, 7)) * np.asarray(arm.q_max_rad)
    bound = batch.pair_distances(q)
    truth = np.array([exact.pair_distances(row) for row in q])
    assert bound.shape == truth.shape == (300, len(batch.pairs.names))
    separated = truth >= 0
    assert (bound[separated] <= truth[separated] + MARGIN_M).all()
    assert (bound[~separated] < 0).all(), "a penetration coal sees is a penetration of the bound"
    # Per configuration: the minimum and its sign; the minimum is at most the sampling slack
    # below coal's (pairs far from the minimum may keep a looser bounding-sphere bound).
    c = batch.evaluate(q)
    d, _ = exact.clearance(q)
    assert (c.distance_m[d >= 0] <= d[d >= 0] + MARGIN_M).all()
    assert (d[d >= 0] - c.distance_m[d >= 0] <= batch.slack_m + MARGIN_M).all()
    assert (c.distance_m[d < 0] < 0).all()
    assert (d < 0).any() and (d >= 0).any(), "the sample holds both colliding and free configurations"


def test_exact_pairs_agree_with_coal_to_1e9() -> None:
    """Capsule-capsule, capsule-sphere and capsule-half-space pairs are closed forms: equal to coal."""
    arm = ROBOTS["iiwa14"]
    cell = random_cell(3)
    batch = BatchClearance(arm, TOOL, cell)
    exact = ExactClearance(batch, TOOL)
    q = np.random.default_rng(7).uniform(-1.0, 1.0, (100, 7)) * np.asarray(arm.q_max_rad)
    bound = batch.pair_distances(q)
    truth = np.array([exact.pair_distances(row) for row in q])
    kinds = [cell.obstacles[o].kind for o in batch.pairs.env_obstacle]
    closed = np.r_[
        np.ones(batch.pairs.n_self, bool), [k in (ObstacleKind.SPHERE, ObstacleKind.HALFSPACE) for k in kinds]
    ]
    np.testing.assert_allclose(bound[:, closed], truth[:, closed], atol=1e-8)


def test_segment_distance_against_brute_force() -> None:
    rng = np.random.default_rng(5)
    p1, q1, p2, q2 = (rng.normal(size=(80, 3)) for _ in range(4))
    q1[:10] = p1[:10]  # points
    q2[5:15] = p2[5:15]
    q2[40:60] = p2[40:60] + 2.0 * (q1[40:60] - p1[40:60])  # parallel segments
    t = np.linspace(0, 1, 201)
    a = p1[:, None, :] + t[None, :, None] * (q1 - p1)[:, None, :]
    b = p2[:, None, :] + t[None, :, None] * (q2 - p2)[:, None, :]
    brute = np.array([np.linalg.norm(a[i, :, None] - b[i, None], axis=-1).min() for i in range(len(p1))])
    closed = segment_segment_distance(p1, q1, p2, q2)
    assert (closed <= brute + 1e-12).all()
    np.testing.assert_allclose(closed, brute, atol=4e-2)


def test_checked_pairs_follow_the_rules() -> None:
    batch = BatchClearance(ROBOTS["iiwa14"], TOOL, Environment(()))
    names = {frozenset(p) for p in batch.pairs.names}
    assert frozenset(("link_1", "link_3")) in names and frozenset(("link_4", "tool")) in names
    for adjacent in (("link_1", "link_2"), ("link_6", "link_7"), ("link_7", "tool")):
        assert frozenset(adjacent) not in names
    for wrist in (("link_5", "link_7"), ("link_5", "tool"), ("link_6", "tool")):
        assert frozenset(wrist) not in names
    # link_0 and link_2 touch at q = 0 (Drake's base capsule reaches the shoulder): not checked.
    assert frozenset(("link_0", "link_2")) not in names
    assert (batch.evaluate(np.zeros((1, 7))).distance_m > 0).all()


def test_large_batches_run_on_every_thread_whatever_was_set_before() -> None:
    """A stage that left numba on one thread (the DP's small calls do) does not hold the clearance of a
    large batch to it; ``threads=1`` does, and the values are the same either way."""
    import numba

    arm = ROBOTS["iiwa14"]
    batch = BatchClearance(arm, TOOL, random_cell(4))
    q = np.random.default_rng(8).uniform(-1.0, 1.0, (PARALLEL_FROM, 7)) * np.asarray(arm.q_max_rad)
    numba.set_num_threads(1)
    every = batch.evaluate(q)
    assert numba.get_num_threads() == numba.config.NUMBA_NUM_THREADS
    one = batch.evaluate(q, threads=1)
    assert numba.get_num_threads() == 1
    np.testing.assert_array_equal(every.distance_m, one.distance_m)
    np.testing.assert_array_equal(every.pair, one.pair)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)

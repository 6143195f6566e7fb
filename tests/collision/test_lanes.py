"""The lane (structure-of-arrays) values against the scalar primitives, points and parallel segments included."""

from __future__ import annotations

import numpy as np

from pipeline.collision import lanes, primitives


def _block(starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """One body per row of ``starts``/``ends`` ``(M, 3)``, in lane 0, as :func:`lanes.block_frames` lays it out."""
    out = np.zeros((starts.shape[0], lanes.ROWS, 1))
    d = ends - starts
    length2 = (d * d).sum(axis=1)
    out[:, lanes.A : lanes.A + 3, 0] = starts
    out[:, lanes.B : lanes.B + 3, 0] = ends
    out[:, lanes.D : lanes.D + 3, 0] = d
    out[:, lanes.MID : lanes.MID + 3, 0] = 0.5 * (starts + ends)
    out[:, lanes.LEN2, 0] = length2
    with np.errstate(divide="ignore"):
        out[:, lanes.INV_LEN2, 0] = 1.0 / length2
    return out


def test_lane_capsules_and_spheres_equal_the_scalar_primitives_to_rounding() -> None:
    rng = np.random.default_rng(17)
    p1, q1, p2, q2 = (rng.normal(size=(300, 3)) for _ in range(4))
    q1[:30] = p1[:30]  # points
    q2[20:50] = p2[20:50]
    q2[60:100] = p2[60:100] + 1.5 * (q1[60:100] - p1[60:100])  # parallel
    q2[100:120] = p2[100:120] = p1[100:120] + 0.3 * (q1[100:120] - p1[100:120])  # a point on the first
    block = _block(np.concatenate([p1, p2]), np.concatenate([q1, q2]))
    n = p1.shape[0]
    for k in range(n):
        a, b = p1[k], q1[k]
        scalar = primitives.segment_segment(*a, *(b - a), *p2[k], *(q2[k] - p2[k])) - 0.1 - 0.05
        lane = lanes.capsules(block, k, n + k, 0, 0.1, 0.05)
        assert abs(lane - scalar) <= 1e-14 * (1.0 + abs(scalar)), k
        centre = p2[k]
        scalar = primitives.point_segment(*centre, *a, *(b - a)) - 0.2
        assert abs(lanes.sphere(block, k, 0, centre[0], centre[1], centre[2], 0.2) - scalar) <= 1e-14 * (
            1.0 + abs(scalar)
        ), k


def test_lane_fields_equal_the_scalar_signed_distances() -> None:
    rng = np.random.default_rng(19)
    points = rng.uniform(-0.5, 0.5, (2000, 3))
    points[:100, 2] = 0.25  # on a face plane
    for x, y, z in points:
        assert lanes.box_field(x, y, z, 0.2, 0.1, 0.25) == primitives.box_sdf(x, y, z, 0.2, 0.1, 0.25)
        assert lanes.cylinder_field(x, y, z, 0.15, 0.25) == primitives.cylinder_sdf(x, y, z, 0.15, 0.25)


def test_lane_trig_is_within_an_ulp_of_the_library() -> None:
    x = np.concatenate([np.random.default_rng(23).uniform(-7.0, 7.0, 5000), np.pi / 4 * np.arange(-16, 17)])
    q = np.ascontiguousarray(x.reshape(-1, 1))
    sines, cosines = np.empty(x.size), np.empty(x.size)
    lanes.trig(q, 0, x.size, sines, cosines)
    np.testing.assert_allclose(sines, np.sin(x), rtol=0, atol=2.3e-16)
    np.testing.assert_allclose(cosines, np.cos(x), rtol=0, atol=2.3e-16)

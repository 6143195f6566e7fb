"""The arm drawn by its collision solids: capsules on the link frames, URDF pipes left out of the 3-D view."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pipeline.geometry import quaternions_xyzw
from pipeline.record.rerun_arm import _z_to, hidden_urdf_geometry
from pipeline.record.run_record import RunRecord
from pipeline.robots.collision import ARM_COLLISION

from .conftest import build_record
from .rrd_content import column, view_queries

pytestmark = pytest.mark.filterwarnings("error")  # rerun reports bad data as warnings


@pytest.mark.parametrize("direction", [(0, 0, 1), (0, 0, -1), (1, 0, 0), (0, 1, 0), (0.3, -0.5, 0.81), (0, 0.01, -1)])
def test_the_rotation_takes_z_onto_the_capsule_axis(direction: tuple[float, float, float]) -> None:
    d = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    rotation = _z_to(d)
    np.testing.assert_allclose(rotation @ [0.0, 0.0, 1.0], d, atol=1e-12)
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)


def test_each_moving_link_is_its_collision_capsule_on_its_frame(saved: tuple[RunRecord, Path]) -> None:
    _, path = saved
    capsules = [c for c in ARM_COLLISION["iiwa14"].capsules if c.link > 0]
    assert [c.link for c in capsules] == [1, 2, 3, 4, 5, 6, 7]
    for capsule in capsules:
        entity = f"/robot/shape/link_{capsule.link}"
        assert column(path, entity, "CoordinateFrame:frame") == [(None, [f"link_{capsule.link}"])]
        ((_, (length,)),) = column(path, entity, "Capsules3D:lengths")
        ((_, (radius,)),) = column(path, entity, "Capsules3D:radii")
        ((_, (start,)),) = column(path, entity, "Capsules3D:translations")
        ((_, (quaternion,)),) = column(path, entity, "Capsules3D:quaternions")
        a, b = np.asarray(capsule.a_m), np.asarray(capsule.b_m)
        assert length == pytest.approx(np.linalg.norm(b - a), abs=1e-7)
        assert radius == pytest.approx(capsule.radius_m, rel=1e-7)
        np.testing.assert_allclose(start, a, atol=1e-7)
        if length > 0:  # the far end of rerun's capsule (its +z) is the segment's other end
            expected = quaternions_xyzw(_z_to((b - a) / np.linalg.norm(b - a)))
            np.testing.assert_allclose(np.abs(np.dot(quaternion, expected)), 1.0, atol=1e-6)
    base = ARM_COLLISION["iiwa14"].base_cylinder
    ((_, (base_radius,)),) = column(path, "/robot/shape/link_0", "Cylinders3D:radii")
    assert base_radius == pytest.approx(base.radius_m, rel=1e-7)


def test_the_3d_view_leaves_out_the_urdf_pipes_but_keeps_the_tool(saved: tuple[RunRecord, Path]) -> None:
    record, path = saved
    (query,) = [q for q in view_queries(path) if "+ /robot/**" in q]
    assert "- /robot/iiwa14/collision_geometries/**" in query
    assert {f"- /robot/iiwa14/visual_geometries/link_{i}/**" for i in range(1, 8)} <= set(query)
    assert not any("tool" in line for line in query)
    assert hidden_urdf_geometry(build_record()) == query[1:10]
    assert record.robot_name == "iiwa14"

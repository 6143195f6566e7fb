"""A tool given as a collision mesh: read and checked like environment meshes, bounded by a capsule, exact in coal."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from pipeline.cli.app import app
from pipeline.collision.batch import BatchClearance
from pipeline.collision.bodies import bounding_capsule
from pipeline.collision.exact import ExactClearance
from pipeline.collision.primitives import segment_segment_distance
from pipeline.exceptions import InputError
from pipeline.robots import ROBOTS
from pipeline.robots.model import Tool, ToolMesh, tcp_from_offset_tilt
from pipeline.tasks.environment import MAX_MESH_BYTES
from pipeline.tasks.task import load_task
from tests.collision.test_batch import MARGIN_M, random_cell

# A drill body: a hexagonal prism 0.06 m wide, 0.02 to 0.22 m along the flange z axis (flange frame, m).
_ANGLES = np.arange(6) * np.pi / 3
PRISM = np.array([[0.03 * np.cos(t), 0.03 * np.sin(t), z] for z in (0.02, 0.22) for t in _ANGLES])
PRISM_FACES = [(0, i, i + 1) for i in range(1, 5)] + [(6, 6 + i + 1, 6 + i) for i in range(1, 5)]
PRISM_FACES += [f for i in range(6) for f in ((i, (i + 1) % 6, 6 + i), ((i + 1) % 6, 6 + (i + 1) % 6, 6 + i))]
PRISM_OBJ = "".join(f"v {x} {y} {z}\n" for x, y, z in PRISM) + "".join(
    f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in PRISM_FACES
)

TASK = """\
name: t
robot: iiwa14
tool:
  name: drill
  tcp: {position_m: [0.0, 0.0, 0.22], quaternion_wxyz: [1, 0, 0, 0]}
  collision: {file: FILE}
redundancy: {parameterisation: swivel, step_deg: 30}
objective: {maximise: lambda_sat}
limits: {max_parameter_step_deg: 30, max_joint_step_deg: 40}
poses:
  - {name: p1, position_m: [0.5, 0.0, 0.5], quaternion_wxyz: [0, 1, 0, 0], kind: mill}
environment:
  - {name: ball, sphere: {radius_m: 0.05}, position_m: [0.0, -0.6, 1.0]}
"""


def _task_file(tmp_path: Path, name: str, content: bytes | None) -> Path:
    if content is not None:
        (tmp_path / name).write_bytes(content)
    path = tmp_path / "t.yaml"
    path.write_text(TASK.replace("FILE", name))
    return path


def test_the_tool_mesh_is_read_relative_to_the_task_file(tmp_path: Path) -> None:
    task = load_task(_task_file(tmp_path, "drill.obj", PRISM_OBJ.encode()))
    mesh = task.tool.collision_mesh
    assert mesh is not None and len(mesh.triangles) == len(PRISM_FACES)
    vertices = np.asarray(mesh.vertices_m)  # the loader may reorder them, in float32
    np.testing.assert_allclose(vertices.min(axis=0), PRISM.min(axis=0), atol=1e-6)
    np.testing.assert_allclose(vertices.max(axis=0), PRISM.max(axis=0), atol=1e-6)
    assert mesh.file.endswith("drill.obj")


@pytest.mark.parametrize(
    ("name", "content", "message"),
    [
        ("missing.stl", None, "does not exist"),
        ("empty.obj", b"", "is empty"),
        ("garbage.stl", b"this is not a mesh at all\n" * 10, "is not a readable STL/OBJ mesh"),
        ("huge.obj", b"#" * (MAX_MESH_BYTES + 1), f"more than the {MAX_MESH_BYTES} allowed"),
    ],
)
def test_bad_tool_meshes_name_file_and_field(tmp_path: Path, name: str, content: bytes | None, message: str) -> None:
    with pytest.raises(InputError, match=re.escape(message)) as caught:
        load_task(_task_file(tmp_path, name, content))
    assert caught.value.field == "tool.collision.file" and caught.value.line == 6
    assert name in str(caught.value)


def test_a_mesh_and_a_radius_are_refused(tmp_path: Path) -> None:
    path = _task_file(tmp_path, "drill.obj", PRISM_OBJ.encode())
    path.write_text(path.read_text().replace("  collision: {", "  collision_radius_m: 0.02\n  collision: {"))
    message = "give collision (a mesh) or collision_radius_m (a capsule), not both"
    with pytest.raises(InputError, match=re.escape(message)):
        load_task(path)


def test_cli_exits_2_on_a_missing_tool_mesh(tmp_path: Path) -> None:
    path = _task_file(tmp_path, "nowhere.stl", None)
    done = CliRunner().invoke(app, ["run", str(path), "--out", str(tmp_path / "o")])
    assert done.exit_code == 2, done.output
    assert "nowhere.stl" in done.output and "tool.collision.file" in done.output


def test_bounding_capsule_holds_the_vertices() -> None:
    a, b, radius, excess = bounding_capsule(PRISM)
    n = len(PRISM)
    inside = segment_segment_distance(PRISM, PRISM, np.broadcast_to(a, (n, 3)), np.broadcast_to(b, (n, 3)))
    assert (inside <= radius + 1e-12).all()
    assert radius < 0.04 and excess >= radius, "the prism's capsule is about as wide as the prism"


@pytest.mark.parametrize("seed", [0, 1])
def test_batched_model_with_a_tool_mesh_never_reports_more_clearance_than_coal(seed: int) -> None:
    arm = ROBOTS["iiwa14"]
    mesh = ToolMesh(tuple(map(tuple, PRISM)), tuple(PRISM_FACES), "drill.obj")  # type: ignore[arg-type]
    tool = Tool(name="drill", tcp=tcp_from_offset_tilt(0.0, 0.0, 0.22), collision_mesh=mesh)
    batch = BatchClearance(arm, tool, random_cell(seed))
    exact = ExactClearance(batch, tool)
    q = np.random.default_rng(200 + seed).uniform(-1.0, 1.0, (300, 7)) * np.asarray(arm.q_max_rad)
    bound = batch.pair_distances(q)
    truth = np.array([exact.pair_distances(row) for row in q])
    tool_pairs = np.array(["tool" in names for names in batch.pairs.names])
    assert tool_pairs.any()
    separated = truth >= 0
    assert (bound[separated] <= truth[separated] + MARGIN_M).all()
    assert (bound[~separated] < 0).all()
    c = batch.evaluate(q)
    d, _ = exact.clearance(q)
    free = d >= 0
    assert (c.distance_m[free] <= d[free] + MARGIN_M).all()
    assert (d[free] - c.distance_m[free] <= batch.slack_m + MARGIN_M).all()
    assert (c.distance_m[~free] < 0).all()

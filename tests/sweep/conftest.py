"""A small base task and study files for the sweep tests (coarse grids, three holes)."""

from __future__ import annotations

from pathlib import Path

import pytest

# Three holes of tasks/holes.yaml's row with the seed 001 Fig. 6 wrench, on a coarse
# grid: 6 tool rotations × 12 swivel angles × 8 branches per hole.
SMALL_TASK = """\
name: small
robot: iiwa14
mass_set: drake
tool:
  name: drill
  mass_kg: 5.0
  com_m: [0.0, 0.02, 0.08]
  tcp: {offset_m: 0.05, tilt_deg: 30.0, length_m: 0.20}
redundancy:
  parameterisation: swivel
  step_deg: 30
  tool_rotation: {min_deg: -180, max_deg: 120, step_deg: 60}
objective:
  maximise: lambda_sat
limits:
  max_parameter_step_deg: 30
  max_tool_rotation_step_deg: 60
  max_joint_step_deg: 40
  allow_branch_change: false
mode: varying
fixed_deg: 0
poses:
  - generate:
      holes: {first_m: [0.580, -0.10, 0.740], pitch_m: [0.0, 0.1, 0.0], count: 3}
    name: hole
    euler_deg: {convention: XYZ, angles: [0.0, 0.0, -46.7132]}
    kind: drill
    wrench: {force_n: [0.0, 0.0, 200.0], moment_nm: [0.0, 0.0, 0.0], frame: tcp}
"""

# Six variants: two designs × three base positions, the last one out of reach.
SMALL_STUDY = """\
name: small-study
task: small.yaml
vary:
  tool:
    offset_m: [0.0, 0.1]
  base:
    x_m: [-0.05, 0.05, 2.0]
"""


def write_files(folder: Path, study: str = SMALL_STUDY, task: str = SMALL_TASK) -> Path:
    """Write ``small.yaml`` and ``study.yaml`` into ``folder``; returns the study's path."""
    (folder / "small.yaml").write_text(task, encoding="utf-8")
    path = folder / "study.yaml"
    path.write_text(study, encoding="utf-8")
    return path


@pytest.fixture
def study_file(tmp_path: Path) -> Path:
    """The small study and its base task in a temporary folder."""
    return write_files(tmp_path)

"""Task-file texts shared by the task tests (line numbers of MINIMAL are used by them)."""

MINIMAL = """\
name: t
robot: iiwa14
redundancy:
  parameterisation: swivel
  step_deg: 10
objective:
  maximise: lambda_sat
limits:
  max_parameter_step_deg: 10
  max_joint_step_deg: 20
poses:
  - name: p1
    position_m: [0.5, 0.0, 0.5]
    quaternion_wxyz: [0, 1, 0, 0]
    kind: mill
"""
SECOND_POSE = """\
  - name: p2
    position_m: [0.5, 0.1, 0.5]
    quaternion_wxyz: [0, 1, 0, 0]
    kind: mill
"""


def edit(old: str, new: str, text: str = MINIMAL) -> str:
    """``text`` with the first ``old`` replaced by ``new`` (``old`` must occur)."""
    assert old in text
    return text.replace(old, new, 1)

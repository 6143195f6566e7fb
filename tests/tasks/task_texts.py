"""Task-file texts shared by the tests (line numbers of MINIMAL are used by the task tests).

``MINIMAL`` is written out in block style; the others are compact (flow-style) files
made of :func:`compact_header` and a ``poses:`` section.
"""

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


def compact_header(name: str = "t", step_deg: int = 30, parameter_step_deg: int = 60, joint_step_deg: int = 120) -> str:
    """The head of a compact task file: the iiwa14 sampled every ``step_deg`` of swivel angle, the worst
    λ_sat maximised, the path limits (deg); a ``poses:`` section follows."""
    return f"""\
name: {name}
robot: iiwa14
redundancy: {{parameterisation: swivel, step_deg: {step_deg}}}
objective: {{maximise: lambda_sat}}
limits: {{max_parameter_step_deg: {parameter_step_deg}, max_joint_step_deg: {joint_step_deg}}}
"""


# Two mill poses 0.7 m apart across the front of the arm, tool pointing down: the cell tests' task.
TWO_POSES = (
    compact_header()
    + """\
poses:
  - {name: p1, position_m: [0.55, -0.35, 0.45], quaternion_wxyz: [0, 1, 0, 0], kind: mill}
  - {name: p2, position_m: [0.55, 0.35, 0.45], quaternion_wxyz: [0, 1, 0, 0], kind: mill}
"""
)
# A ball of 0.1 m radius behind and above the arm, clear of every plan of TWO_POSES.
BALL_CELL = """\
environment:
  - {name: ball, sphere: {radius_m: 0.1}, position_m: [0.0, -0.7, 1.0]}
"""
# Three drill holes 0.05 m apart pressed with 40 N along the tool axis.
PRESS_POSES = """\
poses:
  - generate: {holes: {first_m: [0.5, 0.0, 0.4], pitch_m: [0, 0.05, 0], count: 3}}
    name: press
    approach: [0, 0, -1]
    kind: drill
    wrench: {force_n: [0, 0, 40], frame: tcp}
"""
PRESS = compact_header("press", 10, 20, 30) + PRESS_POSES

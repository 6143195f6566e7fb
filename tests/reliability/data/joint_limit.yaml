# Edge case: joint limits: A1 = +170 deg and A4 = -120 deg exactly.
# Written by tests/reliability/test_edge_poses.py (edge_task_text) from the forward
# kinematics of these configurations (rad), TCP = flange:
#   [2.9670597283903604, 0.7, 0.0, -2.0943951023931953, 0.5, 1.0, 0.2]
name: joint-limit
robot: iiwa14
redundancy:
  parameterisation: e1
  step_deg: 30
objective:
  maximise: lambda_sat
limits:
  max_parameter_step_deg: 180
  max_joint_step_deg: 180
  allow_branch_change: true
mode: varying
fixed_deg: 0.0
poses:
  - name: q0
    position_m: [-0.34597330462691833, 0.009389016432456241, 0.20942566445834818]
    quaternion_wxyz: [0.15036295790508838, 0.8657110749118065, -0.3608479652895594, 0.31260847974976924]
    kind: contact
    wrench: {force_n: [0.0, 0.0, -30.0], moment_nm: [0.0, 0.0, 0.0], frame: base}

# Edge case: joint limit: A1 = +170 deg exactly.
# Written by tests/reliability/test_edge_poses.py (edge_task_text) from the forward
# kinematics of these configurations (rad), TCP = flange:
#   [2.9670597283903604, 0.7, 0.0, -1.2, 0.5, 1.0, 0.2]
name: joint-limit-a1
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
mode: fixed
fixed_deg: 0.0
poses:
  - name: q0
    position_m: [-0.6818768407762346, 0.06861787277096185, 0.4418595240924609]
    quaternion_wxyz: [0.2242428025706881, 0.9250011395512959, -0.28480246957587013, -0.11391053791257788]
    kind: contact
    wrench: {force_n: [0.0, 0.0, -30.0], moment_nm: [0.0, 0.0, 0.0], frame: base}

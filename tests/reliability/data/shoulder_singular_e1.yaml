# Edge case: shoulder singularity: wrist point on the base z axis, E1 grid.
# Written by tests/reliability/test_edge_poses.py (edge_task_text) from the forward
# kinematics of these configurations (rad), TCP = flange:
#   [0.0, 0.5, 0.0, 1.0275255416341733, 0.3, 0.8, 0.2]
name: shoulder-singular-e1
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
    position_m: [0.030420357023283717, 0.0267111457492821, 1.193526204504213]
    quaternion_wxyz: [0.9629638839484068, -0.0781999115482385, 0.1428115376203159, 0.21491904700925876]
    kind: contact
    wrench: {force_n: [0.0, 0.0, -30.0], moment_nm: [0.0, 0.0, 0.0], frame: base}

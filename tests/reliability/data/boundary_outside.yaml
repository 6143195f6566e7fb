# Edge case: workspace boundary: wrist point 1e-9 m beyond the reach.
# Written by tests/reliability/test_edge_poses.py (edge_task_text) from the forward
# kinematics of these configurations (rad), TCP = flange:
#   [0.3, 0.5, 0.0, 0.0, 0.2, 0.5, 0.0]
name: boundary-outside
robot: iiwa14
redundancy:
  parameterisation: swivel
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
    position_m: [0.472304196687834, 0.15866302245707284, 1.1482730831038335]
    quaternion_wxyz: [0.8484743094070014, -0.07128653328249877, 0.4716738705799366, 0.22920151888898233]
    kind: contact
    wrench: {force_n: [0.0, 0.0, -30.0], moment_nm: [0.0, 0.0, 0.0], frame: base}

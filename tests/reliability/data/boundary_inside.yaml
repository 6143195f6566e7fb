# Edge case: workspace boundary: wrist point 1e-9 m inside the reach.
# Written by tests/reliability/test_edge_poses.py (edge_task_text) from the forward
# kinematics of these configurations (rad), TCP = flange:
#   [0.3, 0.5, 0.0, 9.880234794677738e-05, 0.2, 0.5, 0.0]
name: boundary-inside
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
    position_m: [0.47226458067233723, 0.15865076778741455, 1.1483023986714043]
    quaternion_wxyz: [0.8484976096145905, -0.07128496338779992, 0.4716304803531691, 0.22920504024773314]
    kind: contact
    wrench: {force_n: [0.0, 0.0, -30.0], moment_nm: [0.0, 0.0, 0.0], frame: base}

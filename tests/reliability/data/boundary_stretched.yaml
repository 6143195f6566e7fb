# Edge case: workspace boundary: arm fully stretched (A4 = 0).
# Written by tests/reliability/test_edge_poses.py (edge_task_text) from the forward
# kinematics of these configurations (rad), TCP = flange:
#   [0.3, 0.5, 0.0, 0.0, 0.2, 0.5, 0.0]
name: boundary-stretched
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
    position_m: [0.47230419622982134, 0.1586630223153929, 1.148273082226251]
    quaternion_wxyz: [0.8484743094070014, -0.07128653328249877, 0.4716738705799366, 0.22920151888898233]
    kind: contact
    wrench: {force_n: [0.0, 0.0, -30.0], moment_nm: [0.0, 0.0, 0.0], frame: base}

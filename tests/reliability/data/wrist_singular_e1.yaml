# Edge case: wrist singularity (A6 = 0) at E1 = 0, then A6 = 0.15 rad.
# Written by tests/reliability/test_edge_poses.py (edge_task_text) from the forward
# kinematics of these configurations (rad), TCP = flange:
#   [0.2, 0.5, 0.0, -1.1, 0.4, 0.0, 0.3]
#   [0.2, 0.5, 0.0, -1.1, 0.4, 0.15, 0.3]
name: wrist-singular-e1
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
    position_m: [0.7126401636267268, 0.14445931287367994, 0.7132257272634787]
    quaternion_wxyz: [0.6273475376213237, 0.17747673708388936, 0.6950552272623379, 0.3030434059500674]
    kind: contact
    wrench: {force_n: [0.0, 0.0, -30.0], moment_nm: [0.0, 0.0, 0.0], frame: base}
  - name: q1
    position_m: [0.7093010744290418, 0.1512640169748466, 0.6959315889848522]
    quaternion_wxyz: [0.571899842790605, 0.169176544976228, 0.744719135400886, 0.2995050513993786]
    kind: contact
    wrench: {force_n: [0.0, 0.0, -30.0], moment_nm: [0.0, 0.0, 0.0], frame: base}

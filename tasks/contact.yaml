# A force-controlled contact path like seed 002 (Kanso, Schneider & Müller) §V, on a
# KUKA LBR iiwa 14 R820: the tool presses down with a constant 40 N while it moves
# from A to B, and the worst condition number of the TCP Jacobian along the path is
# minimised so that the force estimated from the joint torques stays accurate.
#
# Where the numbers come from:
# - 40 N pressing force along -z of the workpiece frame (seed 002 §V), here the base
#   frame's -z: the force the tool applies to the workpiece.
# - path: seed 002 gives no coordinates for A and B. A 0.2 m straight pass along base y
#   at x = 0.55 m, z = 0.30 m above the table, sampled every 10 mm (21 poses), is an
#   assumption, as is the probe: 0.5 kg, TCP 0.10 m along the flange axis.
# - orientation: tool pointing straight down, a half turn about base x,
#   quaternion (w, x, y, z) = (0, 1, 0, 0).
# - redundancy: KUKA's E1 (the joint-3 angle), as seed 002 §IV interpolates it, every
#   2 deg; joint 3's own limit (+-170 deg) masks the grid ends.
# - mode constant-e1: a KUKA continuous-path motion keeps E1 constant (seed 002 §IV),
#   and the paper picks the one E1 whose worst condition number along the path is
#   lowest. mode varying would let E1 change by up to max_parameter_step_deg per pose.
name: contact
robot: iiwa14
tool:
  name: probe
  mass_kg: 0.5
  com_m: [0.0, 0.0, 0.04]
  tcp:
    position_m: [0.0, 0.0, 0.10]
    quaternion_wxyz: [1.0, 0.0, 0.0, 0.0]
redundancy:
  parameterisation: e1
  step_deg: 2
objective:
  minimise: condition_number
limits:
  max_parameter_step_deg: 5
  max_joint_step_deg: 10
  allow_branch_change: false
mode: constant-e1
fixed_deg: 0
poses:
  - generate:
      line: {start_m: [0.55, -0.10, 0.30], end_m: [0.55, 0.10, 0.30], spacing_m: 0.01}
    name: press
    quaternion_wxyz: [0.0, 1.0, 0.0, 0.0]
    kind: contact
    wrench: {force_n: [0.0, 0.0, -40.0], frame: base}

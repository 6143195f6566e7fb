# A stiffness-critical milling pass along base x, in the spirit of seed 000 (Busson,
# Olabi & Béarée, IFAC 2017) Fig. 8, on a KUKA LBR iiwa 14 R820.
#
# Where the numbers come from:
# - path: x from -0.25 to 0.25 m at y = 0.5 m, z = 0.975 m (seed 000 Fig. 8), sampled
#   every 25 mm (21 poses).
# - orientation: seed 000 writes x = [x, .5, .975, 0, pi/2, -pi/2] without naming the
#   angle convention. Read as KUKA's A, B, C (intrinsic Z-Y'-X'', the controller's own
#   convention) it puts the spindle axis (TCP z) along base +y, into a wall in front of
#   the robot, and the wrist point stays 0.72-0.76 m from the shoulder (TCP at the
#   flange), inside the arm's 0.82 m reach. Read as roll-pitch-yaw (extrinsic x-y-z)
#   the wrist point is 0.88-0.91 m from the shoulder, out of reach along the whole
#   pass; read as intrinsic X-Y'-Z'' it is 0.88 m away at x = -0.25 m. Hence
#   ZYX [0, 90, -90] deg.
# - objective: maximise the translational stiffness along base y (seed 000 Figs. 6, 8:
#   "stiffness along pure y translational direction"), with the joint stiffness of
#   seed 000 Table 2 (in the iiwa14 model).
# - tool: seed 000 gives none. A 2.5 kg spindle with its TCP 0.12 m along the flange
#   axis is an assumption.
# - wrench: seed 000 gives no cutting forces. Light face milling of aluminium with a
#   cobot: 30 N along the feed (+x), 50 N axial into the wall (+y), 0.5 N m of spindle
#   torque about the spindle axis, all applied by the tool to the workpiece, base frame.
# - grid: beta every 2 deg over a full turn (seed 000 samples [0, 2 pi]); mode varying,
#   beta may change along the pass as in Fig. 8, by at most 10 deg per 25 mm.
name: milling
robot: iiwa14
tool:
  name: spindle
  mass_kg: 2.5
  com_m: [0.0, 0.0, 0.06]
  tcp:
    position_m: [0.0, 0.0, 0.12]
    quaternion_wxyz: [1.0, 0.0, 0.0, 0.0]
redundancy:
  parameterisation: swivel
  step_deg: 2
objective:
  maximise: stiffness
  stiffness_direction: [0.0, 1.0, 0.0]
limits:
  max_parameter_step_deg: 10
  max_joint_step_deg: 10
  allow_branch_change: false
mode: varying
poses:
  - generate:
      line: {start_m: [-0.25, 0.5, 0.975], end_m: [0.25, 0.5, 0.975], spacing_m: 0.025}
    name: pass
    euler_deg: {convention: ZYX, angles: [0.0, 90.0, -90.0]}
    kind: mill
    wrench: {force_n: [30.0, 50.0, 0.0], moment_nm: [0.0, 0.5, 0.0], frame: base}

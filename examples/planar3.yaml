# The planar 3-DOF example of seed 001 (Busson & Béarée, IEEE RA-L 2018) §III-C,
# Figs. 3-4: the TCP held at M = (0.5 m, 0.5 m) while applying f = [5.5, 27.5] N, the
# redundancy being the TCP's pointing angle theta over [-pi, pi].
#
# Where the numbers come from:
# - arm (lengths, masses, centres of mass, torque limits): seed 001 Fig. 3, in the
#   planar3 robot model; gravity along -y of the plane.
# - M and f: seed 001 Fig. 4 ("output force", i.e. applied by the robot, in the origin
#   frame), here in the plane z = 0 of the base frame.
# - theta: the plane's normal is the TCP z axis and the TCP x axis points along the
#   last link, so theta is the rotation about TCP z from the identity orientation:
#   kind drill, with the tool rotation grid sampling theta every degree.
#
# Run: plan sample examples/planar3.yaml. It is kept out of tasks/ because plan run
# plans and records 7-DOF arms only (the planar arm has no URDF, controller
# conventions or 7-joint rows to record); plan robots lists what it supports.
name: planar3
robot: planar3
redundancy:
  tool_rotation: {min_deg: -180, max_deg: 179, step_deg: 1}
objective:
  maximise: lambda_sat
limits:
  max_parameter_step_deg: 360
  max_tool_rotation_step_deg: 360
  max_joint_step_deg: 360
poses:
  - name: M
    position_m: [0.5, 0.5, 0.0]
    rotation_matrix: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    kind: drill
    wrench: {force_n: [5.5, 27.5, 0.0], frame: base}

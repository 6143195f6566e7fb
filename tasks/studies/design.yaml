# End-effector design study of seed 001 (Busson & Béarée, IEEE RA-L 2018) §IV, Fig. 7:
# the row of 13 holes of tasks/holes.yaml (y from -0.30 to 0.30 m) drilled with six
# end-effector designs: the drill axis offset l from the flange axis (along flange y)
# and tilted θ (about flange x), the tip 0.20 m along the drill axis (the base task's
# length_m), the 5 kg tool of the base task.
#
# - The paper draws six designs without tabulating them. This study takes
#   l ∈ {0, 0.05, 0.10} m × θ ∈ {30°, 40°}: six designs whose standard scenario is
#   feasible at every hole. With θ = 0 the standard configuration (β = 0, tool
#   rotation 0, flange axis straight up) is outside the joint limits at every hole, and
#   with l = 0.10 m, θ = 20° at holes 3 to 6, so those designs would have no dashed
#   curve to compare.
# - Fig. 7's "standard" scenario (dashed) holds β = 0 with the end-effector's
#   orientation fully constrained (tool rotation 0, one IK branch along the row); its
#   "redundant" scenario (thick) optimises every hole on its own over (tool rotation
#   a_tcp × β). The table reports both, and between them the plan of the whole row
#   under the base task's step limits.
# - The base task's grid is kept (β every 5°, a_tcp every 15°): a variant takes 3-4 s on
#   an idle core, so the study runs in well under a minute on two.
#
# Run: plan sweep tasks/studies/design.yaml
name: design
task: ../holes.yaml
vary:
  tool:
    offset_m: [0.0, 0.05, 0.10]
    tilt_deg: [30.0, 40.0]

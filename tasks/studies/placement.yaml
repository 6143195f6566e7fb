# Base placement study on the drilling task of seed 001 §IV (tasks/holes.yaml): where
# to put the robot's base so that the row of 13 holes is drilled with the most force
# capacity. The base task's poses are read in the cell frame; each variant puts the
# base at (x, y) on the floor of the cell (z = 0), turned by yaw about the vertical.
#
# - Base x, y: a 5 × 5 grid of ±0.2 m around the base task's own placement (the holes
#   run along y from -0.30 to 0.30 m at x = 0.58 m, z = 0.74 m). At x = -0.2 m,
#   y = ±0.2 m the farthest hole is out of reach: those variants fail with the hole
#   and the reach in their error and are grey in the heat maps. Closer than x = 0.2 m
#   (e.g. 0.3 m) some holes have no configuration inside the joint limits.
# - Yaw: with the base upright, turning it about its own vertical axis only turns
#   joint A1 (gravity and every other joint stay as they are), so yaw can change a
#   result only where A1 meets its ±170° limit. At 150° the holes lie around
#   A1 = ±180° on the usual branches; the planner moves to the other shoulder branch
#   and the worst λ_sat changes by less than 0.002.
# - Grid coarsened through the study (β every 10°, tool rotation every 30°, instead of
#   the base task's 5° and 15°): 50 variants of about 2 s each on an idle core.
#
# Run: plan sweep tasks/studies/placement.yaml
name: placement
task: ../holes.yaml
redundancy: {step_deg: 10, tool_rotation_step_deg: 30}
vary:
  base:
    x_m: {start: -0.2, stop: 0.2, count: 5}
    y_m: {start: -0.2, stop: 0.2, count: 5}
    yaw_deg: [0, 150]

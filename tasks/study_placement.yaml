# Base placement study on the drilling task of seed 001 §IV (tasks/holes.yaml): where
# to put the robot's base so that the row of 13 holes is drilled with the most force
# capacity. The base task's poses are read in the cell frame; each variant puts the
# base at (x, y) on the floor of the cell (z = 0) turned by yaw about the vertical.
#
# - Base x, y: a 5 × 5 grid of ±0.2 m around the base task's own placement (the holes
#   run along y from -0.30 to 0.30 m at x = 0.58 m, z = 0.74 m). Placements that move
#   the base away from the row (x < 0) bring the outer holes out of reach: those
#   variants fail with the pose and the reach in their error and show grey in the
#   heat map.
# - Yaw: with the base upright, turning it about its own vertical axis only turns
#   joint A1 (gravity and every other joint are unchanged), so yaw changes the result
#   only where A1 reaches its ±170° limit. 150° shows that: the holes lie near
#   A1 = 180° − 27° … 180° + 27° on many branches.
# - Grid coarsened through the study (β every 10°, tool rotation every 30° instead of
#   5° and 15°): 50 variants take about 40 s on two cores.
#
# Run: plan sweep tasks/study_placement.yaml
name: placement
task: holes.yaml
redundancy: {step_deg: 10, tool_rotation_step_deg: 30}
vary:
  base:
    x_m: {start: -0.2, stop: 0.2, count: 5}
    y_m: {start: -0.2, stop: 0.2, count: 5}
    yaw_deg: [0, 150]

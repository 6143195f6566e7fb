"""A tool shared by the kinematics tests."""

from __future__ import annotations

import math

from pipeline.robots import Tool
from pipeline.robots.model import tcp_from_offset_tilt

# A drilling end-effector of seed 001 Fig. 7: 2.5 kg, centre of mass off the flange
# axis, TCP offset 50 mm along flange y and tilted 25° about flange x, 180 mm long.
TILTED_DRILL = Tool(
    name="tilted-drill",
    mass_kg=2.5,
    com_m=(0.012, -0.03, 0.07),
    tcp=tcp_from_offset_tilt(0.05, math.radians(25.0), 0.18),
    inertia_kgm2=(0.01, 0.012, 0.004),
)

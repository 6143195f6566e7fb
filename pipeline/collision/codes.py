"""Plain constants of the compiled clearance model, importable without loading numba.

Obstacle kinds as the kernels number them, and the capsule–cylinder bound's tolerance;
:mod:`pipeline.collision.kernels` (which loads numba, about a second and 120 MiB) is
imported only when a clearance is first computed.
"""

from __future__ import annotations

HALFSPACE, SPHERE, BOX, CYLINDER, MESH = 0, 1, 2, 3, 4
TANGENT_TOL_M = 1e-9  # how far the capsule–cylinder bound may be below the exact distance (m)

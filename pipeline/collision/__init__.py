"""Collision checking of the arm, its tool and the cell: batched conservative bounds and exact coal distances.

Placed between :mod:`pipeline.kinematics` (it poses the link capsules by forward
kinematics) and :mod:`pipeline.indices`/:mod:`pipeline.sampling` (which use clearance as
an index). :mod:`pipeline.collision.batch` runs the compiled (numba) kernels of
:mod:`pipeline.collision.kernels`; :mod:`pipeline.collision.exact` uses Pinocchio's
``GeometryModel`` and coal.
"""

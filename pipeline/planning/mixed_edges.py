"""The passing window edges of mixed targets, aggregated for one step of the recursions.

A *mixed* target (:mod:`pipeline.planning.transitions`) has a window in which some
edges pass the joint-step limit and others do not; the layer keeps one bit per edge
(packed, one row of bytes per target). :func:`mixed_extreme` gives every mixed target
the largest previous value over its passing edges, or the least previous motion plus
the edge's motion (:mod:`pipeline.planning.steps`), deriving each source from the
window's offsets, in a compiled loop over targets and edges
(:mod:`pipeline.planning.mixed_kernels`), the targets shared out among numba's threads
(one per core); each target's result depends on that target alone, so the results do
not depend on the threads.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from pipeline.planning.window_edges import WindowEdges
from pipeline.types import FloatArray, IntArray


def mixed_extreme(
    previous_ext: FloatArray,
    targets: IntArray,
    packed: NDArray[np.uint8],
    edges: WindowEdges,
    *,
    minimise: bool,
) -> FloatArray:
    """Per mixed target (flat ``targets`` (M,)): the largest ``previous_ext[s]`` over its passing edges
    (−inf: none), or with ``minimise`` the least ``previous_ext[s]`` + the edge's motion (rad; inf: none).

    The passing edges are ``packed`` ``(M, ⌈E/8⌉)`` bits (:func:`numpy.packbits` along the edges).
    """
    out = np.empty(targets.size)
    from pipeline.planning import mixed_kernels  # loads numba on first use

    mixed_kernels.extreme(
        np.ascontiguousarray(previous_ext, dtype=float),
        np.ascontiguousarray(targets, dtype=np.int64),
        np.ascontiguousarray(packed, dtype=np.uint8),
        edges.tool_offsets,
        edges.parameter_offsets,
        edges.branch_offsets,
        edges.rule.branch_any,
        np.asarray(edges.problem.state_shape, dtype=np.int64),
        np.ascontiguousarray(edges.offset_motion, dtype=float),
        float(edges.problem.branch_change_cost_rad),
        minimise,
        out,
    )
    return out

"""The passing window edges of mixed targets, aggregated for one step of the recursions.

A *mixed* target (:mod:`pipeline.planning.transitions`) has a window in which some
edges pass the joint-step limit and others do not. Its window is made of rows (one tool
offset and source branch, the parameter offsets along the row), each coded as empty,
whole (every edge from a source taking part passes) or partial, with one bit per edge
of its partial rows (packed, one row of bytes per target). :func:`mixed_extreme` gives
every mixed target the largest previous value over its passing edges, or the least
previous motion plus the edge's motion (:mod:`pipeline.planning.steps`): a whole row
from the previous values' extremum over the parameter window (the same sources, as
sources not taking part hold the recursion's neutral value), a partial row edge by
edge, deriving each source from the window's offsets, in a compiled loop over targets
and edges (:mod:`pipeline.planning.mixed_kernels`), the targets shared out among
numba's threads (one per core); each target's result depends on that target alone,
so the results do not depend on the threads.

A whole row's motion is its parameter-window least motion (the recursion's
:func:`~pipeline.planning.windows.window_min_linear`) plus the tool offset's motion,
a partial row's edge the previous motion plus the edge's motion: sums of the same
terms, rounded in another order (within a few ulps).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from pipeline.planning.window_edges import WindowEdges
from pipeline.types import FloatArray, IntArray


def mixed_extreme(
    previous_ext: FloatArray,
    row_window: FloatArray,
    targets: IntArray,
    packed: NDArray[np.uint8],
    codes: NDArray[np.uint8],
    edges: WindowEdges,
    *,
    minimise: bool,
    bound: FloatArray | None = None,
) -> FloatArray:
    """Per mixed target (flat ``targets`` (M,)): the largest ``previous_ext[s]`` over its passing edges
    (−inf: none), or with ``minimise`` the least ``previous_ext[s]`` + the edge's motion (rad; inf: none).

    ``previous_ext`` must hold the neutral value (−inf, or inf with ``minimise``) at every
    source not taking part. ``row_window`` (A·B·K,) holds its maximum over the parameter
    window (with ``minimise``: its least ``x[b + d] + |d|·h`` of
    :func:`~pipeline.planning.windows.window_min_linear`), read for whole rows. ``codes``
    ``(M, T·S)`` code the rows (:data:`~pipeline.planning.screen_kernels.WHOLE_ROW` …),
    ``packed`` ``(M, ⌈E/8⌉)`` holds the passing bits of partial rows
    (:func:`numpy.packbits` along the edges).

    ``bound`` (M,) (default: none) says how far each target's result is needed: once the
    largest value reaches ``bound`` (≥), or the least motion does (≤), the partial rows
    still to read are skipped and the result is a value that reaches it (the caller caps
    the result there); a least motion bounded by inf is not needed at all (inf).
    """
    out = np.empty(targets.size)
    from pipeline.planning import mixed_kernels, screen_kernels  # loads numba on first use

    screen_kernels.use_threads(targets.size * edges.count)
    mixed_kernels.extreme(
        np.ascontiguousarray(previous_ext, dtype=float),
        np.ascontiguousarray(row_window, dtype=float).reshape(-1),
        np.ascontiguousarray(targets, dtype=np.int64),
        np.full(targets.size, -np.inf if minimise else np.inf) if bound is None else np.ascontiguousarray(bound, float),
        np.ascontiguousarray(packed, dtype=np.uint8),
        np.ascontiguousarray(codes, dtype=np.uint8),
        edges.tool_offsets,
        edges.parameter_offsets,
        edges.branch_offsets,
        edges.rule.branch_any,
        np.asarray(edges.problem.state_shape, dtype=np.int64),
        np.ascontiguousarray(edges.offset_motion, dtype=float),
        edges.tool_motion,
        float(edges.problem.branch_change_cost_rad),
        minimise,
        out,
    )
    return out

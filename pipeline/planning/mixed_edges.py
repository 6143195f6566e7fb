"""The window edges of mixed targets, compiled: checked one by one, then aggregated.

A *mixed* target (:mod:`pipeline.planning.transitions`) has a window in which some
edges pass the joint-step limit and others do not.

* :func:`mixed_passing` checks each of its ``E`` edges: the source lies on the grid,
  takes part (``ok``), and ``max_i |q_i(t) − q_i(s)| ≤ L`` in float64 — the exact
  test that the float32 screening of the other targets reproduces — leaving an edge
  as soon as one joint fails.
* :func:`mixed_extreme` aggregates the passing edges of every mixed target for one
  step of the recursions (:mod:`pipeline.planning.steps`): the largest previous value,
  or the least previous motion plus the edge's motion, reading the edges as the layer
  keeps them (flat sources with failing ones at the sentinel, or one bit per edge with
  the sources derived from the window tables) without building an ``(E, M)`` array.

Both run compiled loops over targets and edges (:mod:`pipeline.planning.mixed_kernels`),
the targets shared out among numba's threads (one per core); each target's result
depends on that target alone, so the results do not depend on the threads.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from pipeline.planning.window_edges import WindowEdges
from pipeline.types import BoolArray, FloatArray, IntArray


def mixed_extreme(
    previous_ext: FloatArray,
    targets: IntArray,
    kept: NDArray[np.integer[Any]] | None,
    packed: np.ndarray | None,
    edges: WindowEdges,
    *,
    minimise: bool,
) -> FloatArray:
    """Per mixed target (flat ``targets`` (M,)): the largest ``previous_ext[s]`` over its passing edges
    (−inf: none), or with ``minimise`` the least ``previous_ext[s]`` + the edge's motion (rad; inf: none).

    The passing edges are ``kept`` ``(E, M)`` flat sources (failing ones at the sentinel
    ``n_states``) or ``packed`` ``(⌈E/8⌉, M)`` bits (:func:`numpy.packbits` along the edges).
    """
    source_a, _, source_b, source_k = edges.lookup_tables()
    out = np.empty(targets.size)
    no_sources = np.zeros((0, 0), dtype=np.int64)
    no_bits = np.zeros((0, 0), dtype=np.uint8)
    from pipeline.planning import mixed_kernels  # loads numba on first use

    mixed_kernels.extreme(
        np.ascontiguousarray(previous_ext, dtype=float),
        np.ascontiguousarray(targets, dtype=np.int64),
        no_sources if kept is None else np.ascontiguousarray(kept, dtype=np.int64),
        no_bits if packed is None else np.ascontiguousarray(packed, dtype=np.uint8),
        source_a,
        source_b,
        source_k,
        edges.rule.branch_any,
        np.asarray(edges.problem.state_shape, dtype=np.int64),
        np.ascontiguousarray(edges.offset_motion, dtype=float),
        float(edges.problem.branch_change_cost_rad),
        minimise,
        out,
    )
    return out


def mixed_passing(
    exact: FloatArray, ok: BoolArray, layer_of: IntArray, targets: IntArray, edges: WindowEdges
) -> tuple[BoolArray, IntArray]:
    """Which window edges ``(E, M)`` of the mixed ``targets`` pass, exactly, and their flat sources ``(E, M)``.

    ``exact`` ``(m + 1, A, B, K, n)`` are the joint angles (rad) of poses ``pose − 1 …
    pose + m − 1`` and ``ok`` ``(m + 1, A, B, K)`` the states taking part; target
    ``targets[i]`` (flat) belongs to pose ``pose + layer_of[i]``, its sources to the pose
    before.
    """
    q = np.ascontiguousarray(exact, dtype=float).reshape(-1, exact.shape[-1])
    flags = np.ascontiguousarray(ok, dtype=np.bool_).reshape(-1)
    count = edges.count
    passing = np.zeros((count, targets.size), dtype=np.bool_)
    sources = np.zeros((count, targets.size), dtype=np.int64)
    per_branch = edges.rule.branch_any
    from pipeline.planning import mixed_kernels  # loads numba on first use

    mixed_kernels.check(
        q,
        flags,
        np.ascontiguousarray(layer_of, dtype=np.int64),
        np.ascontiguousarray(targets, dtype=np.int64),
        *edges.lookup_tables(),
        per_branch,
        np.asarray(edges.problem.state_shape, dtype=np.int64),
        float(edges.rule.joint_limit_rad),
        passing,
        sources,
    )
    return passing, sources

"""The compiled step of :mod:`pipeline.planning.relaxed_bounds` for one redundancy parameter (numba).

Shapes: ``B`` parameter values (periodic), ``K`` branches; one transition keeps the
branch and moves the parameter by at most ``r`` grid steps. Scores are in the planner's
score units (the value, negated for a minimised index; −inf where not valid).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True, parallel=True)
def line_run(  # pragma: no cover - compiled
    previous: np.ndarray,
    score: np.ndarray,
    radius: int,
    backwards: bool,
    out: np.ndarray,
) -> None:
    """The relaxed bottleneck values ``out`` ``(m, B, K)`` of ``m`` consecutive poses, from ``previous`` ``(B, K)``.

    ``out[i] = min(score[i], max_{|d| ≤ r} last[(b + d) mod B, k])`` with ``last`` the row
    before in the pass's order: ``out[i − 1]`` (``previous`` for ``i = 0``) forwards,
    ``out[i + 1]`` (``previous`` for ``i = m − 1``) backwards. Branches run in parallel;
    maxima and minima select elements, so the result is exact.
    """
    layers, parameters, branches = score.shape
    width = 2 * radius + 1
    for k in numba.prange(branches):
        row = np.empty(parameters + 2 * radius)
        prefix = np.empty(parameters + 2 * radius)
        for step in range(layers):
            i = layers - 1 - step if backwards else step
            last = previous[:, k] if step == 0 else out[i + 1, :, k] if backwards else out[i - 1, :, k]
            b = parameters - radius
            for e in range(parameters + 2 * radius):
                if b >= parameters:
                    b -= parameters
                row[e] = last[b]
                b += 1
            # van Herk–Gil-Werman: block prefix maxima, then block suffix maxima in place.
            for e in range(row.size):
                prefix[e] = row[e] if e % width == 0 else max(row[e], prefix[e - 1])
            for e in range(row.size - 2, -1, -1):
                if (e + 1) % width:
                    row[e] = max(row[e], row[e + 1])
            for b in range(parameters):
                out[i, b, k] = min(score[i, b, k], max(row[b], prefix[b + width - 1]))

"""The compiled joint-step screening of a few targets (numba), for :mod:`pipeline.planning.target_screen`.

Each target comes with its own window: the joint angles of the sources taking part in
it, by index into a table of gathered angles, laid out ``(I, D, S)`` (tool offset,
parameter offset, source branch: the order of the
:class:`~pipeline.planning.window_edges.WindowEdges`). The arithmetic is that of
:mod:`pipeline.planning.screen_kernels` — the float64 parameter-window extrema of each
row, their extrema over the tool window rounded to float32 for the verdict, the same
float32 subtractions and comparisons, and for mixed targets the same float64 row codes
and edge checks — so every verdict, code and bit is the whole-grid screening's (maxima
and minima select elements, whatever their order). Targets are shared out among
numba's threads; each result depends on its own target alone.
"""

from __future__ import annotations

import numba
import numpy as np

from pipeline.planning.screen_kernels import EMPTY_ROW, PARTIAL_ROW, WHOLE_ROW, branch_verdict

_TARGETS_PER_CHUNK = 64


@numba.njit(cache=True, nogil=True, inline="always")
def _row_extrema(  # pragma: no cover - compiled
    source_q: np.ndarray, index: np.ndarray, m: int, high: np.ndarray, low: np.ndarray
) -> None:
    """Per row ``(i, s)`` of target ``m``: the extrema ``high``/``low`` ``(I, S, n)`` over its sources taking part."""
    rows, offsets, sources = index.shape[1], index.shape[2], index.shape[3]
    joints = source_q.shape[1]
    for i in range(rows):
        for s in range(sources):
            for j in range(joints):
                high[i, s, j] = -np.inf
                low[i, s, j] = np.inf
            for d in range(offsets):
                u = index[m, i, d, s]
                if u < 0:
                    continue
                for j in range(joints):
                    high[i, s, j] = max(high[i, s, j], source_q[u, j])
                    low[i, s, j] = min(low[i, s, j], source_q[u, j])


@numba.njit(cache=True, nogil=True, inline="always")
def _verdict(  # pragma: no cover - compiled
    high: np.ndarray,
    low: np.ndarray,
    value: np.ndarray,
    per_branch: bool,
    sure_pass: np.float32,
    sure_fail: np.float32,
    lanes_pass: bool,
    all_ok: np.ndarray,
    window_high: np.ndarray,
    window_low: np.ndarray,
) -> bool:
    """Whether the target of angles ``value`` (n,) is mixed, from its rows' extrema; ``all_ok`` (S,) per source
    branch with ``per_branch``; ``window_high``/``window_low`` (n,): scratch for one branch's window extrema."""
    rows, sources, joints = high.shape
    any_mixed = False
    for s in range(sources):
        for j in range(joints):
            window_high[j], window_low[j] = -np.inf, np.inf
            for i in range(rows):
                window_high[j] = max(window_high[j], high[i, s, j])
                window_low[j] = min(window_low[j], low[i, s, j])
        every, nothing = branch_verdict(window_high, window_low, value, sure_pass, sure_fail, lanes_pass)
        if per_branch:
            all_ok[s] = every
            any_mixed = any_mixed or (not every and not nothing)
        else:
            any_mixed = not every
    return any_mixed


@numba.njit(cache=True, nogil=True, inline="always")
def _bits(  # pragma: no cover - compiled
    source_q: np.ndarray,
    index: np.ndarray,
    m: int,
    value: np.ndarray,
    high: np.ndarray,
    low: np.ndarray,
    limit: float,
    packed: np.ndarray,
    codes: np.ndarray,
    failing: np.ndarray,
    counts: np.ndarray,
) -> None:
    """The row ``codes`` (I·S,) and passing bits ``packed`` of mixed target ``m``, as
    :func:`~pipeline.planning.screen_kernels.mixed_bits` gives them."""
    rows, offsets, sources = index.shape[1], index.shape[2], index.shape[3]
    joints = source_q.shape[1]
    row_edges = offsets * sources
    for i in range(rows):
        code = codes[i * sources : (i + 1) * sources]
        partial = False
        for s in range(sources):
            code[s], counts[s] = WHOLE_ROW, 0
            for j in range(joints):
                h, lo = high[i, s, j], low[i, s, j]
                if value[j] - h > limit or lo - value[j] > limit or h == -np.inf:
                    code[s] = EMPTY_ROW  # every edge of the row fails this joint (or the row has no source)
                    break
                if not (h - value[j] <= limit and value[j] - lo <= limit):
                    failing[s, counts[s]] = j
                    counts[s] += 1
                    code[s] = PARTIAL_ROW
            partial = partial or code[s] == PARTIAL_ROW
        if not partial:
            continue  # whole and empty rows: their bits stay clear
        for d in range(offsets):
            for s in range(sources):
                u = index[m, i, d, s]
                if code[s] != PARTIAL_ROW or u < 0:
                    continue
                fits = True
                for c in range(counts[s]):
                    j = failing[s, c]
                    if not abs(value[j] - source_q[u, j]) <= limit:
                        fits = False
                        break
                if fits:
                    e = i * row_edges + d * sources + s
                    packed[e >> 3] |= np.uint8(1 << (7 - (e & 7)))


@numba.njit(cache=True, nogil=True, parallel=True)
def screen(  # pragma: no cover - compiled
    source_q: np.ndarray,
    index: np.ndarray,
    target_q: np.ndarray,
    per_branch: bool,
    sure_pass: np.float32,
    sure_fail: np.float32,
    lanes_pass: bool,
    limit: float,
    mixed: np.ndarray,
    all_ok: np.ndarray,
    codes: np.ndarray,
    packed: np.ndarray,
) -> None:
    """The screening of targets of angles ``target_q`` ``(T, n)`` over the windows ``index`` ``(T, I, D, S)``
    (rows of ``source_q`` ``(U, n)``; −1: no source taking part, or off the grid): ``mixed`` (T,), with
    ``per_branch`` ``all_ok`` ``(T, S)``, and for mixed targets ``codes`` ``(T, I·S)`` and the passing bits
    ``packed`` ``(T, ⌈E/8⌉)`` (zeroed by the caller), as :mod:`pipeline.planning.screen_kernels` gives them."""
    targets, rows, _, sources = index.shape
    joints = source_q.shape[1]
    chunks = -(-targets // _TARGETS_PER_CHUNK)
    for chunk in numba.prange(chunks):
        high = np.empty((rows, sources, joints))
        low = np.empty((rows, sources, joints))
        window_high, window_low = np.empty(joints), np.empty(joints)
        failing = np.zeros((sources, joints), dtype=np.int64)
        counts = np.zeros(sources, dtype=np.int64)
        for m in range(chunk * _TARGETS_PER_CHUNK, min(targets, (chunk + 1) * _TARGETS_PER_CHUNK)):
            _row_extrema(source_q, index, m, high, low)
            value = target_q[m]
            mixed[m] = _verdict(
                high, low, value, per_branch, sure_pass, sure_fail, lanes_pass, all_ok[m], window_high, window_low
            )
            if mixed[m]:
                _bits(source_q, index, m, value, high, low, limit, packed[m], codes[m], failing, counts)

"""The compiled joint-step screening of :mod:`pipeline.planning.transitions` (numba), in a module
of its own so that loading numba waits until a DP first checks a joint-step limit.

Arrays are flat views documented by :mod:`pipeline.planning.transitions`; angles in rad.
Absent sources (not taking part) enter the extrema as −inf (maxima) and +inf (minima),
so a window without any source has maximum −inf. Loops run in parallel (numba's
threads, one per core) over independent rows or targets; every result depends on its
own row or target alone, so results do not depend on the threads.
"""

from __future__ import annotations

import numba
import numpy as np

# Mixed targets, rows of parameter extrema and target columns (layer, b) per parallel task (each task
# allocates its scratch once).
_TARGETS_PER_CHUNK = 256
_ROWS_PER_CHUNK = 16
_COLUMNS_PER_CHUNK = 64
# Smallest call (states, or mixed targets × window edges) shared among the cores: waking numba's
# threads costs more than a smaller call saves (a 1,000-pose 1-D DP: 15.4 s on two threads, 2.9 s
# on one, load 3-4).
PARALLEL_WORK = 1 << 17
# Row codes of mixed targets (:func:`mixed_bits`).
EMPTY_ROW, WHOLE_ROW, PARTIAL_ROW = 0, 1, 2


def use_threads(work: int) -> None:
    """Run the next compiled loops of this thread on one thread for less than :data:`PARALLEL_WORK`
    items of ``work``, on every core otherwise (the results do not depend on it)."""
    numba.set_num_threads(1 if work < PARALLEL_WORK else numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]


@numba.njit(cache=True, nogil=True, inline="always")
def _slide(
    high: np.ndarray,
    low: np.ndarray,
    width: int,
    size: int,
    prefix_high: np.ndarray,
    prefix_low: np.ndarray,
    out_high: np.ndarray,
    out_low: np.ndarray,
) -> None:
    """Extrema over every ``width`` consecutive rows of the extended ``high``/``low`` ``(size + width − 1, lanes)``
    into ``out_*`` ``(size, lanes)`` (van Herk–Gil-Werman: block prefix extrema into the scratch ``prefix_*``
    of the same shape as ``high``, block suffix extrema in place)."""
    rows, lanes = high.shape
    for i in range(rows):
        if i % width:
            for c in range(lanes):
                prefix_high[i, c] = max(high[i, c], prefix_high[i - 1, c])
                prefix_low[i, c] = min(low[i, c], prefix_low[i - 1, c])
        else:
            for c in range(lanes):
                prefix_high[i, c] = high[i, c]
                prefix_low[i, c] = low[i, c]
    for i in range(rows - 2, -1, -1):
        if (i + 1) % width:
            for c in range(lanes):
                high[i, c] = max(high[i, c], high[i + 1, c])
                low[i, c] = min(low[i, c], low[i + 1, c])
    for i in range(size):
        for c in range(lanes):
            out_high[i, c] = max(high[i, c], prefix_high[i + width - 1, c])
            out_low[i, c] = min(low[i, c], prefix_low[i + width - 1, c])


@numba.njit(cache=True, nogil=True, parallel=True)
def parameter_extrema(  # pragma: no cover - compiled
    q: np.ndarray, ok: np.ndarray, joints: int, radius: int, out_high: np.ndarray, out_low: np.ndarray
) -> None:
    """Per row of ``q`` ``(R, B, K·n)`` (``ok`` ``(R, B, K)``): extrema ``out_*`` ``(R, B, K·n)`` over the
    periodic parameter window ``|Δb| ≤ radius`` (the whole circle when ``2·radius + 1 ≥ B``) of the
    sources taking part."""
    rows, parameters, lanes = q.shape
    whole = 2 * radius + 1 >= parameters
    width = parameters if whole else 2 * radius + 1
    extended = parameters if whole else parameters + 2 * radius
    chunks = -(-rows // _ROWS_PER_CHUNK)
    for chunk in numba.prange(chunks):
        high = np.empty((extended, lanes))
        low = np.empty((extended, lanes))
        prefix_high = np.empty((extended, lanes))
        prefix_low = np.empty((extended, lanes))
        for r in range(chunk * _ROWS_PER_CHUNK, min(rows, (chunk + 1) * _ROWS_PER_CHUNK)):
            b = 0 if whole else parameters - radius  # the source of extended row i (no division per row)
            for i in range(extended):
                if b >= parameters:
                    b -= parameters
                for k in range(lanes // joints):
                    present = ok[r, b, k]
                    for j in range(k * joints, (k + 1) * joints):
                        high[i, j] = q[r, b, j] if present else -np.inf
                        low[i, j] = q[r, b, j] if present else np.inf
                b += 1
            if whole:
                for c in range(lanes):
                    largest, least = -np.inf, np.inf
                    for i in range(parameters):
                        largest = max(largest, high[i, c])
                        least = min(least, low[i, c])
                    for i in range(parameters):
                        out_high[r, i, c] = largest
                        out_low[r, i, c] = least
            else:
                _slide(high, low, width, parameters, prefix_high, prefix_low, out_high[r], out_low[r])


@numba.njit(cache=True, nogil=True, inline="always")
def branch_verdict(  # pragma: no cover - compiled
    high: np.ndarray,
    low: np.ndarray,
    value: np.ndarray,
    sure_pass: np.float32,
    sure_fail: np.float32,
    lanes_pass: bool,
) -> tuple[bool, bool]:
    """(every edge passes, none does) for one source branch, by the float32 screening (module docstring),
    from the window's extrema ``high``/``low`` ``(n,)`` and the target's angles ``value`` ``(n,)`` (float64);
    a window with no source (``high[0]`` −inf: NaN in float32) is neither."""
    if high[0] == -np.inf:
        return False, False
    every, nothing = lanes_pass, False
    for j in range(value.size):
        target = np.float32(value[j])
        up = np.float32(high[j]) - target
        down = target - np.float32(low[j])
        if not max(up, down) <= sure_pass:
            every = False
        if min(up, down) < sure_fail:
            nothing = True
    return every, nothing


@numba.njit(cache=True, nogil=True, inline="always")
def _verdicts(  # pragma: no cover - compiled
    high: np.ndarray,
    low: np.ndarray,
    target_q: np.ndarray,
    layer: int,
    a: int,
    b: int,
    k: int,
    per_branch: bool,
    sure_pass: np.float32,
    sure_fail: np.float32,
    lanes_pass: bool,
    mixed: np.ndarray,
    all_ok: np.ndarray,
) -> None:
    """The verdict of target ``(layer, a, b, k)`` from its window extrema ``high``/``low`` ``(K·n,)``."""
    branches, joints = target_q.shape[3], target_q.shape[4]
    any_mixed = False
    for source in range(branches if per_branch else 1):
        column = (source if per_branch else k) * joints
        window = slice(column, column + joints)
        every, nothing = branch_verdict(
            high[window], low[window], target_q[layer, a, b, k], sure_pass, sure_fail, lanes_pass
        )
        if per_branch:
            all_ok[layer, a, b, k, source] = every
            any_mixed = any_mixed or (not every and not nothing)
        else:
            any_mixed = not every
    mixed[layer, a, b, k] = any_mixed


@numba.njit(cache=True, nogil=True, parallel=True)
def classify_targets(  # pragma: no cover - compiled
    target_q: np.ndarray,
    target_ok: np.ndarray,
    row_high: np.ndarray,
    row_low: np.ndarray,
    tool_radius: int,
    per_branch: bool,
    sure_pass: np.float32,
    sure_fail: np.float32,
    lanes_pass: bool,
    mixed: np.ndarray,
    all_ok: np.ndarray,
) -> None:
    """The float32 screening's verdict per target ``target_q`` ``(m, A, B, K, n)``: ``mixed``
    ``(m, A, B, K)``, and with ``per_branch`` ``all_ok`` ``(m, A, B, K, K')``.

    The window extrema are the parameter-window extrema ``row_*`` ``(m, A, B, K, n)``
    over the tool window ``|Δa| ≤ tool_radius`` (at most ``A − 1``), one column ``b`` at a
    time (``row_*`` themselves when ``tool_radius`` is 0). ``lanes_pass``: the zero padding
    lanes of the float32 layout pass (``0 ≤ sure_pass``).
    """
    layers, rotations, parameters, branches, joints = target_q.shape
    lanes = branches * joints
    width = 2 * tool_radius + 1
    extended = rotations + 2 * tool_radius if tool_radius > 0 else 0  # no scratch without a tool window
    tasks = layers * parameters
    chunks = -(-tasks // _COLUMNS_PER_CHUNK)
    for chunk in numba.prange(chunks):
        extended_high = np.empty((extended, lanes))
        extended_low = np.empty((extended, lanes))
        prefix_high = np.empty((extended, lanes))
        prefix_low = np.empty((extended, lanes))
        high = np.empty((rotations if tool_radius > 0 else 0, lanes))
        low = np.empty((rotations if tool_radius > 0 else 0, lanes))
        layer, b = divmod(chunk * _COLUMNS_PER_CHUNK, parameters)
        for _ in range(chunk * _COLUMNS_PER_CHUNK, min(tasks, (chunk + 1) * _COLUMNS_PER_CHUNK)):
            targets = False  # a column without targets needs no window
            for a in range(rotations):
                for k in range(branches):
                    targets = targets or target_ok[layer, a, b, k]
            if targets and tool_radius > 0:
                for a in range(tool_radius):
                    for c in range(lanes):
                        extended_high[a, c] = -np.inf
                        extended_low[a, c] = np.inf
                        extended_high[extended - 1 - a, c] = -np.inf
                        extended_low[extended - 1 - a, c] = np.inf
                for a in range(rotations):
                    extended_high[a + tool_radius] = row_high[layer, a, b].reshape(lanes)
                    extended_low[a + tool_radius] = row_low[layer, a, b].reshape(lanes)
                _slide(extended_high, extended_low, width, rotations, prefix_high, prefix_low, high, low)
            for a in range(rotations if targets else 0):
                window_high = high[a] if tool_radius > 0 else row_high[layer, a, b].reshape(lanes)
                window_low = low[a] if tool_radius > 0 else row_low[layer, a, b].reshape(lanes)
                for k in range(branches):
                    if target_ok[layer, a, b, k]:
                        _verdicts(
                            window_high,
                            window_low,
                            target_q,
                            layer,
                            a,
                            b,
                            k,
                            per_branch,
                            sure_pass,
                            sure_fail,
                            lanes_pass,
                            mixed,
                            all_ok,
                        )
            b += 1
            if b == parameters:
                layer, b = layer + 1, 0


@numba.njit(cache=True, nogil=True, inline="always")
def _target_bits(  # pragma: no cover - compiled
    q: np.ndarray,
    ok: np.ndarray,
    row_high: np.ndarray,
    row_low: np.ndarray,
    layer: int,
    target: int,
    tool_offsets: np.ndarray,
    parameter_offsets: np.ndarray,
    branch_offsets: np.ndarray,
    per_branch: bool,
    limit: float,
    packed: np.ndarray,
    codes: np.ndarray,
    failing: np.ndarray,
    counts: np.ndarray,
) -> None:
    """The row codes and bits of one mixed target (see :func:`mixed_bits`), with the scratch arrays given."""
    _, rotations, parameters, branches, joints = q.shape
    row_edges = parameter_offsets.size * branch_offsets.size
    sources = branch_offsets.size
    a = target // (parameters * branches)
    b = (target // branches) % parameters
    k = target % branches
    for i in range(tool_offsets.size):
        source_a = a + tool_offsets[i]
        code = codes[i * sources : (i + 1) * sources]
        code[:] = EMPTY_ROW  # off the grid: no edge of the row passes
        if source_a < 0 or source_a >= rotations:
            continue
        partial = False
        for s in range(sources):
            source_k = branch_offsets[s] if per_branch else k
            code[s], counts[s] = WHOLE_ROW, 0
            for j in range(joints):
                value = q[layer + 1, a, b, k, j]
                high, low = row_high[layer, source_a, b, source_k, j], row_low[layer, source_a, b, source_k, j]
                if value - high > limit or low - value > limit or high == -np.inf:
                    code[s] = EMPTY_ROW  # every edge of the row fails this joint (or the row has no source)
                    break
                if not (high - value <= limit and value - low <= limit):
                    failing[s, counts[s]] = j
                    counts[s] += 1
                    code[s] = PARTIAL_ROW
            partial = partial or code[s] == PARTIAL_ROW
        if not partial:
            continue  # whole rows: their bits stay clear
        source_b = (b + parameter_offsets[0]) % parameters
        for d in range(parameter_offsets.size):  # the offsets ascend by one: no division per edge
            for s in range(sources):
                if code[s] != PARTIAL_ROW:
                    continue
                source_k = branch_offsets[s] if per_branch else k
                if not ok[layer, source_a, source_b, source_k]:
                    continue
                fits = True
                for c in range(counts[s]):
                    j = failing[s, c]
                    if not abs(q[layer + 1, a, b, k, j] - q[layer, source_a, source_b, source_k, j]) <= limit:
                        fits = False
                        break
                if fits:
                    e = i * row_edges + d * sources + s
                    packed[e >> 3] |= np.uint8(1 << (7 - (e & 7)))
            source_b += 1
            if source_b == parameters:
                source_b = 0


@numba.njit(cache=True, nogil=True, parallel=True)
def mixed_bits(  # pragma: no cover - compiled
    q: np.ndarray,
    ok: np.ndarray,
    row_high: np.ndarray,
    row_low: np.ndarray,
    layer_of: np.ndarray,
    targets: np.ndarray,
    tool_offsets: np.ndarray,
    parameter_offsets: np.ndarray,
    branch_offsets: np.ndarray,
    per_branch: bool,
    limit: float,
    packed: np.ndarray,
    codes: np.ndarray,
) -> None:
    """The row ``codes`` ``(M, T·S)`` and passing bits ``packed`` ``(M, ⌈E/8⌉)`` of the window edges of
    mixed ``targets``.

    ``q`` ``(m + 1, A, B, K, n)``, ``ok`` ``(m + 1, A, B, K)``, the parameter-window extrema
    ``row_*`` ``(m, A, B, K, n)`` of the sources. One tool offset and source branch (a row,
    ``i·S + s``) at a time: in float64 its extrema prove that every edge passes (code
    :data:`WHOLE_ROW`: at every source taking part), or none does (:data:`EMPTY_ROW`, also
    off the grid), or name the joints that can fail (:data:`PARTIAL_ROW`), the only ones
    then checked edge by edge; only partial rows get bits.
    """
    sources, joints = branch_offsets.size, q.shape[4]
    chunks = -(-targets.size // _TARGETS_PER_CHUNK)
    for chunk in numba.prange(chunks):
        failing = np.zeros((sources, joints), dtype=np.int64)
        counts = np.zeros(sources, dtype=np.int64)
        for m in range(chunk * _TARGETS_PER_CHUNK, min(targets.size, (chunk + 1) * _TARGETS_PER_CHUNK)):
            _target_bits(
                q,
                ok,
                row_high,
                row_low,
                layer_of[m],
                targets[m],
                tool_offsets,
                parameter_offsets,
                branch_offsets,
                per_branch,
                limit,
                packed[m],
                codes[m],
                failing,
                counts,
            )

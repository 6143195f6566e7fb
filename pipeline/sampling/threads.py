"""Chunks of states evaluated on every core, their results taken in order.

The sampler's kernels (numba, ``nogil``) and numpy's array loops release the GIL, so
chunks evaluated in threads run on separate cores. Each chunk's values depend on its
states only, never on which thread or in what order it ran, so the grid is the same
bit for bit as one evaluated chunk after chunk (tested).
"""

from __future__ import annotations

import os
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from typing import TypeVar

T = TypeVar("T")
R = TypeVar("R")

# Most threads used: beyond a few the GIL-held Python between the kernels limits the gain.
MAX_THREADS = 4


def worker_count() -> int:
    """Threads to evaluate chunks in: the cores this process may run on, 1 to :data:`MAX_THREADS`."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - platforms without affinity
        cores = os.cpu_count() or 1
    return max(1, min(MAX_THREADS, cores))


def chunks_in_threads(evaluate: Callable[[T], R], items: Iterable[T], workers: int | None = None) -> Iterator[R]:
    """``evaluate(item)`` for each of ``items``, yielded in the order of ``items``.

    With ``workers`` (default :func:`worker_count`) above 1, up to twice that many chunks are
    evaluated ahead in threads, so memory holds a bounded number of results. An exception
    raised by ``evaluate`` is raised here, at its item.
    """
    workers = worker_count() if workers is None else workers
    if workers <= 1:
        yield from map(evaluate, items)
        return
    with ThreadPoolExecutor(max_workers=workers) as pool:
        pending: deque[Future[R]] = deque()
        try:
            for item in items:
                pending.append(pool.submit(evaluate, item))
                if len(pending) >= 2 * workers:
                    yield pending.popleft().result()
            while pending:
                yield pending.popleft().result()
        finally:
            for future in pending:
                future.cancel()

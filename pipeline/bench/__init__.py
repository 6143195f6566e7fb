"""Benchmarks behind ``plan bench``.

Each module in this package registers its benchmarks with :func:`benchmark`. A
benchmark is a function ``(quick: bool) -> BenchResult`` that times the project's
batched code and a baseline doing the same work in the same process, so the ratio
is meaningful on any machine. ``quick`` shrinks the problem for smoke tests.
"""

from __future__ import annotations

import importlib
import pkgutil
import time
import tracemalloc
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

from threadpoolctl import threadpool_limits

from pipeline.exceptions import UnknownNameError


@dataclass(frozen=True)
class BenchResult:
    """One benchmark's figures: throughput of ours and of the baseline, peak memory.

    ``per_second`` counts the benchmark's own unit (``unit``, e.g. IK solutions);
    ``peak_mib`` is the peak of memory traced by :mod:`tracemalloc` while our
    version ran (numpy reports its buffers to it). ``extra`` holds further figures
    (``seconds`` for planning benchmarks, problem sizes).
    """

    name: str
    unit: str
    per_second: float
    baseline_per_second: float
    peak_mib: float
    description: str
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def ratio(self) -> float:
        """How many times faster ours is than the baseline."""
        return self.per_second / self.baseline_per_second if self.baseline_per_second > 0 else float("inf")

    def as_json(self) -> dict[str, Any]:
        """The entry of this benchmark in ``plan bench --json``."""
        return {
            "unit": self.unit,
            "per_second": self.per_second,
            "baseline_per_second": self.baseline_per_second,
            "ratio": self.ratio,
            "peak_mib": self.peak_mib,
            "description": self.description,
            **self.extra,
        }


BenchFunction = Callable[[bool], BenchResult]
_REGISTRY: dict[str, BenchFunction] = {}


def benchmark(name: str) -> Callable[[BenchFunction], BenchFunction]:
    """Register ``function`` as the benchmark called ``name``."""

    def register(function: BenchFunction) -> BenchFunction:
        _REGISTRY[name] = function
        return function

    return register


def registry() -> dict[str, BenchFunction]:
    """All benchmarks by name, importing every module of this package once."""
    for module in pkgutil.iter_modules(__path__):
        importlib.import_module(f"{__name__}.{module.name}")
    return dict(sorted(_REGISTRY.items()))


def run_benchmarks(names: list[str] | None, quick: bool) -> list[BenchResult]:
    """Run the named benchmarks (all when ``names`` is empty or ``None``)."""
    available = registry()
    chosen = names or list(available)
    for name in chosen:
        if name not in available:
            raise UnknownNameError("benchmark", name, list(available))
    return [available[name](quick) for name in chosen]


@dataclass
class Measurement:
    """Wall time (s) and traced peak memory (MiB) of a measured block."""

    seconds: float = 0.0
    peak_mib: float = 0.0


@contextmanager
def measure(trace_memory: bool = True) -> Iterator[Measurement]:
    """Time a block and, when asked, record its traced peak memory."""
    out = Measurement()
    if trace_memory:
        tracemalloc.start()
    start = time.perf_counter()
    try:
        yield out
    finally:
        out.seconds = time.perf_counter() - start
        if trace_memory:
            out.peak_mib = tracemalloc.get_traced_memory()[1] / 2**20
            tracemalloc.stop()


@contextmanager
def single_blas_thread() -> Iterator[bool]:
    """Run the block with BLAS held to one thread; yields whether a BLAS was found.

    The batched pipeline multiplies many small matrices: BLAS threads bring no speed
    there, and on a shared 2-core machine their spin-waiting halves the throughput.
    """
    with threadpool_limits(limits=1, user_api="blas") as limits:
        yield bool(limits.get_original_num_threads().get("blas"))

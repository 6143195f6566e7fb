"""Chunks evaluated in threads: results in order, errors raised at their chunk, the grid unchanged."""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np
import pytest

import pipeline.sampling.sampler as sampler
import pipeline.sampling.threads as threads
from pipeline.sampling.threads import chunks_in_threads, worker_count
from pipeline.tasks.task import load_task

TASKS = Path(__file__).resolve().parents[2] / "tasks"


@pytest.mark.parametrize("workers", [1, 2, 3])
def test_results_come_in_the_order_of_the_items(workers: int) -> None:
    def slow_first(item: int) -> int:
        time.sleep(0.02 if item % 3 == 0 else 0.0)  # early items finish last
        return item * item

    assert list(chunks_in_threads(slow_first, range(20), workers)) == [i * i for i in range(20)]


def test_an_error_is_raised_at_its_item_and_stops_the_rest() -> None:
    done: list[int] = []

    def failing(item: int) -> int:
        if item == 5:
            raise ValueError("chunk 5 failed")
        done.append(item)
        return item

    seen = []
    with pytest.raises(ValueError, match="chunk 5 failed"):
        for value in chunks_in_threads(failing, range(100), 2):
            seen.append(value)
    assert seen == [0, 1, 2, 3, 4]
    assert len(done) < 100  # the items beyond the window were never started


def test_worker_count_is_within_bounds() -> None:
    assert 1 <= worker_count() <= threads.MAX_THREADS


@pytest.mark.parametrize("name", ["contact", "milling", "holes"])  # E1, swivel, swivel with a cell (one thread)
def test_grids_sampled_in_threads_equal_those_sampled_in_one_bit_for_bit(
    name: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    task = load_task(TASKS / f"{name}.yaml")
    task = dataclasses.replace(task, poses=task.poses[:3])
    monkeypatch.setattr(sampler, "CHUNK_STATES", 97)  # many chunks, of uneven ends
    monkeypatch.setattr(threads, "worker_count", lambda: 1)
    one = sampler.sample_task(task, keep={"condition_number", "lambda_sat"})
    monkeypatch.setattr(threads, "worker_count", lambda: 3)
    calls: list[tuple[int, int]] = []
    three = sampler.sample_task(
        task, progress=lambda done, total: calls.append((done, total)), keep={"condition_number", "lambda_sat"}
    )
    assert [done for done, _ in calls] == sorted(done for done, _ in calls) and calls[-1][0] == calls[-1][1]
    for field in dataclasses.fields(one):
        if field.name == "q":
            continue
        ours, want = np.asarray(getattr(three, field.name)), np.asarray(getattr(one, field.name))
        assert ours.dtype == want.dtype and ours.tobytes() == want.tobytes(), field.name

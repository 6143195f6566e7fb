"""The IK benchmarks: a quick run of each reports its solutions and its same-process baseline."""

from __future__ import annotations

import pytest

from pipeline.bench import registry
from pipeline.bench.ik import IK_QUICK


@pytest.mark.parametrize("name", ["ik", "ik_e1"])
def test_the_quick_ik_benchmarks_report_their_baseline(name: str) -> None:
    result = registry()[name](True)
    poses, values, calls = IK_QUICK
    assert result.name == name and result.extra == {
        "poses": poses,
        "values": values,
        "branches": 8,
        "baseline_calls": calls,
    }
    assert result.per_second > 0 and result.baseline_per_second > 0

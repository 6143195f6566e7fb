"""``plan run`` killed with SIGKILL at random moments leaves a complete run or nothing.

20 kills here (half while the run writes its files); ``scripts/kill_runs.py`` does
more. See ``killing.py`` for what is checked after each kill.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from .conftest import complete_run_problems, run_plan
from .killing import REPLACE, cleanup_problems, kill_runs, tally

KILLS = 20
SEED = 20260613


def test_killed_runs_leave_a_complete_run_or_nothing(
    tmp_path: Path, small_task: Path, earlier_run: Callable[[Path], Path]
) -> None:
    outputs = tmp_path / "outputs"
    outputs.mkdir()
    earlier_run(outputs)
    start = time.perf_counter()
    first = run_plan(["run", str(small_task), "--out", str(outputs / REPLACE), "--quiet"])
    full_run_s = time.perf_counter() - start
    assert first.returncode == 0, first.stderr
    assert complete_run_problems(outputs / REPLACE) == []

    kills = kill_runs(small_task, outputs, KILLS, SEED, full_run_s)

    counts = tally(kills)
    assert [(k.name, k.moment, k.delay_s, k.problems) for k in kills if k.problems] == [], counts
    # The signal landed while files were being written at least once, not only before or after.
    assert any(k.moment == "writing" and not k.finished for k in kills), counts
    assert cleanup_problems(small_task, outputs) == []

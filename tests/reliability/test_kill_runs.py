"""``plan run`` killed with SIGKILL at every step of its write protocol leaves a complete
run or nothing, and the next run cleans up.

The kills land at exact steps (``kill_at.py``: just before the run's k-th file-system
change to its folder), not at times, so each test kills at the same points on any
machine. See ``killing.py`` for what is checked after each kill.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from .conftest import complete_run_problems
from .killing import Kill, cleanup_problems, count_steps, kill_at_steps


def _outputs(tmp_path: Path, name: str, earlier_run: Callable[[Path], Path]) -> Path:
    outputs = tmp_path / name
    outputs.mkdir()
    earlier_run(outputs)
    return outputs


def _states(kills: list[Kill]) -> list[str]:
    assert [(k.name, k.problems) for k in kills if k.problems] == []
    assert not any(k.finished for k in kills)  # every kill landed at its step
    return [k.state for k in kills]


def test_a_replacement_killed_at_its_first_and_last_step_keeps_the_old_run_or_completes_the_new(
    tmp_path: Path, small_task: Path, earlier_run: Callable[[Path], Path]
) -> None:
    # The default run's case of the one below (every step, under -m slow).
    outputs = _outputs(tmp_path, "outputs", earlier_run)
    template = tmp_path / "template"
    shutil.copytree(outputs / "earlier", template)
    probe = tmp_path / "probe"
    shutil.copytree(template, probe)
    steps = count_steps(small_task, probe, force=True)
    kills = kill_at_steps(small_task, outputs, [1, steps], template)
    assert _states(kills) == ["kept", "replaced"]
    assert cleanup_problems(small_task, outputs, tuple(k.name for k in kills)) == []


@pytest.mark.slow
def test_a_replacement_killed_at_every_step_keeps_the_old_run_or_completes_the_new(
    tmp_path: Path, small_task: Path, earlier_run: Callable[[Path], Path]
) -> None:
    outputs = [_outputs(tmp_path, f"outputs-{i}", earlier_run) for i in range(2)]
    template = tmp_path / "template"
    shutil.copytree(outputs[0] / "earlier", template)
    probe = tmp_path / "probe"
    shutil.copytree(template, probe)
    steps = count_steps(small_task, probe, force=True)
    assert steps >= 12  # lock, staging, three files written and renamed, set-aside, publish, clean-up
    assert complete_run_problems(probe) == []
    # Two folders in parallel, each killing one run after another.
    with ThreadPoolExecutor(max_workers=2) as pool:
        halves = [
            pool.submit(kill_at_steps, small_task, outputs[i], list(range(1 + i, steps + 1, 2)), template)
            for i in range(2)
        ]
        by_step = sorted((k for half in halves for k in half.result()), key=lambda k: int(k.moment.split()[1]))
    states = _states(by_step)
    # The old run stays byte for byte until it is set aside, which leaves it beside an
    # absent folder for exactly the one step before the new run is published.
    kept, replaced = states.count("kept"), states.count("replaced")
    assert states == ["kept"] * kept + ["set-aside"] + ["replaced"] * replaced, states
    assert kept >= 10 and replaced >= 1
    for i, folder in enumerate(outputs):
        assert cleanup_problems(small_task, folder, tuple(k.name for k in by_step[i::2])) == []


def test_a_new_run_killed_before_or_after_publishing_is_absent_or_complete(
    tmp_path: Path, small_task: Path, earlier_run: Callable[[Path], Path]
) -> None:
    outputs = _outputs(tmp_path, "outputs", earlier_run)
    steps = count_steps(small_task, tmp_path / "probe", force=False)
    # Just before the staging folder is renamed into place, and just after.
    kills = kill_at_steps(small_task, outputs, [steps - 1, steps], None)
    assert _states(kills) == ["absent", "complete"]
    assert cleanup_problems(small_task, outputs, ()) == []


@pytest.mark.slow
def test_a_new_run_killed_at_every_step_is_absent_until_published(
    tmp_path: Path, small_task: Path, earlier_run: Callable[[Path], Path]
) -> None:
    outputs = _outputs(tmp_path, "outputs", earlier_run)
    steps = count_steps(small_task, tmp_path / "probe", force=False)
    kills = kill_at_steps(small_task, outputs, list(range(1, steps + 1)), None)
    assert _states(kills) == ["absent"] * (steps - 1) + ["complete"]
    assert cleanup_problems(small_task, outputs, ()) == []

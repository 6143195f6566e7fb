"""Warnings for *_deg values that look like radians."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.tasks.task import load_task, parse_task
from pipeline.tasks.units import WARNING_CODE, looks_like_radians

TASKS = Path(__file__).resolve().parents[2] / "tasks"


@pytest.mark.parametrize(
    ("values", "expected"),
    [
        ([0.349], True),
        ([0.0, 0.0, -0.8153], True),  # zeros say nothing either way
        ([1.5708, 0.7854], True),
        ([0.0, 0.0, -46.7132], False),
        ([0.349, 20.0], False),  # one clear degree value
        ([2.5], False),  # round: a deliberate degree
        ([0.25], False),
        ([6.3], False),  # beyond 2π
        ([0.0, 0.0, 0.0], False),
        ([1.0], False),
    ],
)
def test_small_non_round_angles_look_like_radians(values: list[float], expected: bool) -> None:
    assert looks_like_radians(values) is expected


def test_radian_like_tilt_and_euler_angles_are_located_warnings() -> None:
    text = (TASKS / "holes.yaml").read_text().replace("tilt_deg: 20.0", "tilt_deg: 0.349")
    text = text.replace("angles: [0.0, 0.0, -46.7132]", "angles: [0.0, 0.0, -0.8153]")
    warnings = parse_task(text, "holes.yaml").warnings
    assert [w.code for w in warnings] == [WARNING_CODE, WARNING_CODE]
    tilt, euler = (w.message for w in warnings)
    assert tilt.startswith("holes.yaml:41, field 'tool.tcp.tilt_deg': every angle here is a small non-round number "
                           "(0.349 rad = 20.0°): tilt_deg takes degrees")  # fmt: skip
    assert euler.startswith("holes.yaml:59, pose 'hole-*', field 'poses[0].euler_deg': ")
    assert "-0.8153 rad = -46.7°" in euler
    assert warnings[1].pose is None  # hole-* names no single pose


@pytest.mark.parametrize("name", ["holes", "milling", "contact", "../examples/planar3"])
def test_the_examples_have_no_unit_warnings(name: str) -> None:
    assert load_task(TASKS / f"{name}.yaml").warnings == ()

"""A variant's row: the plan's worst clearance when its task models the cell, and rows journaled before it."""

from __future__ import annotations

import math

import numpy as np

from pipeline.planning.task_plan import plan_task
from pipeline.sweep.archive import VariantMessage
from pipeline.sweep.outcome import VariantResult, outcome_of
from pipeline.sweep.variants import Variant
from pipeline.tasks.task import parse_task

from ..tasks.task_texts import BALL_CELL, TWO_POSES


def test_the_row_carries_the_plans_worst_clearance() -> None:
    task = parse_task(TWO_POSES + BALL_CELL, "t.yaml")
    planned = plan_task(task, refine=False)
    assert planned.realised is not None
    row = outcome_of(Variant(0, "k", {}, task), planned, 1.0)
    assert row.plan_worst_clearance_m == float(np.min(planned.realised.clearance_m)) > 0
    again = VariantResult.from_json(row.to_json())
    assert again.plan_worst_clearance_m == row.plan_worst_clearance_m
    VariantMessage.model_validate(row.to_json())
    bare = parse_task(TWO_POSES, "t.yaml")
    plain = outcome_of(Variant(0, "k", {}, bare), plan_task(bare, refine=False), 1.0)
    assert math.isnan(plain.plan_worst_clearance_m)
    old = plain.to_json()
    del old["plan_worst_clearance_m"]  # a row journaled before the column existed
    assert math.isnan(VariantResult.from_json(old).plan_worst_clearance_m)
    VariantMessage.model_validate(old)

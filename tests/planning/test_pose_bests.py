"""Each pose's best taken on its own: on the grid and refined off it."""

from __future__ import annotations

import math

import numpy as np

from pipeline.planning.pose_bests import per_pose_continuous_best, per_pose_grid_best

from .test_refine import Bowl, Smooth, bowl_problem, grid_problem


def test_each_pose_reaches_its_own_continuous_optimum() -> None:
    evaluate = Bowl()
    # limits between poses do not apply to poses taken alone
    problem = bowl_problem(
        evaluate, max_parameter_step_rad=math.radians(1), max_tool_rotation_step_rad=0.0, max_joint_step_rad=1e-3
    )
    grid = per_pose_grid_best(problem)
    best = per_pose_continuous_best(problem, evaluate)
    assert np.all(grid < -1e-3)
    assert np.all(best >= -1e-6)  # each pose's optimum is 0, off the grid


def test_never_below_the_grid_best_and_every_branch_is_a_start() -> None:
    evaluate = Smooth(5, poses=4)
    for maximise in (True, False):
        problem = grid_problem(evaluate, maximise, parameters=18)
        grid = per_pose_grid_best(problem)
        best = per_pose_continuous_best(problem, evaluate, starts=2)
        sign = 1.0 if maximise else -1.0
        assert np.all(sign * best >= sign * grid)
        assert np.any(sign * best > sign * grid + 1e-4)  # 20° grid: the optimum lies between grid values

"""Window edges: every target's edges are exactly its rule's window, once each, with the
problem's motion."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.planning.modes import transition_rule
from pipeline.planning.window_edges import WindowEdges

from .planning_instances import modes_for, random_problem
from .transition_oracle import in_window, states


@pytest.mark.parametrize("seed", range(40))
def test_edges_are_the_window_once_each_with_its_motion(seed: int) -> None:
    problem = random_problem(seed, max_rotations=4, max_parameters=7, max_branches=3)
    s = states(problem)
    targets = np.arange(problem.n_states)
    for mode in modes_for(problem, seed):
        for pose in range(1, problem.n_poses):
            rule = transition_rule(problem, mode, pose)
            edges = WindowEdges(problem, rule)
            window = in_window(problem, rule)
            batch, batch_inside = edges.sources(targets)
            assert batch.shape == batch_inside.shape == (edges.count, problem.n_states)
            for t in targets:
                sources, inside, motion = edges.of_target(int(t))
                on_grid = sources[inside]
                assert sorted(on_grid.tolist()) == np.flatnonzero(window[:, t]).tolist()  # each source once
                np.testing.assert_allclose(motion[inside], problem.motion_rad(s[on_grid], s[t]), rtol=0, atol=1e-12)
                np.testing.assert_array_equal(batch_inside[:, t], inside)
                np.testing.assert_array_equal(batch[inside, t], on_grid)

"""The planner's two recursions for one redundancy parameter (A = 1), a compiled pass per chunk of poses.

Same plan as :mod:`pipeline.planning.dp`'s general passes, ties included: for a
same-branch window of ``W = 2r + 1 ≤ 64`` parameter offsets (a *line* rule) each target
keeps an edge mask (:mod:`pipeline.planning.line_kernels`) — whole (every edge from a
source taking part passes: the windowed value, by the same arithmetic as
:mod:`pipeline.planning.windows`), or the passing edges, summed one by one as
:mod:`pipeline.planning.mixed_edges` does. The masks are computed once, in parallel over
the poses of a chunk, and kept (``P × B × K`` of 1–8 bytes) for the least-motion pass
and the backtracking; the recursions themselves run in one compiled call per chunk.
Transitions of any other rule (a segment break frees the branch and the whole circle)
take the general step of :mod:`pipeline.planning.steps`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pipeline.planning.modes import Rule, RuleRuns, distinct_rules
from pipeline.planning.problem import PathProblem
from pipeline.planning.progress import Progress
from pipeline.planning.steps import best_predecessor, least_motion, least_motion_predecessor
from pipeline.planning.transitions import JointStepLayer, classify
from pipeline.planning.window_edges import WindowEdges
from pipeline.types import BoolArray, FloatArray, IntArray

# Joint-angle elements solved and screened per chunk of poses (8 MB of float64).
_CHUNK_ELEMENTS = 1 << 20
_MASK_TYPES = ((8, np.uint8), (16, np.uint16), (32, np.uint32), (64, np.uint64))


def is_line(problem: PathProblem, rule: Rule) -> bool:
    """Whether the transitions of ``rule`` take the compiled line passes."""
    rotations, parameters, _ = problem.state_shape
    width = 2 * rule.parameter_radius + 1
    return rotations == 1 and not rule.branch_any and width < parameters and width <= _MASK_TYPES[-1][0]


def applies(problem: PathProblem, rules: tuple[Rule, ...]) -> bool:
    """Whether the line passes solve ``problem`` (A = 1, some transition of a line rule)."""
    return problem.state_shape[0] == 1 and any(is_line(problem, rule) for rule in rules)


def full_mask(rule: Rule) -> np.uint64:
    """The mask of a whole window of ``rule`` (one bit per parameter offset)."""
    return np.uint64((1 << (2 * rule.parameter_radius + 1)) - 1)


def mask_type(problem: PathProblem, rules: tuple[Rule, ...]) -> type[np.unsignedinteger[Any]]:
    """The narrowest unsigned integer holding the masks of every line rule of ``rules``."""
    widths = [2 * rule.parameter_radius + 1 for rule in distinct_rules(rules) if is_line(problem, rule)]
    return next(kind for bits, kind in _MASK_TYPES if bits >= max(widths, default=1))


class LinePasses:
    """Both recursions and the backtracking over the poses of ``problem``, under ``rules``.

    ``sources`` ``(P, A, B, K)``: the states taking part as sources; ``valid``: the targets
    (a subset). Runs of consecutive transitions with the same line rule are handled a
    chunk at a time.
    """

    def __init__(self, problem: PathProblem, rules: tuple[Rule, ...], sources: BoolArray, valid: BoolArray) -> None:
        self.problem, self.rules, self.sources, self.valid = problem, rules, sources, valid
        self.edges = {rule: WindowEdges(problem, rule) for rule in distinct_rules(rules)}
        _, parameters, branches = problem.state_shape
        self.masks = np.zeros((problem.n_poses, parameters, branches), dtype=mask_type(problem, rules))
        self.layers: dict[int, JointStepLayer] = {}
        self.sign = 1.0 if problem.maximise else -1.0
        chunk = max(1, _CHUNK_ELEMENTS // (problem.n_states * problem.n_joints))
        self.runs: list[tuple[int, int]] = []  # [start, stop) of the target poses of each step
        same = RuleRuns(rules)
        pose = 1
        while pose < problem.n_poses:
            stop = pose + 1
            if is_line(problem, rules[pose - 1]):
                stop = max(stop, min(same.end(pose - 1) + 1, pose + chunk))
            self.runs.append((pose, stop))
            pose = stop

    def _block(self, start: int, stop: int) -> tuple[FloatArray, BoolArray]:
        """Values and targets ``(m, B, K)`` of poses ``start … stop − 1``."""
        shape = (stop - start,) + self.problem.state_shape[1:]
        return self.problem.values[start:stop].reshape(shape), self.valid[start:stop].reshape(shape)

    def _screen(self, start: int, stop: int) -> None:
        """The edge masks of the line transitions into poses ``start … stop − 1``."""
        from pipeline.planning import line_kernels, screen_kernels  # loads numba on first use

        problem, rule = self.problem, self.rules[start - 1]
        if not rule.checks_joints:
            self.masks[start:stop] = full_mask(rule)
            return
        shape = (stop - start + 1,) + problem.state_shape[1:]
        targets = (stop - start,) + problem.state_shape[1:]
        q = np.ascontiguousarray(problem.q_block(start - 1, stop), dtype=float).reshape(shape + (problem.n_joints,))
        screen_kernels.use_threads((stop - start) * problem.n_states)
        line_kernels.edge_masks(
            q,
            np.ascontiguousarray(self.sources[start - 1 : stop - 1]).reshape(targets),
            np.ascontiguousarray(self.valid[start:stop]).reshape(targets),
            rule.parameter_radius,
            float(rule.joint_limit_rad),
            full_mask(rule),
            self.masks[start:stop],
        )

    def _layer(self, pose: int) -> JointStepLayer:
        """The general structure of the transition into ``pose`` (a rule other than a line rule)."""
        if pose not in self.layers:
            rule = self.rules[pose - 1]
            pair = self.sources[pose - 1 : pose + 1]
            self.layers[pose] = classify(
                self.problem, pose, pair, rule, self.edges[rule], None, self.valid[pose : pose + 1]
            )[0]
        return self.layers[pose]

    def bottleneck(self, progress: Progress | None) -> float:
        """Pass 1: the bottleneck value V* (score units; −inf: infeasible). Screens every transition."""
        from pipeline.planning import line_kernels

        problem, states = self.problem, self.problem.n_states
        values, valid = self._block(0, 1)
        best = np.where(valid, self.sign * values, -np.inf).reshape(-1)
        for start, stop in self.runs:
            rule = self.rules[start - 1]
            values, valid = self._block(start, stop)
            if is_line(problem, rule):
                self._screen(start, stop)
                out = np.empty((stop - start, states))
                line_kernels.bottleneck_run(
                    best, values, valid, self.sign, self.masks[start:stop], rule.parameter_radius,
                    full_mask(rule), out,
                )  # fmt: skip
                best = out[-1]
            else:
                score = np.where(valid, self.sign * values, -np.inf).reshape(problem.state_shape)
                previous = np.append(best, -np.inf)
                candidate = best_predecessor(previous, rule, self._layer(start), self.edges[rule], cap=score)
                best = np.minimum(score, candidate).reshape(-1)
            if progress is not None:
                progress(stop, problem.n_poses)
            if best.max() == -np.inf:
                return -np.inf  # −inf propagates: no later pose is reached
        return float(best.max())

    def least_motion_path(self, bottleneck: float, progress: Progress | None) -> IntArray:
        """Pass 2 and the backtracking: the least-motion path ``(P, 3)`` of ``(a, b, k)`` through
        the valid states whose score reaches ``bottleneck``."""
        from pipeline.planning import line_kernels

        problem = self.problem
        poses, states = problem.n_poses, problem.n_states
        motion = np.empty((poses, states + 1))  # last column: the sentinel
        motion[:, states] = np.inf
        values, valid = self._block(0, 1)
        motion[0, :states] = np.where(valid & (self.sign * values >= bottleneck), 0.0, np.inf).reshape(-1)
        for start, stop in self.runs:
            rule = self.rules[start - 1]
            edges = self.edges[rule]
            values, valid = self._block(start, stop)
            if is_line(problem, rule):
                line_kernels.motion_run(
                    motion, start, values, valid, self.sign, bottleneck, self.masks[start:stop],
                    rule.parameter_radius, edges.beta_step, edges.offset_motion, full_mask(rule),
                )  # fmt: skip
            else:
                with np.errstate(invalid="ignore"):
                    added = np.where(valid & (self.sign * values >= bottleneck), 0.0, np.inf)
                least = least_motion(motion[start - 1], rule, self._layer(start), edges, added == 0.0)
                np.add(
                    least, added.reshape(problem.state_shape), out=motion[start, :states].reshape(problem.state_shape)
                )
            if progress is not None:
                progress(stop - 1, 2 * poses - 1)
        flat = np.empty(poses, dtype=np.int64)
        flat[-1] = int(np.argmin(motion[-1, :states]))
        for start, stop in reversed(self.runs):
            rule = self.rules[start - 1]
            edges = self.edges[rule]
            if is_line(problem, rule):
                line_kernels.backtrack_run(
                    motion, self.masks, start, stop, rule.parameter_radius, edges.offset_motion,
                    full_mask(rule), flat,
                )  # fmt: skip
            else:
                flat[start - 1] = least_motion_predecessor(
                    motion[start - 1], rule, self._layer(start), edges, int(flat[start])
                )
        if progress is not None:
            progress(2 * poses - 1, 2 * poses - 1)
        return np.stack(np.unravel_index(flat, problem.state_shape), axis=-1).astype(np.int64)

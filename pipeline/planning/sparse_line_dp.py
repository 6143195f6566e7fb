"""The line passes of :mod:`pipeline.planning.line_dp` for few targets: work and memory per target.

When the relaxed bounds (:mod:`pipeline.planning.relaxed_bounds`) leave a small share of
the states as targets, the dense passes would still screen, sweep and store every state.
These passes list each pose's targets (ascending flat index ``b·K + k``) and keep, per
target only, its edge mask, score and least motion. The joint angles are gathered per
state for the targets and the sources taking part in their windows. Transitions of any other rule take the
general step on dense rows, as :class:`~pipeline.planning.line_dp.LinePasses` does. The
plan is the dense passes' own, ties included (:mod:`pipeline.planning.sparse_line_kernels`).
"""

from __future__ import annotations

import numpy as np

from pipeline.planning.line_dp import full_mask, is_line, mask_type
from pipeline.planning.modes import Rule, RuleRuns, distinct_rules
from pipeline.planning.problem import PathProblem
from pipeline.planning.progress import Progress
from pipeline.planning.steps import best_predecessor, least_motion, least_motion_predecessor
from pipeline.planning.transitions import JointStepLayer, classify
from pipeline.planning.window_edges import WindowEdges
from pipeline.types import BoolArray, FloatArray, IntArray

# Targets screened per run of line transitions (their gathered angles stay within tens of MB).
_RUN_TARGETS = 1 << 16
# Above this share of targets among the states, the dense passes are the faster.
DENSE_SHARE = 1 / 8


class SparseLinePasses:
    """Both recursions and the backtracking over the listed targets ``targets`` ``(P, A, B, K)``;
    ``sources`` (a superset) take part in the joint-step screening."""

    def __init__(self, problem: PathProblem, rules: tuple[Rule, ...], sources: BoolArray, targets: BoolArray) -> None:
        self.problem, self.rules, self.sources, self.targets = problem, rules, sources, targets
        poses, states = problem.n_poses, problem.n_states
        listed = np.flatnonzero(targets.reshape(-1))
        self.offsets = np.searchsorted(listed, np.arange(poses + 1, dtype=np.int64) * states)
        self.flat = listed % states
        self.sign = 1.0 if problem.maximise else -1.0
        self.score = self.sign * problem.values.reshape(-1)[listed]
        self.edges = {rule: WindowEdges(problem, rule) for rule in distinct_rules(rules)}
        self.masks = np.zeros(listed.size, dtype=mask_type(problem, rules))
        self.motion = np.empty(listed.size)
        self.layers: dict[int, JointStepLayer] = {}
        self.runs: list[tuple[int, int]] = []  # [start, stop) of the target poses of each step
        self._gathering: tuple[np.ndarray, IntArray] | None = None
        same = RuleRuns(rules)
        pose = 1
        while pose < poses:
            stop = pose + 1
            if is_line(problem, rules[pose - 1]):
                # The largest stop with at most _RUN_TARGETS targets in poses pose … stop − 1, at least one pose.
                fitting = int(np.searchsorted(self.offsets, self.offsets[pose] + _RUN_TARGETS, side="right")) - 1
                stop = max(stop, min(same.end(pose - 1) + 1, fitting))
            self.runs.append((pose, stop))
            pose = stop

    def _listed(self, start: int, stop: int) -> slice:
        return slice(int(self.offsets[start]), int(self.offsets[stop]))

    def _relative_offsets(self, start: int, stop: int) -> IntArray:
        out: IntArray = self.offsets[start : stop + 1] - self.offsets[start]
        return out

    def _dense(self, pose: int, listed: FloatArray, fill: float) -> FloatArray:
        """Pose ``pose``'s per-target ``listed`` values as a dense row ``(A·B·K + 1,)``, ``fill`` elsewhere
        and in the sentinel."""
        out = np.full(self.problem.n_states + 1, fill)
        out[self.flat[self._listed(pose, pose + 1)]] = listed
        return out

    def _screen(self, start: int, stop: int) -> None:
        """The edge masks of the line transitions into poses ``start … stop − 1``."""
        from pipeline.planning import sparse_line_kernels  # loads numba on first use

        problem, rule = self.problem, self.rules[start - 1]
        rows = self._listed(start, stop)
        full = full_mask(rule)
        if not rule.checks_joints:
            self.masks[rows] = full
            return
        _, parameters, branches = problem.state_shape
        count = stop - start
        taking_part = np.ascontiguousarray(self.sources[start - 1 : stop - 1]).reshape(count, parameters, branches)
        row_of, indices = self._gathering_buffers(count + 1, (rows.stop - rows.start) * (2 * rule.parameter_radius + 2))
        pose_index, b, k = indices
        offsets = self._relative_offsets(start, stop)
        listed = np.ascontiguousarray(self.targets[start - 1 : stop]).reshape(count + 1, parameters, branches)
        gathered = sparse_line_kernels.gathered_states(
            listed.view(np.uint8), taking_part.view(np.uint8), rule.parameter_radius, row_of, pose_index, b, k
        )
        pose_index, b, k = pose_index[:gathered], b[:gathered], k[:gathered]
        q = problem.q_states(pose_index + (start - 1), np.zeros_like(b), b, k)
        sparse_line_kernels.edge_masks(
            np.ascontiguousarray(q, dtype=np.float64),
            row_of,
            taking_part,
            self.flat[rows],
            offsets,
            rule.parameter_radius,
            float(rule.joint_limit_rad),
            full,
            self.masks[rows],
        )

    def _gathering_buffers(self, poses: int, capacity: int) -> tuple[np.ndarray, IntArray]:
        """Scratch of :func:`~pipeline.planning.sparse_line_kernels.gathered_states` for ``poses`` poses and
        ``capacity`` states: ``row_of`` ``(poses, B, K)`` and the indices ``(3, capacity)``, kept from run to
        run (fresh pages cost more than the work on them)."""
        _, parameters, branches = self.problem.state_shape
        held = self._gathering
        if held is None or held[0].shape[0] < poses or held[1].shape[1] < capacity:
            largest = max(poses, 0 if held is None else held[0].shape[0])
            widest = max(capacity, 0 if held is None else held[1].shape[1])
            held = np.empty((largest, parameters, branches), dtype=np.int32), np.empty((3, widest), dtype=np.int64)
            self._gathering = held
        return held[0][:poses], held[1][:, :capacity]

    def _layer(self, pose: int) -> JointStepLayer:
        """The general structure of the transition into ``pose`` (a rule other than a line rule)."""
        if pose not in self.layers:
            rule = self.rules[pose - 1]
            pair = self.sources[pose - 1 : pose + 1]
            self.layers[pose] = classify(
                self.problem, pose, pair, rule, self.edges[rule], None, self.targets[pose : pose + 1]
            )[0]
        return self.layers[pose]

    def bottleneck(self, progress: Progress | None) -> float:
        """Pass 1: the bottleneck value V* (score units; −inf: infeasible). Screens every transition."""
        from pipeline.planning import sparse_line_kernels

        problem = self.problem
        _, parameters, _ = problem.state_shape
        first = self.score[self._listed(0, 1)]
        best = float(first.max(initial=-np.inf))
        last = self._dense(0, first, -np.inf)[:-1]
        for start, stop in self.runs:
            rule = self.rules[start - 1]
            rows = self._listed(start, stop)
            if is_line(problem, rule):
                self._screen(start, stop)
                out = np.empty(problem.n_states)
                best = sparse_line_kernels.bottleneck_run(
                    last, self.score[rows], self.flat[rows], self._relative_offsets(start, stop), self.masks[rows],
                    parameters, rule.parameter_radius, out,
                )  # fmt: skip
                last = out
            else:
                score = self._dense(start, self.score[rows], -np.inf)[:-1].reshape(problem.state_shape)
                previous = np.append(last, -np.inf)
                candidate = best_predecessor(previous, rule, self._layer(start), self.edges[rule], cap=score)
                last = np.minimum(score, candidate).reshape(-1)
                best = float(last.max())
            if progress is not None:
                progress(stop, problem.n_poses)
            if best == -np.inf:
                return -np.inf  # −inf propagates: no later pose is reached
        return best

    def least_motion_path(self, bottleneck: float, progress: Progress | None) -> IntArray:
        """Pass 2 and the backtracking: the least-motion path ``(P, 3)`` of ``(a, b, k)`` through
        the targets whose score reaches ``bottleneck``."""
        from pipeline.planning import sparse_line_kernels

        problem = self.problem
        poses, states = problem.n_poses, problem.n_states
        _, parameters, branches = problem.state_shape
        reaches = self.score >= bottleneck
        first = self._listed(0, 1)
        self.motion[first] = np.where(reaches[first], 0.0, np.inf)
        last = self._dense(0, self.motion[first], np.inf)[:-1]
        for start, stop in self.runs:
            rule = self.rules[start - 1]
            edges = self.edges[rule]
            rows = self._listed(start, stop)
            if is_line(problem, rule):
                out = np.empty(states)
                sparse_line_kernels.motion_run(
                    last, reaches[rows], self.flat[rows], self._relative_offsets(start, stop), self.masks[rows],
                    parameters, rule.parameter_radius, edges.beta_step, edges.offset_motion, full_mask(rule),
                    self.motion[rows], out,
                )  # fmt: skip
                last = out
            else:
                added = self._dense(start, np.where(reaches[rows], 0.0, np.inf), np.inf)[:-1]
                least = least_motion(np.append(last, np.inf), rule, self._layer(start), edges, added == 0.0)
                last = (least.reshape(-1) + added).reshape(-1)
                self.motion[rows] = last[self.flat[rows]]
            if progress is not None:
                progress(stop - 1, 2 * poses - 1)
        flat = np.empty(poses, dtype=np.int64)
        end = self._listed(poses - 1, poses)
        flat[-1] = self.flat[end][int(np.argmin(self.motion[end]))]
        for start, stop in reversed(self.runs):
            rule = self.rules[start - 1]
            edges = self.edges[rule]
            if is_line(problem, rule):
                sparse_line_kernels.backtrack_run(
                    self.flat, self.offsets, self.masks, self.motion, start, stop, parameters, branches,
                    rule.parameter_radius, edges.offset_motion, full_mask(rule), flat,
                )  # fmt: skip
            else:
                previous = self._dense(start - 1, self.motion[self._listed(start - 1, start)], np.inf)
                flat[start - 1] = least_motion_predecessor(previous, rule, self._layer(start), edges, int(flat[start]))
        if progress is not None:
            progress(2 * poses - 1, 2 * poses - 1)
        return np.stack(np.unravel_index(flat, problem.state_shape), axis=-1).astype(np.int64)

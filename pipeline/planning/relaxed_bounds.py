"""Upper bounds of the best path through each state, the joint-step limit relaxed, for pruning the grid DP.

With the joint-step limit dropped, a transition allows every predecessor inside the
rule's windows (tool rotation, parameter, branch), so the relaxed bottleneck values

    F_p(s) = min(score_p(s), max_{s' ∈ window(s)} F_{p−1}(s')),   F_0 = score_0,
    G_p(s) = min(score_p(s), max_{s' ∈ window(s)} G_{p+1}(s')),   G_{P−1} = score_{P−1},

(score = the value, negated for a minimised index; −inf where the state may not be used)
bound every allowed path: a path whose worst score reaches ``t`` passes only states with
``F ≥ t`` and ``G ≥ t``, and no path beats ``U = max G_0``. Windows are symmetric, so
the backward recursion has the same form as the forward one.

:class:`RelaxedBounds` keeps ``U`` and, of ``G``, 16-bit codes (:mod:`pipeline.planning.bound_codes`,
spanning the range of a sample of the scores: two bytes a state). The codes are monotone in
the values, so comparing them with the threshold's code never drops a state whose ``G``
reaches it; it may keep a few more, of ``G`` just below. For a threshold ``t`` the
*targets* are the states with ``F ≥ t`` and a code of ``G`` reaching ``t``'s: the states a
relaxed path reaches from the first pose through states whose score and code reach ``t``'s
(on such a path every state's ``G`` reaches ``t`` when the last one's does), found by one
forward pass of reachability. The planner's recursions give the same plan over these
targets alone when the optimum reaches ``t``: every state an optimal path uses, and
every predecessor with a finite value of such a state, is one (:mod:`pipeline.planning.dp`).
"""

from __future__ import annotations

import numpy as np

from pipeline.planning.bound_codes import BoundCodes
from pipeline.planning.modes import Rule, same_rule
from pipeline.planning.problem import PathProblem
from pipeline.planning.windows import window_max
from pipeline.types import BoolArray, FloatArray

# Score elements per chunk of poses of the compiled line step (8 MB of float64).
_CHUNK_ELEMENTS = 1 << 20
# Scores sampled to span the codes, and codes to place the thresholds after the first (evenly strided, so
# deterministic).
_SAMPLE = 1 << 16


def _is_line(problem: PathProblem, rule: Rule) -> bool:
    return problem.state_shape[0] == 1 and not rule.branch_any


def _general_step(last: FloatArray, rule: Rule, score: FloatArray) -> FloatArray:
    """One relaxed transition ``(A, B, K)``: the window maxima of ``last``, capped by ``score``."""
    window = window_max(window_max(last, rule.parameter_radius, 1, True), rule.tool_radius, 0, False)
    if rule.branch_any:
        window = np.broadcast_to(window.max(axis=2, keepdims=True), window.shape)
    out: FloatArray = np.minimum(score, window)
    return out


class RelaxedBounds:
    """The relaxed bounds of ``problem``'s states under ``rules`` (``rules[p − 1]``: into pose ``p``).

    ``usable`` ``(P, A, B, K)``: the states a plan may use (others score −inf). ``codes``
    ``(P, A, B, K)``: the codes of ``G`` under ``coding``; ``upper``: ``U`` in score units (−inf:
    not even the relaxed problem has a path).
    """

    def __init__(self, problem: PathProblem, rules: tuple[Rule, ...], usable: BoolArray) -> None:
        self.problem, self.rules, self.usable = problem, rules, usable
        self.sign = 1.0 if problem.maximise else -1.0
        self.chunk = max(1, _CHUNK_ELEMENTS // problem.n_states)
        self.coding = self._coding()
        self.codes = np.empty(problem.values.shape, dtype=np.uint16)
        self.upper = float(self._backward().max())

    def _coding(self) -> BoundCodes:
        """Codes spanning the usable scores of an evenly strided sample of the states."""
        stride = max(1, self.problem.values.size // _SAMPLE)
        values, usable = self.problem.values.reshape(-1)[::stride], self.usable.reshape(-1)[::stride]
        scores = self.sign * values[usable & np.isfinite(values)]
        return BoundCodes.spanning(float(scores.min()), float(scores.max())) if scores.size else BoundCodes(0, 0)

    def _score(self, start: int, stop: int) -> FloatArray:
        values, usable = self.problem.values[start:stop], self.usable[start:stop]
        return np.where(usable, self.sign * values, -np.inf)

    def _run(self, pose: int, backwards: bool) -> tuple[int, int]:
        """Poses ``[low, high)`` of the next step from ``pose``: one transition, or a run of transitions of
        the same line rule (the transition between poses ``p`` and ``p + 1`` has rule ``rules[p]``)."""
        problem, rules = self.problem, self.rules
        rule = rules[pose] if backwards else rules[pose - 1]
        if not _is_line(problem, rule):
            return pose, pose + 1
        if backwards:
            low = pose
            while low > max(0, pose - self.chunk + 1) and same_rule(rules[low - 1], rule):
                low -= 1
            return low, pose + 1
        high = pose + 1
        while high < min(problem.n_poses, pose + self.chunk) and same_rule(rules[high - 1], rule):
            high += 1
        return pose, high

    def _backward(self) -> FloatArray:
        """The codes of ``G`` of every pose into ``codes``; returns pose 0's ``G`` ``(A, B, K)``."""
        from pipeline.planning import relaxed_kernels  # loads numba on first use

        problem = self.problem
        poses, rows = problem.n_poses, problem.state_shape[1:]
        last: FloatArray = self._score(poses - 1, poses)[0]
        self.codes[poses - 1] = self.coding.encode(last)
        pose = poses - 2
        while pose >= 0:
            low, high = self._run(pose, backwards=True)
            rule = self.rules[low]
            if _is_line(problem, rule):
                first = np.empty(rows)
                relaxed_kernels.backward_run(
                    np.ascontiguousarray(last.reshape(rows)), problem.values[low:high].reshape((-1,) + rows),
                    self.usable[low:high].reshape((-1,) + rows), self.sign, rule.parameter_radius,
                    self.coding.base, self.coding.shift, self.codes[low:high].reshape((-1,) + rows), first,
                )  # fmt: skip
                last = first.reshape(problem.state_shape)
            else:
                last = _general_step(last, rule, self._score(low, high)[0])
                self.codes[low] = self.coding.encode(last)
            pose = low - 1
        return last

    def targets(self, threshold: float) -> BoolArray:
        """The states ``(P, A, B, K)`` with ``F`` reaching ``threshold`` (score units) and a code of ``G``
        reaching its (−inf: every state with finite ``F`` and ``G``)."""
        from pipeline.planning import relaxed_kernels  # loads numba on first use

        problem = self.problem
        rows = problem.state_shape[1:]
        floor = self.coding.floor(threshold)
        out = np.empty(problem.values.shape, dtype=bool)
        with np.errstate(invalid="ignore"):
            out[0] = (self._score(0, 1)[0] >= threshold) & (self.codes[0] >= floor)
        pose = 1
        while pose < problem.n_poses:
            low, high = self._run(pose, backwards=False)
            rule = self.rules[low - 1]
            if _is_line(problem, rule):
                relaxed_kernels.forward_run(
                    np.ascontiguousarray(out[low - 1].reshape(rows)).view(np.uint8),
                    problem.values[low:high].reshape((-1,) + rows),
                    self.usable[low:high].reshape((-1,) + rows).view(np.uint8), self.sign, threshold,
                    self.codes[low:high].reshape((-1,) + rows), floor, rule.parameter_radius,
                    out[low:high].reshape((-1,) + rows).view(np.uint8),
                )  # fmt: skip
            else:
                with np.errstate(invalid="ignore"):
                    qualifies = self.usable[low] & (self._score(low, high)[0] >= threshold) & (self.codes[low] >= floor)
                reached = np.where(out[low - 1], 0.0, -np.inf)
                out[low] = _general_step(reached, rule, np.where(qualifies, 0.0, -np.inf)) == 0.0
            pose = high
        return out

    def thresholds(self, floor: float) -> list[float]:
        """Thresholds to try in turn, from ``U`` down to ``floor`` (score units), each about eight times
        as many states' codes reaching it as the one before (the least value of a code)."""
        if not self.upper > floor:
            return [floor]
        flat = self.codes.reshape(-1)
        sample = np.sort(flat[:: max(1, flat.size // _SAMPLE)])[::-1]
        sample = sample[sample >= self.coding.floor(floor)]
        out = [self.upper]
        kept = max(1, int(np.count_nonzero(sample >= self.coding.floor(self.upper))))
        while True:
            kept *= 8
            if kept >= sample.size or sample[kept] < 2:
                break
            value = self.coding.lower_edge(int(sample[kept]))
            if floor < value < out[-1]:
                out.append(value)
        out.append(floor)
        return out

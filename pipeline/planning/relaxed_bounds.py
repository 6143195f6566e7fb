"""Upper bounds of the best path through each state, the joint-step limit relaxed, for pruning the grid DP.

With the joint-step limit dropped, a transition allows every predecessor inside the
rule's windows (tool rotation, parameter, branch), so the relaxed bottleneck values

    F_p(s) = min(score_p(s), max_{s' ∈ window(s)} F_{p−1}(s')),   F_0 = score_0,
    G_p(s) = min(score_p(s), max_{s' ∈ window(s)} G_{p+1}(s')),   G_{P−1} = score_{P−1},

(score = the value, negated for a minimised index; −inf where the state may not be used)
bound every allowed path: a path whose worst score reaches ``t`` passes only states with
``F ≥ t`` and ``G ≥ t``, and no path beats ``U = max F_{P−1}``. Windows are symmetric, so
a path of the relaxed problem read backwards is one too.

:class:`RelaxedBounds` computes ``F`` once, keeping ``U`` and an evenly strided sample of
the states' ``F`` (to place the thresholds), nothing per state. For a threshold ``t`` the
*targets* are the states with ``F ≥ t`` and ``G ≥ t``: ``F ≥ t`` holds exactly where a
relaxed path from the first pose through states whose score reaches ``t`` arrives (one
forward pass of reachability), and of those, ``G ≥ t`` exactly where such a path goes on
through them to the last pose (every state of a path from a state with ``F ≥ t`` on, all
of whose scores reach ``t``, has ``F ≥ t`` itself: one backward pass of reachability
inside the first pass's states). The planner's recursions give the same plan over these
targets alone when the optimum reaches ``t``: every state an optimal path uses, and
every predecessor with a finite value of such a state, is one (:mod:`pipeline.planning.dp`).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from pipeline.planning.modes import Rule, RuleRuns
from pipeline.planning.problem import PathProblem
from pipeline.planning.windows import window_max
from pipeline.types import BoolArray, FloatArray

# Score elements per chunk of poses of the compiled line step (8 MB of float64).
_CHUNK_ELEMENTS = 1 << 20
# States of F sampled to place the thresholds after the first (evenly strided, so deterministic).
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


def _indicator(kept: BoolArray) -> FloatArray:
    """0 where ``kept``, −inf elsewhere: reachability as relaxed values."""
    return np.where(kept, 0.0, -np.inf)


class RelaxedBounds:
    """The relaxed bounds of ``problem``'s states under ``rules`` (``rules[p − 1]``: into pose ``p``).

    ``usable`` ``(P, A, B, K)``: the states a plan may use (others score −inf). ``upper``: ``U`` in
    score units (−inf: not even the relaxed problem has a path); ``sample``: ``F`` of every
    ``stride``-th state (flat index over the whole problem).
    """

    def __init__(self, problem: PathProblem, rules: tuple[Rule, ...], usable: BoolArray) -> None:
        self.problem, self.rules, self.usable = problem, rules, usable
        self.runs = RuleRuns(rules)
        self.sign = 1.0 if problem.maximise else -1.0
        self.chunk = max(1, _CHUNK_ELEMENTS // problem.n_states)
        self.stride = max(1, problem.values.size // _SAMPLE)
        self.sample = np.empty((problem.values.size - 1) // self.stride + 1)
        self.upper = float(self._forward().max())

    def _score(self, start: int, stop: int) -> FloatArray:
        values, usable = self.problem.values[start:stop], self.usable[start:stop]
        return np.where(usable, self.sign * values, -np.inf)

    def _steps(self, backwards: bool) -> Iterator[tuple[int, int, Rule, bool]]:
        """The steps of a pass, in its order: poses ``[low, high)`` of one transition, or of a chunk of a run
        of transitions with the same line rule, the rule, and whether the compiled line step takes them.
        Forwards a step computes poses ``low … high − 1`` from the pose before; backwards, from the pose
        after (the transition between poses ``p`` and ``p + 1`` has rule ``rules[p]``)."""
        poses = self.problem.n_poses
        pose = poses - 2 if backwards else 1
        while 0 <= pose < poses:
            rule = self.rules[pose] if backwards else self.rules[pose - 1]
            line = _is_line(self.problem, rule)
            if backwards:
                low = max(self.runs.start(pose), pose - self.chunk + 1) if line else pose
                yield low, pose + 1, rule, line
                pose = low - 1
            else:
                high = min(self.runs.end(pose - 1) + 1, pose + self.chunk) if line else pose + 1
                yield pose, high, rule, line
                pose = high

    def _line_block(self, low: int, high: int) -> tuple[FloatArray, np.ndarray]:
        """Values ``(m, B, K)`` and usable states (uint8) of poses ``low … high − 1``, as the line kernels take them."""
        shape = (high - low,) + self.problem.state_shape[1:]
        return self.problem.values[low:high].reshape(shape), self.usable[low:high].reshape(shape).view(np.uint8)

    def _keep_sample(self, pose: int, values: FloatArray) -> None:
        """The sampled states of pose ``pose`` from its values ``(A, B, K)``."""
        states = self.problem.n_states
        first = pose * states
        offsets = np.arange((-first) % self.stride, states, self.stride)
        self.sample[(first + offsets) // self.stride] = values.reshape(-1)[offsets]

    def _forward(self) -> FloatArray:
        """``F`` pose by pose, sampled; returns the last pose's ``(A, B, K)``."""
        from pipeline.planning import relaxed_kernels  # loads numba on first use

        problem = self.problem
        rows = problem.state_shape[1:]
        last: FloatArray = self._score(0, 1)[0]
        self._keep_sample(0, last)
        for low, high, rule, line in self._steps(backwards=False):
            if line:
                following = np.empty(rows)
                relaxed_kernels.relaxed_run(
                    np.ascontiguousarray(last.reshape(rows)), *self._line_block(low, high), self.sign,
                    rule.parameter_radius, low * problem.n_states, self.stride, self.sample, following,
                )  # fmt: skip
                last = following.reshape(problem.state_shape)
            else:
                last = _general_step(last, rule, self._score(low, high)[0])
                self._keep_sample(low, last)
        return last

    def targets(self, threshold: float) -> BoolArray:
        """The states ``(P, A, B, K)`` with ``F`` and ``G`` reaching ``threshold`` (score units; −inf: every
        state with finite ``F`` and ``G``)."""
        out = self._reached_forward(threshold)
        self._reached_backward(out)
        return out

    def _reached_forward(self, threshold: float) -> BoolArray:
        """The states with ``F`` reaching ``threshold`` (above −inf)."""
        from pipeline.planning import relaxed_kernels  # loads numba on first use

        problem = self.problem
        rows = problem.state_shape[1:]
        out = np.empty(problem.values.shape, dtype=bool)
        with np.errstate(invalid="ignore"):
            first = self._score(0, 1)[0]
            out[0] = (first >= threshold) & (first > -np.inf)
        for low, high, rule, line in self._steps(backwards=False):
            if line:
                relaxed_kernels.reached_forward(
                    np.ascontiguousarray(out[low - 1].reshape(rows)).view(np.uint8), *self._line_block(low, high),
                    self.sign, threshold, rule.parameter_radius, out[low:high].reshape((-1,) + rows).view(np.uint8),
                )  # fmt: skip
            else:
                with np.errstate(invalid="ignore"):
                    score = self._score(low, high)[0]
                    qualifies = (score >= threshold) & (score > -np.inf)
                out[low] = _general_step(_indicator(out[low - 1]), rule, _indicator(qualifies)) == 0.0
        return out

    def _reached_backward(self, out: BoolArray) -> None:
        """Keeps of ``out`` (in place) the states from which a relaxed path through kept states reaches the
        last pose."""
        from pipeline.planning import relaxed_kernels  # loads numba on first use

        rows = self.problem.state_shape[1:]
        for low, high, rule, line in self._steps(backwards=True):
            if line:
                relaxed_kernels.reached_backward(
                    np.ascontiguousarray(out[high].reshape(rows)).view(np.uint8), rule.parameter_radius,
                    out[low:high].reshape((-1,) + rows).view(np.uint8),
                )  # fmt: skip
            else:
                out[low] = _general_step(_indicator(out[low + 1]), rule, _indicator(out[low])) == 0.0

    def thresholds(self, floor: float) -> list[float]:
        """Thresholds to try in turn, from ``U`` down to ``floor`` (score units), each about eight times
        as many sampled states' ``F`` reaching it as the one before."""
        if not self.upper > floor:
            return [floor]
        sample = np.sort(self.sample)[::-1]
        sample = sample[sample > floor]
        out = [self.upper]
        kept = max(1, int(np.count_nonzero(sample >= self.upper)))
        while True:
            kept *= 8
            if kept >= sample.size:
                break
            value = float(sample[kept])
            if value < out[-1]:
                out.append(value)
        out.append(floor)
        return out

"""Continuous states of the refinement: exact evaluation, exact limits, and slopes by finite differences.

A caller-supplied :data:`Evaluate` gives the truth:
``evaluate(pose_index (N,), tool_rotation_rad (N,), parameter_rad (N,), branch (N,))``
returns ``terms (N, T)``, ``q (N, n)`` (rad) and ``valid (N,)``. A state's value is the
minimum of its terms for a maximised index (e.g. the per-joint λ_i of λ_sat) and the
maximum for a minimised one; a term may be ``+inf`` (maximised index: a joint the
wrench does not load) and then never binds.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pipeline.planning.problem import ANGLE_STEP_TOLERANCE_RAD, PathProblem
from pipeline.types import BoolArray, FloatArray, IntArray

Evaluate = Callable[[IntArray, FloatArray, FloatArray, IntArray], tuple[FloatArray, FloatArray, BoolArray]]


@dataclass(frozen=True)
class States:
    """States of every pose and their exact evaluation.

    ``tool`` and ``beta`` (P,) rad (β unwrapped along the path), ``terms`` (P, T),
    ``q`` (P, n) rad, ``values`` (P,) each state's value, ``signed`` (P,) the value in
    the sense "larger is better", ``ok`` (P,) the state is valid with no NaN term, and
    ``limits_ok`` every limit between linked poses holds exactly.
    """

    tool: FloatArray
    beta: FloatArray
    terms: FloatArray
    q: FloatArray
    values: FloatArray
    signed: FloatArray
    ok: BoolArray
    limits_ok: bool


@dataclass(frozen=True)
class Slopes:
    """Per pose: slopes of the terms (P, T) and joint angles (P, n) w.r.t. a_p, then β_p."""

    terms_tool: FloatArray
    q_tool: FloatArray
    terms_beta: FloatArray
    q_beta: FloatArray


class StateEvaluator:
    """Evaluates states of ``problem`` on fixed branches, checks limits, linearises.

    ``linked`` (S − 1,) marks the transitions whose limits apply (none for poses taken
    on their own). The S states are those of ``pose_index`` (default: every pose once,
    in order). Time spent in ``evaluate`` accumulates in :attr:`evaluate_s`.
    """

    def __init__(
        self,
        problem: PathProblem,
        branch: IntArray,
        evaluate: Evaluate,
        linked: BoolArray,
        step_rad: float,
        pose_index: IntArray | None = None,
    ) -> None:
        self.problem, self.branch, self.evaluate_fn = problem, branch, evaluate
        self.linked, self.step_rad = linked, step_rad
        self.sign = 1.0 if problem.maximise else -1.0
        self.poses = np.arange(problem.n_poses) if pose_index is None else np.asarray(pose_index, dtype=np.int64)
        self.evaluate_s = 0.0

    def on(self, index: IntArray) -> StateEvaluator:
        """The evaluator of the states ``index`` of this one's, with no limits between them."""
        unlinked = np.zeros(max(index.size - 1, 0), dtype=bool)
        return StateEvaluator(
            self.problem, self.branch[index], self.evaluate_fn, unlinked, self.step_rad, self.poses[index]
        )

    def wrap(self, beta: FloatArray) -> FloatArray:
        """β on the grid's circle ``[β_0, β_0 + 2π)``."""
        start = self.problem.parameter_rad[0]
        out: FloatArray = start + np.mod(beta - start, 2 * math.pi)
        return out

    def evaluate(
        self, pose: IntArray, tool: FloatArray, beta: FloatArray, branch: IntArray
    ) -> tuple[FloatArray, FloatArray, BoolArray]:
        """The caller's evaluate with β wrapped, as float/bool arrays, timed."""
        start = time.perf_counter()
        terms, q, valid = self.evaluate_fn(pose, tool, self.wrap(beta), branch)
        self.evaluate_s += time.perf_counter() - start
        return np.asarray(terms, dtype=float), np.asarray(q, dtype=float), np.asarray(valid, dtype=bool)

    def states(self, tool: FloatArray, beta: FloatArray) -> States:
        """Evaluate every pose at ``(tool, beta)``."""
        terms, q, valid = self.evaluate(self.poses, tool, beta, self.branch)
        ok = valid & ~np.isnan(terms).any(axis=1) & np.isfinite(q).all(axis=1)
        with np.errstate(invalid="ignore"):
            values = terms.min(axis=1) if self.problem.maximise else terms.max(axis=1)
        return States(tool, beta, terms, q, values, self.sign * values, ok, self.limits_met(tool, beta, q))

    def limits_met(self, tool: FloatArray, beta: FloatArray, q: FloatArray) -> bool:
        """Every limit holds (angular steps with the documented slack, the joint step without)."""
        problem, linked = self.problem, self.linked
        low, high = problem.tool_rotation_rad[0], problem.tool_rotation_rad[-1]
        if np.any(tool < low - ANGLE_STEP_TOLERANCE_RAD) or np.any(tool > high + ANGLE_STEP_TOLERANCE_RAD):
            return False
        if not linked.any():
            return True
        d_beta = np.abs(np.angle(np.exp(1j * np.diff(beta))))[linked]
        d_tool = np.abs(np.diff(tool))[linked]
        with np.errstate(invalid="ignore"):
            d_joint = np.abs(np.diff(q, axis=0)).max(axis=1)[linked]
        return bool(
            np.all(d_beta <= problem.max_parameter_step_rad + ANGLE_STEP_TOLERANCE_RAD)
            and np.all(d_tool <= problem.max_tool_rotation_step_rad + ANGLE_STEP_TOLERANCE_RAD)
            and np.all(d_joint <= problem.max_joint_step_rad)
        )

    def slopes(self, current: States) -> Slopes:
        """Finite-difference slopes w.r.t. ``(a_p, β_p)``: central, one-sided where one side is invalid.

        A slope is 0 where neither side is valid or the difference is not finite (a
        term at ``+inf``). With one tool rotation on the grid (no free rotation about
        the tool axis) the tool slopes are 0 and only β is perturbed.
        """
        h, count = self.step_rad, self.poses.size
        tool_free = self.problem.state_shape[0] > 1
        sides = 4 if tool_free else 2
        pose, branch = np.tile(self.poses, sides), np.tile(self.branch, sides)
        tool_sides = [current.tool + h, current.tool - h] if tool_free else []
        tool = np.concatenate(tool_sides + [current.tool, current.tool])
        beta = np.concatenate([current.beta] * (sides - 2) + [current.beta + h, current.beta - h])
        flat_terms, flat_q, flat_valid = self.evaluate(pose, tool, beta, branch)
        terms = flat_terms.reshape((sides, count) + flat_terms.shape[1:])
        q = flat_q.reshape((sides, count) + flat_q.shape[1:])
        valid = flat_valid.reshape(sides, count)
        out = [] if tool_free else [np.zeros_like(current.terms), np.zeros_like(current.q)]
        with np.errstate(invalid="ignore"):
            for plus in range(0, sides, 2):  # tool rotation (when free), then β
                minus = plus + 1
                ok_plus, ok_minus = valid[plus][:, None], valid[minus][:, None]
                for sampled, centre in ((terms, current.terms), (q, current.q)):
                    central = (sampled[plus] - sampled[minus]) / (2 * h)
                    one_sided = np.where(ok_plus, (sampled[plus] - centre) / h, (centre - sampled[minus]) / h)
                    slope = np.where(ok_plus & ok_minus, central, one_sided)
                    slope = np.where(ok_plus | ok_minus, slope, 0.0)
                    out.append(np.where(np.isfinite(slope), slope, 0.0))
        return Slopes(*out)


def worst_of(states: States) -> float:
    """The path's worst value, "larger is better"."""
    return float(np.min(states.signed))


def rejection(candidate: States, worst: float) -> str:
    """Why a candidate path is rejected ("" when accepted)."""
    if not candidate.ok.all():
        return "a state is not valid"
    if not candidate.limits_ok:
        return "a limit is broken"
    if not worst_of(candidate) > worst:
        return "the worst value does not improve"
    return ""

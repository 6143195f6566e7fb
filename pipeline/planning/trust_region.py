"""The trust region's next radius after a step, from the gain the step was predicted and achieved.

Along a step the true gain is modelled by the parabola ``m(t) = p·t + c·t²/2``
(``t ∈ [0, 1]`` the fraction of the step taken) through the linear program's
prediction — slope ``p`` at the start, the predicted gain — and the gain ``g``
achieved at ``t = 1``: ``c = 2(g − p)``. When ``g < p`` the parabola peaks at
``t* = p / (2(p − g))``, which is where the next step should end. Radii are in grid
spacings, as the refinement's; ``step`` is the step's largest coordinate in grid
spacings (at most the radius: the step may end inside its box at a kink of the model).

* rejected step (no gain, or the candidate not valid): the radius shrinks to
  ``t*·step``, kept within ``[step/10, radius/2]`` (halving, the classic update, is its
  upper end); where ``g`` is unknown (an invalid candidate), it halves;
* accepted step with ``g ≥ p/2``: the radius doubles, up to ``cap``;
* accepted step with ``g < p/2``: the peak lies behind the new point, ``(1 − t*)·step``
  away; the radius becomes that, kept within ``[radius/10, radius]``.

On a smooth objective this lands steps near the optimum along their direction, so the
radius follows the distance to the optimum instead of halving towards it one bit per
iteration; where the objective has a kink (the minimum of several terms) the linear
program itself finds the kink, and the update is never faster than one tenth per step.
"""

from __future__ import annotations

import numpy as np

from pipeline.planning.problem import PathProblem
from pipeline.types import BoolArray, FloatArray

_SHRINK_AT_MOST = 0.5
_SHRINK_AT_LEAST = 0.1


def next_radius(
    radius: FloatArray,
    step: FloatArray,
    predicted: FloatArray,
    achieved: FloatArray,
    accepted: BoolArray,
    cap: float,
) -> FloatArray:
    """The next radius (grid spacings), element by element (see the module docstring).

    ``predicted`` > 0 is the program's gain, ``achieved`` the true gain (NaN for an
    invalid candidate), both in the objective's signed units ("larger is better").
    """
    radius, step = np.asarray(radius, dtype=float), np.asarray(step, dtype=float)
    predicted, achieved = np.asarray(predicted, dtype=float), np.asarray(achieved, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        peak = predicted / (2.0 * (predicted - achieved))  # t*, where achieved < predicted
        shrunk = np.clip(peak * step, _SHRINK_AT_LEAST * step, _SHRINK_AT_MOST * radius)
        shrunk = np.where(np.isfinite(shrunk) & (shrunk > 0.0), shrunk, 0.5 * radius)
        behind = np.clip((1.0 - peak) * step, _SHRINK_AT_LEAST * radius, radius)
        behind = np.where(np.isfinite(behind) & (behind > 0.0), behind, radius)
        good = achieved >= 0.5 * predicted
    out: FloatArray = np.where(accepted, np.where(good, np.minimum(cap, 2.0 * radius), behind), shrunk)
    return out


def step_in_spacings(problem: PathProblem, d_tool: FloatArray, d_beta: FloatArray) -> FloatArray:
    """The largest coordinate of each step ``(δa, δβ)`` (rad, element by element) in grid spacings."""
    out: FloatArray = np.abs(np.asarray(d_beta, dtype=float)) / problem.parameter_spacing_rad
    if problem.tool_rotation_spacing_rad > 0.0:
        out = np.maximum(out, np.abs(np.asarray(d_tool, dtype=float)) / problem.tool_rotation_spacing_rad)
    return out

"""The heat maps of the rerun recording: one image per IK branch, with axes and a legend.

Entities (static unless said otherwise):

- ``heatmap/branch_<k>/index``: the index over (parameter row × pose column) of branch
  ``k``, colour-mapped (viridis from the lowest to the highest finite value of all
  branches), each pose column :func:`column_width` pixels wide so the image is about
  square; ``…/infeasible`` greys the infeasible cells; ``…/path`` (runs of
  consecutive poses on the branch) and ``…/visits`` (every visited cell) mark the
  plan; ``…/current`` the current pose (on the ``pose`` timeline).
- ``heatmap/branch_<k>/axes``: the axes as labelled points beside the image: the
  parameter (β or E1, degrees) on the left, the pose index under it, the axis titles
  at the corners.
- ``heatmap/legend``: a markdown text: the axes with their ranges, the tool rotations a
  cell is the best over, what the colours mean and the index's unit.
- ``heatmap/tensor``: the same values as one tensor (parameter × pose × branch) with
  named dimensions and the colour range, for rerun's tensor view.

With a cell whose clearance is not the objective, the same entities under
``heatmap_clearance/…`` show the clearance (m) (:func:`log_clearance_heatmap`).

Pixel coordinates: x runs along the poses (pose ``p`` covers ``[p w, (p + 1) w)`` for
column width ``w``), y down the parameter samples (row ``b`` covers ``[b, b + 1)``).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import rerun as rr

from pipeline.indices.registry import spec_of_field
from pipeline.record.run_record import HeatMap, RunRecord
from pipeline.types import FloatArray, IntArray

TIMELINE = "pose"
CLEARANCE_ROOT = "heatmap_clearance"
INFEASIBLE_GREY = (90, 90, 90, 255)
_AXIS_COLOR = (60, 60, 60)
_TICK_STEP_DEG = 45.0  # parameter ticks at multiples of this
_TICK_POSE_PIXELS = 6  # pose ticks at least this many image pixels apart (about two label widths)
PARAMETER_SYMBOLS = {"swivel": "β", "e1": "E1", "none": "θ"}


def branches_shown(record: RunRecord) -> list[int]:
    """Branches of the heat map with a feasible cell or a visit of the path."""
    heatmap = record.heatmap
    if heatmap is None:
        return []
    feasible = ~np.isnan(np.fmax.reduce(heatmap.values, axis=(0, 1)))  # NaN only where every cell is NaN
    visited = np.isin(np.arange(heatmap.values.shape[2]), heatmap.path_branch)
    return [int(k) for k in np.flatnonzero(feasible | visited)]


def column_width(heatmap: HeatMap) -> int:
    """Pixels per pose column: the image is about as wide as it is tall (at least 1)."""
    poses, params, _ = heatmap.values.shape
    return max(1, round(int(params) / int(poses)))


def parameter_symbol(record: RunRecord) -> str:
    """β, E1 (or θ for a planar arm): the heat map's row parameter."""
    return PARAMETER_SYMBOLS[record.typed_summary.objective.parameterisation]


def colour_range(heatmap: HeatMap) -> tuple[float, float]:
    """The colour map's ends: the lowest and highest finite value (a unit range when flat or empty)."""
    values = heatmap.values
    low, high = float(np.fmin.reduce(values, axis=None)), float(np.fmax.reduce(values, axis=None))  # NaN skipped
    if not (math.isfinite(low) and math.isfinite(high)):  # ±inf (or no number): the finite cells alone
        finite = np.isfinite(values)  # a mask, not a copy of the finite values
        if not finite.any():
            return 0.0, 1.0
        low = float(np.min(values, where=finite, initial=np.inf))
        high = float(np.max(values, where=finite, initial=-np.inf))
    return low, high if high > low else low + 1.0


def _clipped_cells(values: FloatArray, low: float, high: float) -> np.ndarray:
    """The ``(P, B, K)`` cells as a ``(B, P, K)`` float32 array (C order) clipped to ``[low, high]``.

    Cast first, then clipped in place to the cast ends: rounding to float32 keeps the order of
    values, so this is the float32 of the float64 cells clipped (NaN stays NaN), without a
    float64 copy and with the clip on contiguous float32."""
    cells = np.empty((values.shape[1], values.shape[0], values.shape[2]), dtype=np.float32)
    cells[...] = np.transpose(values, (1, 0, 2))
    np.clip(cells, np.float32(low), np.float32(high), out=cells)
    return cells


def _degrees(values: FloatArray) -> FloatArray:
    degrees: FloatArray = np.degrees(np.asarray(values, dtype=float))
    return degrees


def _tool_rotation_text(record: RunRecord) -> str:
    redundancy: dict[str, Any] = record.task_document.get("redundancy") or {}
    low, high = redundancy.get("tool_rotation_min_rad"), redundancy.get("tool_rotation_max_rad")
    step = redundancy.get("tool_rotation_step_rad")
    if low is None or high is None or not step or math.isclose(low, high):
        return "No tool rotation is sampled: each cell is the one configuration of its row and branch."
    count = round((high - low) / step) + 1
    return (
        f"Each cell is the best over the {count} tool rotations {math.degrees(low):.0f}° … "
        f"{math.degrees(high):.0f}° (step {math.degrees(step):.0f}°)."
    )


def legend_text(record: RunRecord, colours: tuple[float, float] | None = None) -> str:
    """The markdown legend of the heat maps: axes, ranges, colours and the unit (``colours``: the
    :func:`colour_range` of the heat map when already known)."""
    heatmap = record.heatmap
    assert heatmap is not None
    spec = spec_of_field(heatmap.index_name)
    symbol = parameter_symbol(record)
    params = _degrees(heatmap.parameter_rad)
    names = [row["name"] for row in record.summary["poses"]]
    low, high = colours if colours is not None else colour_range(heatmap)
    unit = f" {spec.unit}" if spec.unit else " (no unit)"
    better = "higher is better" if spec.maximise else "lower is better"
    step = f", step {params[1] - params[0]:.3g}°" if params.size > 1 else ""
    return (
        f"**Heat map of {spec.title}** per IK branch (one tab each).\n\n"
        f"- x, left to right: pose 0 … {len(names) - 1} ({names[0]} … {names[-1]}), the `pose` timeline.\n"
        f"- y, top to bottom: {symbol} {params[0]:.3g}° … {params[-1]:.3g}°{step}.\n"
        f"- {_tool_rotation_text(record)}\n"
        f"- Colour: {heatmap.index_name}{unit}, viridis from dark purple {low:.4g} to yellow {high:.4g} "
        f"({better}); grey: infeasible.\n"
        "- White line and dots: the plan on this branch; red dot: the current pose.\n"
    )


def _pose_ticks(count: int, width: int) -> IntArray:
    """Pose indices labelled under the image: every k-th, k such that ticks are ≥ _TICK_POSE_PIXELS apart."""
    every = max(1, math.ceil(_TICK_POSE_PIXELS / width))
    return np.arange(0, count, every)


def _axes(record: RunRecord, heatmap: HeatMap, width: int) -> rr.Points2D:
    """Tick and title labels around the image, as invisible points with labels (pixel coordinates)."""
    params = _degrees(heatmap.parameter_rad)
    rows = params.size
    first = math.ceil(params.min() / _TICK_STEP_DEG) * _TICK_STEP_DEG
    ticks = np.arange(first, params.max() + 1e-9, _TICK_STEP_DEG)
    tick_rows = [int(np.argmin(np.abs(params - t))) for t in ticks]
    poses = _pose_ticks(heatmap.values.shape[0], width)
    symbol = parameter_symbol(record)
    positions = [(-1.5, r + 0.5) for r in tick_rows] + [((p + 0.5) * width, rows + 1.5) for p in poses]
    labels = [f"{t:.0f}°" for t in ticks] + [str(p) for p in poses]
    # the titles clear the ticks: left of the parameter ticks at mid-height, under the pose ticks' middle
    # (a 2-D view fits the image's height tightly, so nothing above the image is seen)
    positions += [(-18.0, rows / 2), (heatmap.values.shape[0] * width / 2, rows + 7.5)]
    labels += [f"{symbol} (deg) ↓", "pose →"]
    return rr.Points2D(positions, radii=0.01, colors=[_AXIS_COLOR], labels=labels, show_labels=True)


def _path_strips(poses: IntArray, rows: IntArray, width: int) -> list[FloatArray]:
    """Runs of consecutive pose indices as 2-D pixel-centre strips (x = pose column centre, y = row centre)."""
    if poses.size == 0:
        return []
    breaks = np.flatnonzero(np.diff(poses) != 1) + 1
    points = np.column_stack([(poses + 0.5) * width, rows + 0.5])
    return [strip for strip in np.split(points, breaks) if len(strip) > 0]


def log_clearance_heatmap(rec: rr.RecordingStream, record: RunRecord) -> None:
    """Log the clearance heat map of ``record`` under ``heatmap_clearance/…`` (nothing without one)."""
    if record.clearance_heatmap is not None:
        log_heatmap(rec, dataclasses.replace(record, heatmap=record.clearance_heatmap), CLEARANCE_ROOT)


def _log_tensor(rec: rr.RecordingStream, entity: str, tensor: np.ndarray, symbol: str, low: float, high: float) -> None:
    """The heat map's clipped float32 cells (parameter × pose × branch) as one tensor at ``entity``."""
    dims = [f"{symbol} (deg)", "pose", "branch"]
    # shape and flat buffer given as they are: from an array, rerun would flatten (copy) it once more
    data = rr.TensorData(shape=tensor.shape, buffer=tensor.reshape(-1), dim_names=dims)
    rec.log(entity, rr.Tensor(data, value_range=[low, high]), static=True)


def log_heatmap(rec: rr.RecordingStream, record: RunRecord, root: str = "heatmap") -> None:
    """Log the heat maps of ``record`` under ``root`` (nothing without one or with no branch to show)."""
    heatmap = record.heatmap
    branches = branches_shown(record)
    if heatmap is None or not branches:
        return
    low, high = colour_range(heatmap)
    width = column_width(heatmap)
    rec.log(
        root,
        rr.AnnotationContext([(0, "feasible", (0, 0, 0, 0)), (1, "infeasible", INFEASIBLE_GREY)]),
        static=True,
    )
    legend = legend_text(record, (low, high))
    rec.log(f"{root}/legend", rr.TextDocument(legend, media_type=rr.MediaType.MARKDOWN), static=True)
    symbol = parameter_symbol(record)
    cells = _clipped_cells(heatmap.values, low, high)  # ±inf drawn at the ends of the scale
    _log_tensor(rec, f"{root}/tensor", cells, symbol, low, high)
    count = record.pose_count
    axes = _axes(record, heatmap, width)
    for k in branches:
        image = cells[:, :, k]  # rows: parameter samples, columns: poses
        shown = np.repeat(image, width, axis=1) if width > 1 else np.ascontiguousarray(image)
        entity = f"{root}/branch_{k}"
        rec.log(
            f"{entity}/index", rr.DepthImage(shown, meter=1.0, colormap="viridis", depth_range=[low, high]), static=True
        )
        # Opaque: a translucent mask would let the NaN cells' colour-map end show through.
        mask = rr.SegmentationImage(np.isnan(shown).astype(np.uint8), opacity=1.0, draw_order=1.0)
        rec.log(f"{entity}/infeasible", mask, static=True)
        rec.log(f"{entity}/axes", axes, static=True)
        on_branch = np.flatnonzero(heatmap.path_branch == k).astype(np.int64)
        strips = _path_strips(on_branch, heatmap.path_parameter_index[on_branch], width)
        rec.log(f"{entity}/path", rr.LineStrips2D(strips, colors=[(255, 255, 255)], draw_order=2.0), static=True)
        visits = heatmap.path_branch == k
        points = np.column_stack([(np.arange(count) + 0.5) * width, heatmap.path_parameter_index + 0.5])[visits]
        marks = rr.Points2D(points, radii=0.2, colors=[(255, 255, 255)], draw_order=2.0)
        rec.log(f"{entity}/visits", marks, static=True)
        rec.send_columns(
            f"{entity}/current",
            indexes=[rr.TimeColumn(TIMELINE, sequence=np.arange(count))],
            columns=rr.Points2D.columns(
                positions=points, radii=np.full(len(points), 0.35), colors=np.tile((255, 0, 0), (len(points), 1))
            ).partition(visits.astype(int)),
        )

"""The heat maps' axes, legend and tensor in the recording (read back from the .rrd)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from pipeline.record.rerun_heatmap import _clipped_cells, colour_range, column_width, legend_text
from pipeline.record.run_record import HeatMap, RunRecord

from .conftest import build_record
from .rrd_content import column

pytestmark = pytest.mark.filterwarnings("error")  # rerun reports bad data as warnings


def test_the_legend_names_the_axes_ranges_colours_and_unit(saved: tuple[RunRecord, Path]) -> None:
    record, path = saved
    ((_, (text,)),) = column(path, "/heatmap/legend", "TextDocument:text")
    assert text == legend_text(record)
    assert "x, left to right: pose 0 … 5 (hole_0 … hole_5)" in text
    assert "y, top to bottom: β -180° … 165°, step 15°" in text  # the record's 24 samples of β
    assert "No tool rotation is sampled" in text
    assert "Colour: lambda_sat (no unit), viridis from dark purple" in text and "(higher is better)" in text
    assert "grey: infeasible" in text and "red dot: the current pose" in text
    heatmap = record.heatmap
    assert heatmap is not None
    finite = heatmap.values[np.isfinite(heatmap.values)]
    assert f"{finite.min():.4g} to yellow {finite.max():.4g}" in text


def test_the_legend_says_which_tool_rotations_a_cell_is_best_over() -> None:
    record = build_record()
    redundancy = {"tool_rotation_min_rad": -math.pi, "tool_rotation_max_rad": math.radians(165),
                  "tool_rotation_step_rad": math.radians(15)}  # fmt: skip
    summary = {**record.summary, "objective": {**record.summary["objective"], "parameterisation": "e1"}}
    text = legend_text(
        replace(record, task_document={**record.task_document, "redundancy": redundancy}, summary=summary)
    )
    assert "best over the 24 tool rotations -180° … 165° (step 15°)" in text
    assert "y, top to bottom: E1 -180°" in text


def test_each_branch_image_has_labelled_axes(saved: tuple[RunRecord, Path]) -> None:
    record, path = saved
    heatmap = record.heatmap
    assert heatmap is not None
    ((_, labels),) = column(path, "/heatmap/branch_5/axes", "Points2D:labels")
    ((_, positions),) = column(path, "/heatmap/branch_5/axes", "Points2D:positions")
    ticks = ["-180°", "-135°", "-90°", "-45°", "0°", "45°", "90°", "135°"]
    # 4-pixel pose columns: every second pose, so the pose ticks stay 8 pixels apart
    assert list(labels) == [*ticks, "0", "2", "4", "β (deg) ↓", "pose →"]
    rows = [p[1] - 0.5 for p in positions[: len(ticks)]]
    np.testing.assert_allclose(np.degrees(heatmap.parameter_rad[np.array(rows, dtype=int)]), np.arange(-180, 136, 45))
    assert all(p[0] < 0 for p in positions[: len(ticks)])  # left of the image
    width = column_width(heatmap)
    poses = positions[len(ticks) : len(ticks) + 3]
    np.testing.assert_allclose([p[0] for p in poses], (np.arange(0, 6, 2) + 0.5) * width)
    assert all(p[1] > heatmap.parameter_rad.size for p in poses)  # under the image


def test_the_tensor_names_its_dimensions_and_colour_range(saved: tuple[RunRecord, Path]) -> None:
    record, path = saved
    heatmap = record.heatmap
    assert heatmap is not None
    ((_, (data,)),) = column(path, "/heatmap/tensor", "Tensor:data")
    assert list(data["names"]) == ["β (deg)", "pose", "branch"]
    assert list(data["shape"]) == [24, 6, 8]
    ((_, (value_range,)),) = column(path, "/heatmap/tensor", "Tensor:value_range")
    finite = heatmap.values[np.isfinite(heatmap.values)]
    np.testing.assert_allclose(value_range, [finite.min(), finite.max()], rtol=1e-6)


def _heatmap_of(values: np.ndarray) -> HeatMap:
    poses = values.shape[0]
    return HeatMap(
        index_name="lambda_sat",
        parameter_rad=np.linspace(-math.pi, math.pi, values.shape[1], endpoint=False),
        values=values,
        path_parameter_index=np.zeros(poses, dtype=np.int64),
        path_branch=np.zeros(poses, dtype=np.int64),
    )


@pytest.mark.parametrize("special", ["none", "inf", "-inf", "both", "all-nan", "all-inf"])
def test_the_colour_range_is_that_of_the_finite_cells(special: str) -> None:
    rng = np.random.default_rng(3)
    values = rng.uniform(-2.0, 5.0, (7, 5, 8))
    values[rng.random(values.shape) < 0.2] = np.nan
    if special in ("inf", "both"):
        values[1, 2, 3] = np.inf
    if special in ("-inf", "both"):
        values[4, 0, 1] = -np.inf
    if special == "all-nan":
        values[...] = np.nan
    if special == "all-inf":
        values[...] = np.inf
    finite = values[np.isfinite(values)]
    expected = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    assert colour_range(_heatmap_of(values)) == expected


def test_the_drawn_cells_are_the_float32_of_the_clipped_values() -> None:
    rng = np.random.default_rng(4)
    values = rng.uniform(0.0, 1.0, (9, 6, 8))
    low, high = 0.2, 0.7
    # values that round to the ends in float32 from either side, NaN and both infinities
    values[0, :4, 0] = [
        np.nextafter(low, 0.0),
        np.nextafter(low, 1.0),
        np.nextafter(high, 0.0),
        np.nextafter(high, 1.0),
    ]
    values[1, 0, :3] = [np.nan, np.inf, -np.inf]
    cells = _clipped_cells(values, low, high)
    expected = np.clip(np.transpose(values, (1, 0, 2)), low, high).astype(np.float32)
    assert cells.flags.c_contiguous and cells.dtype == np.float32
    np.testing.assert_array_equal(cells.view(np.uint32), expected.view(np.uint32))

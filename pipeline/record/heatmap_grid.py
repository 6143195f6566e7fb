"""Heat maps in the archive: one ``foxglove.Grid`` per pose, float64 cells, and one axes message.

A heat map's column at pose ``p`` (``values[p]``, ``(B, K)``: parameter sample ``b``,
branch ``k``) is the ``data`` of a ``foxglove.Grid`` (schema version 6): the cells as
little-endian IEEE 754 float64 in row-major order (row ``b``, then branch ``k``),
base64-encoded as Foxglove's JSON schemas encode ``bytes`` (standard alphabet, padded; written with
``pybase64``, whose output is that of :func:`base64.b64encode`), with ``column_count = K``,
``cell_stride = 8``, ``row_stride = 8 K`` and one ``FLOAT64`` field named after the
index. Every value is kept exactly: NaN (infeasible; written as the quiet NaN
``0x7FF8000000000000``), ±inf, -0.0 and subnormals. What the rows and columns stand
for, and the cells the plan takes, are in the heat map's ``pipeline.HeatMapAxes``
message at time 0.
"""

from __future__ import annotations

import base64
import binascii
from collections.abc import Callable
from typing import Any

import numpy as np
import pybase64

from pipeline.record.channels import POSE_PERIOD_NS
from pipeline.record.json_codec import canonical_bytes
from pipeline.record.run_record import HeatMap

GRID_FRAME = "heatmap"
FLOAT64 = 8  # foxglove.NumericType FLOAT64
CELL_BYTES = 8
CELL_DTYPE = np.dtype("<f8")
_IDENTITY = {"orientation": {"w": 1.0, "x": 0.0, "y": 0.0, "z": 0.0}, "position": {"x": 0.0, "y": 0.0, "z": 0.0}}
_CELL_SIZE = {"x": 1.0, "y": 1.0}


def axes_object(heatmap: HeatMap) -> dict[str, Any]:
    """The ``pipeline.HeatMapAxes`` object of ``heatmap``."""
    if not np.isfinite(heatmap.parameter_rad).all():
        raise ValueError(
            "RunRecord heat map parameter_rad holds non-finite values, which its archive channel cannot carry"
        )
    return {
        "index_name": heatmap.index_name,
        "parameter_rad": heatmap.parameter_rad.tolist(),
        "branch_count": int(heatmap.values.shape[2]),
        "path_parameter_index": heatmap.path_parameter_index.tolist(),
        "path_branch": heatmap.path_branch.tolist(),
    }


def grid_fields(heatmap: HeatMap) -> list[dict[str, Any]]:
    """The grid's ``fields``: one float64 at offset 0, named after the index."""
    return [{"name": heatmap.index_name, "offset": 0, "type": FLOAT64}]


def _quiet(cells: np.ndarray) -> np.ndarray:
    """``cells`` (a float64 copy, changed in place) with every NaN (any sign or payload) the quiet NaN."""
    cells[np.isnan(cells)] = np.nan
    return cells


_BLOCK_POSES = 256  # columns converted at once: a few MiB, not a copy of the whole heat map


def grid_messages(heatmap: HeatMap) -> Callable[[int], bytes]:
    """Pose ``p``'s ``foxglove.Grid`` as canonical JSON bytes (the keys in sorted order, as
    :func:`~pipeline.record.json_codec.canonical_bytes` writes the model's object). Poses are
    asked for in path order; their cells are converted a block of poses at a time."""
    branches = int(heatmap.values.shape[2])
    head = (
        b'{"cell_size":' + canonical_bytes(_CELL_SIZE) + b',"cell_stride":' + str(CELL_BYTES).encode() + b","
        b'"column_count":' + str(branches).encode() + b',"data":"'
    )
    middle = (
        b'","fields":' + canonical_bytes(grid_fields(heatmap)) + b',"frame_id":' + canonical_bytes(GRID_FRAME) + b","
        b'"pose":' + canonical_bytes(_IDENTITY) + b',"row_stride":' + str(CELL_BYTES * branches).encode() + b","
        b'"timestamp":'
    )
    values = heatmap.values
    block: list[Any] = [-1, None]  # first pose of the converted block, its cells

    def message(p: int) -> bytes:
        start = p - p % _BLOCK_POSES
        if block[0] != start:
            block[:] = [start, _quiet(np.array(values[start : start + _BLOCK_POSES], dtype=CELL_DTYPE))]
        sec, nsec = divmod(p * POSE_PERIOD_NS, 1_000_000_000)
        stamp = b'{"nsec":%d,"sec":%d}}' % (nsec, sec)
        return b"".join((head, pybase64.b64encode(block[1][p - start]), middle, stamp))

    return message


def grid_column(message: dict[str, Any], index_name: str, rows: int, branches: int) -> np.ndarray:
    """The ``(rows, branches)`` float64 cells of a decoded ``foxglove.Grid`` message.

    Raises ``ValueError`` naming what does not fit: the layout (one ``FLOAT64`` field named
    ``index_name`` at offset 0, ``column_count = branches``, ``cell_stride = 8``,
    ``row_stride = 8 branches``), the base64 text or the number of bytes.
    """
    layout = (message["fields"], message["column_count"], message["cell_stride"], message["row_stride"])
    expected = ([{"name": index_name, "offset": 0, "type": FLOAT64}], branches, CELL_BYTES, CELL_BYTES * branches)
    if layout != expected:
        raise ValueError(
            f"grid layout (fields, column_count, cell_stride, row_stride) {layout} is not the heat map's {expected}"
        )
    try:
        data = base64.b64decode(message["data"], validate=True)
    except binascii.Error as error:
        raise ValueError(f"grid data is not base64: {error}") from error
    if len(data) != rows * branches * CELL_BYTES:
        raise ValueError(
            f"grid data holds {len(data)} bytes; {rows} rows x {branches} columns of float64 need "
            f"{rows * branches * CELL_BYTES}"
        )
    return np.frombuffer(data, dtype=CELL_DTYPE).reshape(rows, branches).astype(float)

"""The rerun recording of a run, its blueprint, and the sinks it can go to.

Everything is logged to an explicit :class:`rerun.RecordingStream` on the ``pose``
sequence timeline (pose ``i`` at ``i``), bulk series through ``send_columns``:

- ``robot/<robot name>/…``: the robot, imported once (static) from its URDF text;
  ``robot/joints/<joint>``: each actuated joint's parent-from-child transform per pose,
  on the URDF's named frames, so the model moves along the plan; ``robot/shape/…``:
  the links drawn as their collision solids (:mod:`pipeline.record.rerun_arm`).
- ``path/line``, ``path/targets``: the planned TCP positions (static);
  ``path/labels``: the pose names of the poses at least :data:`LABEL_SPACING_M` apart
  (static, so labels do not overlap); ``path/current``: the current pose with its name
  (on the timeline); ``path/tcp``: axes on the frame ``planned_tcp``, placed per pose by
  ``path/tcp_transform``; ``path/wrench/force`` and ``path/wrench/moment``: the wrench
  the tool applies, as arrows from the TCP (base frame, lengths scaled, see labels).
- ``plots/<index>/<series>``: λ_sat, stiffness (N/m) and condition number of the plan,
  and each baseline's objective index; ``plots/torque_usage/A<i>``: ``|τ_i| / τ_max,i``
  with the limit 1 at ``plots/torque_usage/limit``.
- ``cell/…`` and ``plots/clearance/…``: the obstacles, nearest points and clearance
  series when the task models its cell (:mod:`pipeline.record.rerun_cell`).
- ``warnings``: the run's warnings (``summary["warnings"]``) as a markdown document,
  shown in its own view above the plots when there are any.
- ``heatmap/…``: the heat map per IK branch with its axes, legend and tensor
  (:mod:`pipeline.record.rerun_heatmap`); ``heatmap_clearance/…`` the same for the
  clearance when the task models its cell and clearance is not the objective.

3-D content lives in the URDF's base frame ``link_0``. :func:`make_blueprint` lays
the views out so the recording opens ready to read.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb

from pipeline.indices.registry import ALWAYS_REPORTED, INDEX_SPECS
from pipeline.record.channels import BASE_FRAME
from pipeline.record.output_dir import atomic_write_bytes
from pipeline.record.rerun_arm import hidden_urdf_geometry, log_arm_shape
from pipeline.record.rerun_cell import has_cell, log_cell
from pipeline.record.rerun_heatmap import (
    CLEARANCE_ROOT,
    TIMELINE,
    branches_shown,
    log_clearance_heatmap,
    log_heatmap,
)
from pipeline.record.run_record import RunRecord
from pipeline.record.summary import BASELINE_NAMES
from pipeline.types import FloatArray

APPLICATION_ID = "plan"
TCP_FRAME = "planned_tcp"
# Plot entity names are the objective kinds of task files ("stiffness"), valued by the pose-row field.
INDEX_FIELDS = {spec.kind.value: spec.field for spec in ALWAYS_REPORTED}
INDEX_TITLES = {spec.kind.value: spec.title for spec in INDEX_SPECS.values()}
BASELINE_COLORS = dict(
    zip(
        BASELINE_NAMES,
        ((230, 85, 13), (140, 140, 140), (49, 130, 189), (49, 163, 84), (117, 107, 177), (188, 80, 144)),
        strict=True,
    )
)
_PLAN_COLOR = (0, 0, 0)
_ARROW_LENGTH_M = 0.25  # the largest force (and moment) along the path is drawn this long
# Pose names closer than this (m) to a labelled pose get no static label: at the default
# camera the 3-D view spans about 2 m in some 800 pixels, and a 7-character label such
# as "hole-07" takes about 60 of them (0.15 m, 0.18 m with a margin); the current pose is
# always labelled.
LABEL_SPACING_M = 0.18
_CURRENT_COLOR = (220, 30, 30)


@dataclass(frozen=True)
class ViewerSink:
    """Where a recording goes besides (or instead of) a file.

    ``spawn`` starts a local viewer on ``port`` and streams to it; ``connect_url``
    streams to a running viewer (``rerun+http://host:port/proxy``).
    """

    spawn: bool = False
    connect_url: str | None = None
    port: int = 9876


def _time_column(count: int) -> rr.TimeColumn:
    return rr.TimeColumn(TIMELINE, sequence=np.arange(count))


def _objective_kind(record: RunRecord) -> str:
    return str(record.summary["objective"]["kind"])


def plot_indices(record: RunRecord) -> list[str]:
    """The index plots of the recording: the three indices, plus the objective's when
    it is not one of them."""
    kind = _objective_kind(record)
    return list(INDEX_FIELDS) + ([] if kind in INDEX_FIELDS else [kind])


def _row_share(view: rrb.Container | rrb.View) -> int:
    """Height share of a right-hand view: text views (warnings, legend) get a quarter of a plot's."""
    return 1 if isinstance(view, rrb.TextDocumentView) else 4


def make_blueprint(record: RunRecord) -> rrb.Blueprint:
    """The viewer layout: the robot in 3-D on the left; index plots, torque use and the
    heat maps (a tab per branch) on the right; the ``pose`` timeline selected."""
    plots = [
        rrb.TimeSeriesView(origin=f"/plots/{index}", name=INDEX_TITLES.get(index, index))
        for index in plot_indices(record)
    ]
    if has_cell(record) and "clearance" not in plot_indices(record):
        plots.append(rrb.TimeSeriesView(origin="/plots/clearance", name="clearance (m)"))
    plots.append(rrb.TimeSeriesView(origin="/plots/torque_usage", name="torque use |τ|/τ_max"))
    right: list[rrb.Container | rrb.View] = [rrb.Grid(*plots, grid_columns=2)]
    if record.summary.get("warnings"):
        right.insert(0, rrb.TextDocumentView(origin="/warnings", name="warnings"))
    heatmap = record.heatmap
    branches = branches_shown(record)
    if heatmap is not None and branches:
        planned = int(np.bincount(heatmap.path_branch).argmax())  # the branch most of the path is on
        tabs: list[rrb.View] = [rrb.Spatial2DView(origin=f"/heatmap/branch_{k}", name=f"branch {k}") for k in branches]
        tabs.append(rrb.TensorView(origin="/heatmap/tensor", name="all branches (tensor)"))
        right.append(rrb.Tabs(*tabs, active_tab=branches.index(planned) if planned in branches else 0))
        right.append(rrb.TextDocumentView(origin="/heatmap/legend", name="heat map legend"))
    if record.clearance_heatmap is not None and branches:
        root = CLEARANCE_ROOT
        tabs = [rrb.Spatial2DView(origin=f"/{root}/branch_{k}", name=f"clearance, branch {k}") for k in branches]
        right.append(rrb.Tabs(*tabs, rrb.TextDocumentView(origin=f"/{root}/legend", name="clearance legend")))
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(
                origin="/",
                contents=["+ /robot/**", *hidden_urdf_geometry(record), "+ /path/**", "+ /cell/**", "+ /tf_static"],
                name=f"{record.robot_name}: {record.task_name}",
                spatial_information=rrb.SpatialInformation(target_frame=BASE_FRAME),
            ),
            rrb.Vertical(*right, row_shares=[_row_share(view) for view in right]),
            column_shares=[3, 2],
        ),
        rrb.TimePanel(timeline=TIMELINE),
        collapse_panels=False,
    )


def _log_robot(rec: rr.RecordingStream, record: RunRecord) -> None:
    rec.log_file_from_contents(
        f"{record.robot_name}.urdf", record.urdf.encode("utf-8"), entity_path_prefix="robot", static=True
    )
    frames = record.joint_frames
    record.forget_joint_frames()  # the archive, written first, used them too; the recording's last use
    count = record.pose_count
    for j, joint in enumerate(frames.joints):
        if not joint.moving:
            continue
        rec.send_columns(
            f"robot/joints/{joint.name}",
            indexes=[_time_column(count)],
            columns=rr.Transform3D.columns(
                translation=frames.values[:, j, :3],
                quaternion=frames.values[:, j, 3:],
                parent_frame=[joint.parent] * count,
                child_frame=[joint.child] * count,
            ),
        )


_MAT3X3 = pa.list_(pa.field("item", pa.float32(), nullable=False), 9)  # rerun's Mat3x3 component


def mat3x3_array(matrices: FloatArray) -> pa.Array[Any]:
    """``(N, 3, 3)`` matrices as rerun's ``Mat3x3`` Arrow array: float32, each matrix column by column.

    The values ``rr.Transform3D.columns(mat3x3=matrices)`` gives, built at once: from an array of
    matrices rerun converts them one ``Mat3x3`` object at a time."""
    flat = np.ascontiguousarray(np.asarray(matrices, dtype=np.float32).transpose(0, 2, 1)).reshape(-1)
    array: pa.Array[Any] = pa.FixedSizeListArray.from_arrays(pa.array(flat, type=pa.float32()), 9)
    return array.cast(_MAT3X3)  # its items not nullable, as rerun's type has them


def _arrow_vectors(vectors: FloatArray) -> FloatArray:
    largest = float(np.max(np.linalg.norm(vectors, axis=-1)))
    return vectors * (_ARROW_LENGTH_M / largest) if largest > 0 else vectors


def spaced_labels(positions: FloatArray, spacing_m: float) -> list[int]:
    """Indices of the poses to label: along the path, each pose at least ``spacing_m`` (m,
    base frame) from every pose labelled before it; the first pose is always labelled.

    Every pose's distance to the nearest label so far is kept (one vectorised update per
    label), so the next label is the first later pose at ``spacing_m`` or more.
    """
    if len(positions) == 0:
        return []
    chosen = [0]
    nearest = np.linalg.norm(positions - positions[0], axis=-1)
    while True:
        later = np.flatnonzero(nearest[chosen[-1] + 1 :] >= spacing_m)
        if later.size == 0:
            return chosen
        chosen.append(chosen[-1] + 1 + int(later[0]))
        np.minimum(nearest, np.linalg.norm(positions - positions[chosen[-1]], axis=-1), out=nearest)


def _log_path(rec: rr.RecordingStream, record: RunRecord) -> None:
    positions = record.tcp_poses[:, :3, 3]
    names = [row["name"] for row in record.summary["poses"]]
    count = record.pose_count
    base = rr.CoordinateFrame(BASE_FRAME)
    rec.log("path/line", rr.LineStrips3D([positions], colors=[_PLAN_COLOR]), base, static=True)
    rec.log("path/targets", rr.Points3D(positions, radii=0.006), base, static=True)
    shown = spaced_labels(positions, LABEL_SPACING_M)
    labels = rr.Points3D(positions[shown], labels=[names[i] for i in shown], radii=0.006, show_labels=True)
    rec.log("path/labels", labels, base, static=True)
    rec.log("path/current", base, static=True)
    rec.send_columns(
        "path/current",
        indexes=[_time_column(count)],
        columns=rr.Points3D.columns(
            positions=positions, labels=names, radii=np.full(count, 0.012), colors=np.tile(_CURRENT_COLOR, (count, 1))
        ),
    )
    rec.log("path/tcp", rr.TransformAxes3D(axis_length=0.08), rr.CoordinateFrame(TCP_FRAME), static=True)
    rec.send_columns(
        "path/tcp_transform",
        indexes=[_time_column(count)],
        columns=rr.Transform3D.columns(
            translation=positions,
            mat3x3=mat3x3_array(record.tcp_poses[:, :3, :3]),
            parent_frame=[BASE_FRAME] * count,
            child_frame=[TCP_FRAME] * count,
        ),
    )
    force, moment = record.wrench_base[:, :3], record.wrench_base[:, 3:]
    arrows = (("force", force, (214, 39, 40), "N"), ("moment", moment, (148, 103, 189), "N·m"))
    for name, vectors, color, unit in arrows:
        if not np.any(vectors):  # a zero moment (or force) has no arrow to draw
            continue
        rec.log(f"path/wrench/{name}", base, static=True)
        magnitude = np.linalg.norm(vectors, axis=-1)
        rec.send_columns(
            f"path/wrench/{name}",
            indexes=[_time_column(count)],
            columns=rr.Arrows3D.columns(
                origins=positions,
                vectors=_arrow_vectors(vectors),
                colors=np.tile(color, (count, 1)),
                labels=[f"{name} {m:.4g} {unit}" for m in magnitude],
            ),
        )


def _series(values: Sequence[float | None]) -> FloatArray:
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def _log_scalars(
    rec: rr.RecordingStream, entity: str, values: FloatArray, name: str, color: tuple[int, int, int], width: float = 1.5
) -> None:
    rec.log(entity, rr.SeriesLines(names=name, colors=color, widths=width), static=True)
    rec.send_columns(entity, indexes=[_time_column(values.size)], columns=rr.Scalars.columns(scalars=values))


def _log_plots(rec: rr.RecordingStream, record: RunRecord) -> None:
    summary = record.json_summary  # non-finite values become gaps (NaN)
    rows = summary["poses"]
    kind = _objective_kind(record)
    for index, field in INDEX_FIELDS.items():
        # Drawn wide, so it stays visible where a baseline coincides with the plan.
        _log_scalars(rec, f"plots/{index}/plan", _series([row[field] for row in rows]), "plan", _PLAN_COLOR, 4.0)
    for name, color in BASELINE_COLORS.items():
        _log_scalars(rec, f"plots/{kind}/{name}", _series(summary["baselines"][name]["values"]), name, color)
    usage = np.abs(record.joint_torques_nm) / record.tau_max_nm
    for i, joint in enumerate(record.joint_names):
        shade = int(40 + 180 * i / max(1, len(record.joint_names) - 1))
        _log_scalars(rec, f"plots/torque_usage/A{i + 1}", usage[:, i], f"A{i + 1} ({joint})", (shade, 90, 255 - shade))
    _log_scalars(rec, "plots/torque_usage/limit", np.ones(record.pose_count), "limit", (200, 0, 0))


def log_warnings(rec: rr.RecordingStream, record: RunRecord) -> None:
    """Log the run's warnings as one static markdown document at ``warnings`` (nothing when none)."""
    warnings = record.summary.get("warnings") or []
    if not warnings:
        return
    lines = [f"- **{warning['code']}**: {warning['message']}" for warning in warnings]
    text = "## Warnings\n\n" + "\n".join(lines) + "\n"
    rec.log("warnings", rr.TextDocument(text, media_type=rr.MediaType.MARKDOWN), static=True)


def log_run(rec: rr.RecordingStream, record: RunRecord) -> None:
    """Log ``record`` to ``rec``: warnings, robot, path, wrench, plots and heat maps."""
    rec.send_recording_name(f"{record.task_name} ({record.robot_name})")
    log_warnings(rec, record)
    _log_robot(rec, record)
    log_arm_shape(rec, record)
    _log_path(rec, record)
    _log_plots(rec, record)
    log_heatmap(rec, record)
    log_clearance_heatmap(rec, record)
    log_cell(rec, record)


@contextmanager
def recording(
    record: RunRecord, rrd_path: Path | None, viewer: ViewerSink | None = None
) -> Iterator[rr.RecordingStream]:
    """A fresh stream whose sinks are the ``.rrd`` file ``rrd_path`` and/or the live
    ``viewer`` (``spawn`` wins over ``connect_url``), with the blueprint of ``record`` as
    default. Flushed and closed on exit.

    The file's bytes are collected in memory (a rerun binary stream) and written by
    :func:`~pipeline.record.output_dir.atomic_write_bytes` when the body is done, so a
    full disk or a file-size limit raises :class:`~pipeline.exceptions.OutputError`
    naming the file and the cause and leaves nothing of it (rerun's own file writer
    truncates silently or fails in its thread). Raises ``ValueError`` when neither a
    file nor a viewer is given."""
    viewer = viewer or ViewerSink()
    if rrd_path is None and not viewer.spawn and viewer.connect_url is None:
        raise ValueError("a recording needs an .rrd path, spawn or a connect URL")
    rec = rr.RecordingStream(APPLICATION_ID)
    live: list[rr.GrpcSink] = []
    if viewer.spawn:
        rr.spawn(port=viewer.port, connect=False)
        live.append(rr.GrpcSink(f"rerun+http://127.0.0.1:{viewer.port}/proxy"))
    elif viewer.connect_url is not None:
        live.append(rr.GrpcSink(viewer.connect_url))
    stream = None if rrd_path is None else rr.binary_stream(rec)
    rec.set_sinks(*([] if stream is None else [stream]), *live)
    # Sent as the active blueprint too, so a viewer opens the file (or the stream) in this layout
    # rather than its heuristic one.
    rec.send_blueprint(make_blueprint(record), make_active=True, make_default=True)
    try:
        yield rec
        rec.flush()
        data = None if stream is None else stream.read()
    finally:
        rec.disconnect()
    if rrd_path is not None:
        atomic_write_bytes(Path(rrd_path), data or b"")


def write_recording(record: RunRecord, rrd_path: Path | None, viewer: ViewerSink | None = None) -> Path | None:
    """Record ``record`` to the ``.rrd`` at ``rrd_path`` and/or a live viewer; returns
    the file written (``None`` when only streaming)."""
    with recording(record, rrd_path, viewer) as rec:
        log_run(rec, record)
    return None if rrd_path is None else Path(rrd_path)

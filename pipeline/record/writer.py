"""Write a run's three files into its run folder, all or nothing.

``plan.rrd`` (rerun recording), ``plan.mcap`` (archive), ``summary.json`` and any
exports (:mod:`pipeline.record.export`) are written into a staging folder that
:func:`~pipeline.record.output_dir.run_directory` renames into place only when all
of them are complete.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

from pipeline.record.export import DEFAULT_SPEED, Exporter, write_exports
from pipeline.record.json_rows import RowTable
from pipeline.record.mcap_archive import write_archive
from pipeline.record.output_dir import DEFAULT_OUTPUTS, default_run_dir, run_directory
from pipeline.record.rerun_recording import ViewerSink, write_recording
from pipeline.record.run_record import RunRecord
from pipeline.record.summary import write_ready_summary

RRD_NAME = "plan.rrd"
MCAP_NAME = "plan.mcap"
SUMMARY_NAME = "summary.json"


@dataclass(frozen=True)
class RunFiles:
    """Where a run's files ended up."""

    folder: Path
    rrd: Path
    mcap: Path
    summary: Path
    exports: tuple[Path, ...] = field(default=())


def write_run(
    record: RunRecord,
    out: Path | None = None,
    *,
    outputs_root: Path = DEFAULT_OUTPUTS,
    force: bool = False,
    viewer: ViewerSink | None = None,
    now: datetime | None = None,
    exports: Sequence[Exporter] = (),
    speed: float = DEFAULT_SPEED,
    progress: Callable[[int, int], None] | None = None,
    on_publish: Callable[[Path], None] | None = None,
) -> RunFiles:
    """Write ``record`` to ``out`` (default ``<outputs_root>/<task name>/<UTC timestamp>/``).

    ``out`` must not exist unless ``force``; ``viewer`` additionally streams the
    recording live; ``exports`` are written into the same folder (``speed``: the
    fraction of the joint limits the ``ros2`` trajectory is timed at);
    ``progress(done, total)`` counts the steps written; ``on_publish(folder)`` is called
    the moment the complete run is in place (see
    :func:`~pipeline.record.output_dir.run_directory`). Raises
    :class:`~pipeline.exceptions.OutputError` when the folder exists, is being
    written by another process, or cannot be written; nothing of the run remains then.
    """
    final = Path(out) if out is not None else default_run_dir(record.task_name, outputs_root, now)
    report = progress if progress is not None else (lambda done, total: None)
    with run_directory(final, force=force, on_publish=on_publish) as staging:
        report(0, 4)
        # The pose rows' value texts, written once for summary.json and the /plan/poses messages,
        # and let go before the recording (the writing's peak of memory).
        pose_rows = RowTable(record.json_summary["poses"])
        write_ready_summary(staging / SUMMARY_NAME, record, pose_rows)
        report(1, 4)
        write_archive(staging / MCAP_NAME, record, pose_rows)
        del pose_rows
        report(2, 4)
        exported = write_exports(record, staging, exports, speed)
        report(3, 4)
        write_recording(record, staging / RRD_NAME, viewer)
        report(4, 4)
    return RunFiles(
        folder=final,
        rrd=final / RRD_NAME,
        mcap=final / MCAP_NAME,
        summary=final / SUMMARY_NAME,
        exports=tuple(final / path.name for path in exported),
    )

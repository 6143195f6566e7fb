"""Record stage: summary.json, the MCAP archive, the rerun recording, and replay.

:func:`write_run` writes a :class:`RunRecord` as one run folder; :func:`replay_archive`
re-creates the recording from an archive; :func:`read_plan_poses` reads an
archive's pose rows.
"""

from pipeline.record.mcap_archive import read_archive, read_plan_poses, write_archive
from pipeline.record.replay import replay_archive
from pipeline.record.rerun_recording import ViewerSink
from pipeline.record.run_record import HeatMap, RunRecord
from pipeline.record.writer import RunFiles, write_run

__all__ = [
    "HeatMap",
    "RunFiles",
    "RunRecord",
    "ViewerSink",
    "read_archive",
    "read_plan_poses",
    "replay_archive",
    "write_archive",
    "write_run",
]

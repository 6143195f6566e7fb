"""Re-create a run's rerun recording from its MCAP archive alone (no re-planning)."""

from __future__ import annotations

from pathlib import Path

from pipeline.record.mcap_archive import read_archive
from pipeline.record.rerun_recording import ViewerSink, write_recording


def replay_archive(mcap_path: Path, out_rrd: Path | None = None, viewer: ViewerSink | None = None) -> Path | None:
    """Read the archive at ``mcap_path`` and record it to ``out_rrd`` and/or ``viewer``.

    The recording has the same entities and blueprint as the one written with the
    run. Returns the ``.rrd`` written (``None`` when only streaming to a viewer).
    Raises :class:`~pipeline.exceptions.InputError` for an unreadable archive and
    :class:`~pipeline.exceptions.OutputError` when ``out_rrd`` cannot be written.
    """
    return write_recording(read_archive(Path(mcap_path)), out_rrd, viewer)

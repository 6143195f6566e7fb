"""Write a study's results into its folder: table, archive and recording.

Each file is written atomically (a temporary sibling renamed into place), so an
interrupted write leaves the previous version or none; the journal, from which all
of them are made, is never touched here.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from pipeline.sweep.archive import MCAP_NAME, write_study_archive
from pipeline.sweep.outcome import VariantResult
from pipeline.sweep.recording import RRD_NAME, write_study_recording
from pipeline.sweep.results import write_table
from pipeline.sweep.study import Study


@dataclass(frozen=True)
class StudyFiles:
    """Where a study's result files are."""

    parquet: Path
    csv: Path
    mcap: Path
    rrd: Path


def write_study_files(folder: Path, study: Study, results: Sequence[VariantResult]) -> StudyFiles:
    """Write ``results.parquet``, ``results.csv``, ``study.mcap`` and ``study.rrd`` into ``folder``."""
    folder = Path(folder)
    parquet, csv = write_table(folder, study, results)
    mcap = write_study_archive(folder / MCAP_NAME, study, results)
    rrd = write_study_recording(folder / RRD_NAME, study, results)
    return StudyFiles(parquet=parquet, csv=csv, mcap=mcap, rrd=rrd)

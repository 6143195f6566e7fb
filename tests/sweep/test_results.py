"""The study's files: Parquet and CSV tables, the MCAP archive, the journal, the recording."""

from __future__ import annotations

import csv
import io
import json
import math
import os
from dataclasses import replace
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pyarrow.parquet as pq
import pytest
import rerun as rr
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from pipeline import __version__
from pipeline.exceptions import OutputError
from pipeline.record.channels import schema_bytes
from pipeline.record.json_codec import canonical_bytes
from pipeline.record.mcap_archive import JsonDecoderFactory
from pipeline.sweep.archive import (
    METADATA_NAME,
    STUDY_TOPIC,
    VARIANTS_TOPIC,
    StudyMessage,
    VariantMessage,
    archive_messages,
)
from pipeline.sweep.execute import prepare_folder, run_study
from pipeline.sweep.journal import JOURNAL_NAME, Journal
from pipeline.sweep.outcome import VariantResult
from pipeline.sweep.recording import heat_map_colors, placement_groups
from pipeline.sweep.results import METADATA_KEY
from pipeline.sweep.study import Study, load_study
from pipeline.sweep.writer import StudyFiles, write_study_files

from .conftest import write_files


@pytest.fixture(scope="module")
def planned(tmp_path_factory: pytest.TempPathFactory) -> tuple[Study, tuple[VariantResult, ...]]:
    """The small study planned in this process, with an unbounded λ_sat put into row 0."""
    folder = tmp_path_factory.mktemp("study")
    study = load_study(write_files(folder))
    run = run_study(study, prepare_folder(study, out=folder / "run"), workers=0)
    first = run.results[0]
    unbounded = replace(first, redundant_values=(math.inf,) + first.redundant_values[1:], redundant_worst=math.inf)
    return study, (unbounded,) + run.results[1:]


@pytest.fixture
def files(planned: tuple[Study, tuple[VariantResult, ...]], tmp_path: Path) -> StudyFiles:
    study, results = planned
    return write_study_files(tmp_path, study, results)


def same(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


def test_parquet_holds_every_row_exactly(planned: tuple[Study, tuple[VariantResult, ...]], files: StudyFiles) -> None:
    study, results = planned
    table = pq.read_table(files.parquet)
    assert table.column_names[:4] == ["variant", "label", "tool.offset_m", "base.x_m"]
    assert table.column_names[-1] == "key"
    rows = table.to_pylist()
    for row, result in zip(rows, results, strict=True):
        assert (row["variant"], row["key"], row["status"]) == (result.index, result.key, result.status.value)
        assert row["tool.offset_m"] == result.parameters["tool.offset_m"]
        assert row["base.x_m"] == result.parameters["base.x_m"]
        for name in ("standard_worst_lambda_sat", "plan_worst_condition_number", "redundant_worst", "seconds"):
            assert same(row[name], getattr(result, name)), name
        assert all(same(a, b) for a, b in zip(row["redundant_values"], result.redundant_values, strict=True))
    assert rows[0]["redundant_values"][0] == math.inf
    document = json.loads(table.schema.metadata[METADATA_KEY])
    assert document["fingerprint"] == study.fingerprint() and document["objective_index"] == "lambda_sat"
    # The three holes at y = -0.1, 0, 0.1 m: their span coordinates (1e-15 m).
    np.testing.assert_allclose(document["span_m"], [-0.1, 0.0, 0.1], atol=1e-15)


def test_csv_matches_parquet(files: StudyFiles) -> None:
    rows = list(csv.reader(io.StringIO(files.csv.read_text(encoding="utf-8"))))
    table = pq.read_table(files.parquet).to_pylist()
    assert rows[0] == list(table[0])
    for cells, row in zip(rows[1:], table, strict=True):
        record = dict(zip(rows[0], cells, strict=True))
        cells = record["redundant_values"].split(";")
        assert all(same(float(a), b) for a, b in zip(cells, row["redundant_values"], strict=True))
        assert same(float(record["plan_worst_lambda_sat"]), row["plan_worst_lambda_sat"])
        assert record["error"] == (row["error"] or "")
        assert record["plan_feasible"] == ("true" if row["plan_feasible"] else "false")
    assert rows[1][rows[0].index("redundant_values")].startswith("inf;")


def test_the_archive_validates_and_round_trips(
    planned: tuple[Study, tuple[VariantResult, ...]], files: StudyFiles
) -> None:
    study, results = planned
    with open(files.mcap, "rb") as stream:
        reader = make_reader(stream, validate_crcs=True, decoder_factories=[JsonDecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None
        schemas = {s.id: s for s in summary.schemas.values()}
        messages: dict[str, list[tuple[int, int, Any]]] = {STUDY_TOPIC: [], VARIANTS_TOPIC: []}
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            assert schema is not None and schema.encoding == "jsonschema" and channel.message_encoding == "json"
            jsonschema.validate(decoded, json.loads(schemas[schema.id].data))
            messages[channel.topic].append((message.log_time, message.sequence, decoded))
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    names = [schemas[c.schema_id].name for c in summary.channels.values()]
    assert names == ["pipeline.sweep.Study", "pipeline.sweep.Variant"]
    ((_, _, document),) = messages[STUDY_TOPIC]
    assert document["name"] == "small-study" and document["variant_count"] == 6
    rows = messages[VARIANTS_TOPIC]
    assert [(t, s) for t, s, _ in rows] == [(i * 1_000_000_000, i) for i in range(6)]
    # The study's task has no cell: no clearance (NaN).
    assert rows[0][2]["null_reasons"] == {
        "redundant_values/0": "inf", "redundant_worst": "inf", "plan_worst_clearance_m": "nan"
    }  # fmt: skip
    for (_, _, row), result in zip(rows, results, strict=True):
        back = VariantResult.from_json(row)
        assert back.to_json() == result.to_json()
    assert metadata[METADATA_NAME]["fingerprint"] == study.fingerprint()
    assert metadata[METADATA_NAME]["variant_count"] == "6"


def _archive_with_mcap_writer(path: Path, study: Study, results: tuple[VariantResult, ...]) -> bytes:
    """The study archive as it was written with mcap's own Writer (the reference of the bytes)."""
    document, rows = archive_messages(study, results)
    with open(path, "wb") as stream:
        writer = Writer(stream, compression=CompressionType.ZSTD, enable_data_crcs=True)
        writer.start(profile="", library=f"plan {__version__}")
        channels = {}
        for topic, model in ((STUDY_TOPIC, StudyMessage), (VARIANTS_TOPIC, VariantMessage)):
            schema = writer.register_schema(
                name=str(model.model_config["title"]), encoding="jsonschema", data=schema_bytes(model)
            )
            channels[topic] = writer.register_channel(topic=topic, message_encoding="json", schema_id=schema)
        writer.add_message(channels[STUDY_TOPIC], log_time=0, data=canonical_bytes(document), publish_time=0)
        for i, row in enumerate(rows):
            time_ns = i * 1_000_000_000
            writer.add_message(
                channels[VARIANTS_TOPIC], log_time=time_ns, data=canonical_bytes(row), publish_time=time_ns, sequence=i
            )
        writer.add_metadata(
            METADATA_NAME,
            {
                "schema_version": "1",
                "software_version": __version__,
                "study_name": study.name,
                "fingerprint": document["fingerprint"],
                "task_file_sha256": study.task_file_sha256,
                "variant_count": str(len(rows)),
            },
        )
        writer.finish()
    return path.read_bytes()


def test_the_archive_is_byte_for_byte_the_one_of_mcap_s_writer(
    planned: tuple[Study, tuple[VariantResult, ...]], files: StudyFiles, tmp_path: Path
) -> None:
    study, results = planned
    assert files.mcap.read_bytes() == _archive_with_mcap_writer(tmp_path / "reference.mcap", study, results)


def test_the_journal_cuts_a_torn_line_and_distrusts_corrupt_rows(
    planned: tuple[Study, tuple[VariantResult, ...]], tmp_path: Path
) -> None:
    study, results = planned
    folder = prepare_folder(study, out=tmp_path / "run")
    with Journal.open(folder, study.fingerprint()) as journal:
        journal.append(results[0])
    path = folder / JOURNAL_NAME
    whole = path.read_bytes()
    path.write_bytes(whole + b'{"index": 1, "ke')  # killed in the middle of a row
    with Journal.open(folder, study.fingerprint()) as journal:
        assert list(journal.rows) == [results[0].key]
        journal.append(results[1])
    lines = path.read_bytes().splitlines()
    assert len(lines) == 3 and json.loads(lines[2])["row"]["key"] == results[1].key
    path.write_bytes(whole + b'{"index": 1}\n')
    with Journal.open(folder, study.fingerprint()) as journal:  # planned again, not trusted
        assert list(journal.rows) == [results[0].key] and journal.rejected == [3]


def test_one_writer_at_a_time(planned: tuple[Study, tuple[VariantResult, ...]], tmp_path: Path) -> None:
    study, _ = planned
    folder = prepare_folder(study, out=tmp_path / "run")
    with (
        Journal.open(folder, study.fingerprint()),
        pytest.raises(OutputError, match="being written by another plan sweep"),
    ):
        Journal.open(folder, study.fingerprint())
    Journal.open(folder, study.fingerprint()).close()  # free again once closed


def test_journal_rows_are_on_disk_when_append_returns(
    planned: tuple[Study, tuple[VariantResult, ...]], tmp_path: Path
) -> None:
    study, results = planned
    folder = prepare_folder(study, out=tmp_path / "run")
    with Journal.open(folder, study.fingerprint()) as journal:
        journal.append(results[2])
        fd = os.open(folder / JOURNAL_NAME, os.O_RDONLY)  # another reader sees the row at once
        try:
            text = os.read(fd, 1 << 20)
        finally:
            os.close(fd)
    assert json.loads(text.splitlines()[1])["row"]["error"] == results[2].error


def entity_paths(path: Path) -> set[str]:
    return {chunk.entity_path for chunk in rr.chunk.RrdReader(path).stream()}


def test_the_recording_has_the_curves_and_the_heat_maps(
    planned: tuple[Study, tuple[VariantResult, ...]], files: StudyFiles
) -> None:
    _, results = planned
    paths = entity_paths(files.rrd)
    for result in results:
        expected = {
            f"/curves/v{result.index:03d}/standard",
            f"/curves/v{result.index:03d}/redundant",
            f"/plans/v{result.index:03d}",
        }
        assert expected <= paths if result.plan_feasible else not expected & paths
    for group in ("g0", "g1"):  # one heat map per tool offset
        assert {f"/placement/{group}/plan/value", f"/placement/{group}/standard/cells"} <= paths


def test_heat_map_colours() -> None:
    values = np.array([[1.0, 2.0, np.nan], [0.5, 3.0, 1.5]])
    rgb = heat_map_colors(values, 1.0, 2.0)
    assert rgb.dtype == np.uint8 and rgb.shape == (2, 3, 3)
    assert rgb[0, 0].tolist() == [68, 1, 84] and rgb[1, 0].tolist() == [68, 1, 84]  # low end, and below it
    assert rgb[0, 1].tolist() == [253, 231, 37] and rgb[1, 1].tolist() == [253, 231, 37]  # high end, and above
    assert rgb[1, 2].tolist() == [33, 145, 140]  # the middle of the scale
    assert rgb[0, 2].tolist() == [120, 120, 120]  # no value


def test_heat_map_cells_hold_the_rows_worst_values(planned: tuple[Study, tuple[VariantResult, ...]]) -> None:
    study, results = planned
    groups = placement_groups(study, results)
    assert [g.fixed for g in groups] == [{"tool.offset_m": 0.0}, {"tool.offset_m": 0.1}]
    for group in groups:
        assert group.x_m == (-0.05, 0.05, 2.0) and group.y_m == (0.0,)
        rows = [r for r in results if r.parameters["tool.offset_m"] == group.fixed["tool.offset_m"]]
        assert all(same(a, r.plan_worst) for a, r in zip(group.values["plan"][0], rows, strict=True))
        assert all(same(a, r.standard_worst) for a, r in zip(group.values["standard"][0], rows, strict=True))
        assert math.isnan(group.values["plan"][0, 2])  # the unreachable placement


def test_a_design_study_has_no_heat_map(tmp_path: Path, planned: tuple[Study, tuple[VariantResult, ...]]) -> None:
    text = "name: s\ntask: small.yaml\nvary:\n  tool:\n    offset_m: [0.0, 0.1]\n"
    study = load_study(write_files(tmp_path, text))
    assert placement_groups(study, planned[1][:2]) == []

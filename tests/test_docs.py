"""Every Python code block of docs/api.md, docs/mcap.md and docs/viewer.md runs, in order, as printed.

A block fenced ```python catalog (docs/viewer.md) needs an extra package the tests do not install.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from pipeline import plan_task, record_of, task_from_dict, write_run
from pipeline.record.run_record import RunRecord

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"^```python\n(.*?)^```", re.MULTILINE | re.DOTALL)
# The run folder docs/mcap.md opens.
MCAP_RUN = Path("outputs/drill_plate/20250102T030405.678901Z")


def python_blocks(doc: str) -> list[str]:
    blocks = BLOCK.findall((ROOT / "docs" / doc).read_text(encoding="utf-8"))
    assert blocks, f"docs/{doc} has no python code block"
    return blocks


def run_blocks(doc: str, folder: Path, monkeypatch: pytest.MonkeyPatch) -> dict[str, object]:
    shutil.copytree(ROOT / "tasks", folder / "tasks")
    monkeypatch.chdir(folder)
    namespace: dict[str, object] = {"__name__": f"docs_{doc.removesuffix('.md')}"}
    for number, block in enumerate(python_blocks(doc), start=1):
        exec(compile(block, f"docs/{doc} block {number}", "exec"), namespace)
    return namespace


def test_the_api_page_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    namespace = run_blocks("api.md", tmp_path, monkeypatch)
    out = capsys.readouterr().out
    assert "holes 13 poses; iiwa14 with offset-tilted-drill" in out
    assert "press, field 'robot': unknown robot 'iiwa15'; valid: iiwa14, iiwa7, planar3" in out
    assert re.search(r"^p0: β [+-]\d\.\d{3} rad, λ_sat \d+\.\d\d, joints \[", out, re.MULTILINE)
    assert (tmp_path / "runs" / "press" / "summary.json").is_file()
    assert namespace["record"].task_name == "press"  # type: ignore[attr-defined]


@pytest.fixture(scope="module")
def drill_plate() -> RunRecord:
    """The run docs/mcap.md and docs/viewer.md open: two drill holes, β every 30°, not refined."""
    task = task_from_dict({
        "name": "drill_plate", "robot": "iiwa14",
        "redundancy": {"parameterisation": "swivel", "step_deg": 30},
        "objective": {"maximise": "lambda_sat"},
        "limits": {"max_parameter_step_deg": 60, "max_joint_step_deg": 60},
        "poses": [{"name": f"h{k}", "position_m": [0.5, 0.05 * k, 0.4], "approach": [0, 0, -1], "kind": "drill",
                   "wrench": {"force_n": [0, 0, 40], "frame": "tcp"}} for k in range(2)],
    })  # fmt: skip
    return record_of(plan_task(task, refine=False))


def test_the_mcap_page_runs(
    drill_plate: RunRecord, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    write_run(drill_plate, out=tmp_path / MCAP_RUN)
    run_blocks("mcap.md", tmp_path, monkeypatch)
    out = capsys.readouterr().out
    assert re.search(r"^0 h0 \d+\.\d+ \[", out, re.MULTILINE)
    assert drill_plate.heatmap is not None
    plan_cells = drill_plate.heatmap.values[
        [0, 1], drill_plate.heatmap.path_parameter_index, drill_plate.heatmap.path_branch
    ]
    assert f"lambda_sat (2, 12, 8) plan's cells: {plan_cells}" in out


def test_the_viewer_page_runs(
    drill_plate: RunRecord, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    write_run(drill_plate, out=tmp_path / MCAP_RUN)
    run_blocks("viewer.md", tmp_path, monkeypatch)
    out = capsys.readouterr().out
    assert re.search(r"^\[\(0, \d+\.\d+\), \(1, \d+\.\d+\)\]$", out, re.MULTILINE)
    assert "**Heat map of λ_sat** per IK branch (one tab each)." in out
    assert "['β (deg)', 'pose', 'branch'] [12, 2, 8]" in out

"""Fuzzed task files through load → sample → plan, and safe YAML parsing.

The only acceptable outcomes of a task file are a plan with sound outputs, the
project's InputError with a well-formed message, or an infeasibility (see
``outcomes.py``). CI runs about 200 documents here; ``scripts/fuzz_tasks.py`` runs
10,000 and more.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pipeline.exceptions import InputError
from pipeline.tasks.files import MAX_BYTES
from pipeline.tasks.safe_yaml import MAX_DEPTH, MAX_NODES
from pipeline.tasks.task import load_task

from .conftest import SMALL_TASK, clean_error, complete_run_problems, invoke, run_plan
from .outcomes import run_task_file
from .strategies import (
    KINDS,
    MUTATIONS,
    FuzzedDocument,
    dump,
    fuzzed_documents,
    laughs,
    task_documents,
)

# Derandomised: CI draws the same documents every run (the script explores with seeds).
FUZZ = settings(
    database=None, deadline=None, derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)  # fmt: skip


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A scratch folder shared by the examples of this module."""
    return tmp_path_factory.mktemp("fuzz")


def _marker(folder: Path) -> Path:
    return folder / "tag-code-ran"


@settings(FUZZ, max_examples=40)
@given(doc=task_documents())
def test_valid_documents_load_and_then_plan_or_stop_cleanly(folder: Path, doc: dict[str, object]) -> None:
    path = folder / "valid.yaml"
    path.write_text(dump(doc))
    outcome = run_task_file(path)
    # A valid document must load: the loader and these strategies agree on the format.
    assert outcome.kind in ("planned", "infeasible", "unreachable"), outcome.detail


@pytest.mark.parametrize("mutation", MUTATIONS)
def test_mutated_documents_plan_or_fail_cleanly(folder: Path, mutation: str) -> None:
    marker = _marker(folder)

    @settings(FUZZ, max_examples=10)
    @given(document=fuzzed_documents(mutation, marker))
    def check(document: FuzzedDocument) -> None:
        path = folder / f"{mutation}.yaml"
        path.write_bytes(document.data)
        outcome = run_task_file(path)
        assert outcome.accepted, f"{document.data[:600]!r}\n{outcome.detail}"
        assert not marker.exists(), "a tag in a task file ran code"

    check()


# Where the code-running tags of the CLI examples would leave their mark (strategies are
# built before fixtures exist, so this is a fixed path).
CLI_MARKER = Path(tempfile.gettempdir()) / f"plan-reliability-cli-marker-{os.getpid()}"


@settings(FUZZ, max_examples=12)
@given(document=st.sampled_from(KINDS).flatmap(lambda kind: fuzzed_documents(kind, CLI_MARKER)))
def test_the_cli_agrees_with_the_in_process_outcome(folder: Path, document: FuzzedDocument) -> None:
    path = folder / "cli.yaml"
    path.write_bytes(document.data)
    outcome = run_task_file(path)
    out = folder / f"run-{time.monotonic_ns()}"
    result = invoke(["run", str(path), "--out", str(out), "--quiet"])
    assert not CLI_MARKER.exists(), "a tag in a task file ran code"
    expected = {"planned": 0, "infeasible": 3, "input_error": 2, "unreachable": 2}[outcome.kind]
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    if expected == 0:
        assert result.exit_code == 0, result.stderr
        assert complete_run_problems(out) == []
    else:
        assert clean_error(result.exit_code, result.stderr, expected) == []
        assert outcome.detail.splitlines()[0] in result.stderr  # the same message, unwrapped
        assert not out.exists()


# -- safe parsing ------------------------------------------------------------------------

_CODE_TAGS = (
    "!!python/object/apply:os.system",
    "!!python/object/apply:subprocess.check_call",
    "!!python/object/new:os.system",
    "!!python/object/apply:builtins.open",
)


def _tag_document(tag: str, marker: Path) -> str:
    argument = f'[["touch", "{marker}"]]' if "subprocess" in tag else f'["{marker}", "w"]' if "open" in tag \
        else f'["touch {marker}"]'  # fmt: skip
    return SMALL_TASK.replace("name: small\n", f"name: small\nrobot_hint: {tag} {argument}\n", 1)


@pytest.mark.parametrize("tag", _CODE_TAGS)
def test_code_running_tags_are_rejected_and_never_run(tmp_path: Path, tag: str) -> None:
    marker = tmp_path / "ran"
    text = _tag_document(tag, marker)
    # The payload is live: PyYAML's unsafe loader runs it and creates the marker.
    yaml.unsafe_load(text)
    assert marker.exists()
    marker.unlink()
    path = tmp_path / "evil.yaml"
    path.write_text(text)
    with pytest.raises(InputError, match=r"Python object tags \(!!python/object/.*\) are not allowed") as caught:
        load_task(path)
    assert str(caught.value).startswith(f"{path}:2: ")
    assert (caught.value.file, caught.value.line) == (str(path), 2)
    assert not marker.exists()


def test_the_cli_rejects_a_code_running_tag_with_exit_2(tmp_path: Path) -> None:
    marker = tmp_path / "ran"
    path = tmp_path / "evil.yaml"
    path.write_text(_tag_document("!!python/object/apply:os.system", marker))
    result = run_plan(["run", str(path), "--out", str(tmp_path / "run"), "--quiet"])
    assert clean_error(result.returncode, result.stderr) == []
    assert f"{path}:2: Python object tags (!!python/object/apply:os.system) are not allowed" in result.stderr
    assert not marker.exists() and not (tmp_path / "run").exists()


@pytest.mark.parametrize(
    ("payload", "message"),
    [
        ("!!python/name:os.system", r"Python object tags \(!!python/name:os.system\)"),
        ("!!python/module:os", r"Python object tags \(!!python/module:os\)"),
        ("!<tag:yaml.org,2002:python/object/apply:os.system> [ls]", r"Python object tags \(!!python/object/apply"),
        ("!!binary aGVsbG8=", r"the tag !!binary is not supported"),
        ("!!timestamp 2001-12-14", r"the tag !!timestamp is not supported"),
        ("!!set {a, b}", r"the tag !!set is not supported"),
        ("!custom value", r"the tag !custom is not supported"),
    ],
)
def test_object_and_foreign_tags_are_input_errors_on_their_line(tmp_path: Path, payload: str, message: str) -> None:
    path = tmp_path / "tagged.yaml"
    path.write_text(SMALL_TASK.replace("  step_deg: 30\n", f"  step_deg: {payload}\n"))
    with pytest.raises(InputError, match=message) as caught:
        load_task(path)
    assert caught.value.line == 9  # the line of step_deg in SMALL_TASK


def test_a_tag_directive_cannot_smuggle_a_python_tag(tmp_path: Path) -> None:
    path = tmp_path / "directive.yaml"
    body = SMALL_TASK.replace("step_deg: 30", "step_deg: !py!name:os.system")
    path.write_text("%TAG !py! tag:yaml.org,2002:python/\n---\n" + body)
    with pytest.raises(InputError, match=r"Python object tags \(!!python/name:os.system\)") as caught:
        load_task(path)
    assert caught.value.line == 11


def test_billion_laughs_stops_at_the_node_limit_quickly(tmp_path: Path) -> None:
    path = tmp_path / "laughs.yaml"
    path.write_text(laughs(9) + SMALL_TASK.replace("name: small", "name: *l9"))  # 10^10 values if expanded
    start = time.perf_counter()
    with pytest.raises(InputError, match=f"expands to more than {MAX_NODES} values through aliases") as caught:
        load_task(path)
    assert time.perf_counter() - start < 10.0  # bounded work: about 1 s here
    # The anchors themselves are top-level values: l0 … l4 (lines 1-5) hold about 123,000
    # values, and l5 (line 6, 1.1 million) crosses the limit at its first alias.
    assert caught.value.line == 6


def test_recursive_and_undefined_aliases_are_input_errors(tmp_path: Path) -> None:
    path = tmp_path / "alias.yaml"
    path.write_text(SMALL_TASK.replace("  step_deg: 30\n", "  step_deg: &r [0.5, *r]\n"))
    with pytest.raises(InputError, match="recursive alias"):
        load_task(path)
    path.write_text(SMALL_TASK.replace("  step_deg: 30\n", "  step_deg: *nowhere\n"))
    with pytest.raises(InputError, match="malformed YAML: found undefined alias") as caught:
        load_task(path)
    assert caught.value.line == 9


def test_size_and_depth_limits_are_input_errors(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    path.write_text(SMALL_TASK + "#" * MAX_BYTES + "\n")
    with pytest.raises(InputError, match=f"larger than the limit of {MAX_BYTES} bytes") as caught:
        load_task(path)
    assert caught.value.file == str(path)
    # The root mapping, the redundancy mapping, k lists and the scalar: k + 3 levels.
    for brackets, fits in ((MAX_DEPTH - 2, False), (MAX_DEPTH - 3, True)):
        deep = "[" * brackets + "1" + "]" * brackets
        path.write_text(SMALL_TASK.replace("  step_deg: 30\n", f"  step_deg: {deep}\n"))
        expected = (
            "field 'redundancy.step_deg': must be a number" if fits else f"9: nested more than {MAX_DEPTH} levels"
        )
        with pytest.raises(InputError, match=expected):
            load_task(path)


@pytest.mark.parametrize(("raw", "line"), [(b"\x00", 9), (b"\x1b[31m", 9), (b"\xff", 9)])
def test_control_characters_and_invalid_utf8_are_input_errors(tmp_path: Path, raw: bytes, line: int) -> None:
    path = tmp_path / "bytes.yaml"
    path.write_bytes(SMALL_TASK.encode().replace(b"  step_deg: 30\n", b"  step_deg: 3" + raw + b"0\n"))
    with pytest.raises(InputError, match=r"control character|not valid UTF-8") as caught:
        load_task(path)
    assert (caught.value.file, caught.value.line) == (str(path), line)


@pytest.mark.parametrize(
    "tcp", ["{offset_m: -1.7976931348623157e308, tilt_deg: 9.6, length_m: 0.1}",
            "{position_m: [0.0, 1.0e200, 0.1], quaternion_wxyz: [1.0, 0.0, 0.0, 0.0]}"],
)  # fmt: skip
def test_a_tcp_beyond_any_tool_is_an_input_error_not_an_overflow(tmp_path: Path, tcp: str) -> None:
    # Found by scripts/fuzz_tasks.py: such an offset overflowed the Jacobians and the
    # eigenvalue solver raised LinAlgError (a traceback).
    path = tmp_path / "far.yaml"
    path.write_text(SMALL_TASK.replace("  tcp: {position_m: [0.0, 0.0, 0.1], quaternion_wxyz: [1.0, 0.0, 0.0, 0.0]}",
                                       f"  tcp: {tcp}"))  # fmt: skip
    expected = r"field 'tool.tcp': the TCP is 1(\.\d+)?e\+(308|200) m from the flange"
    with pytest.raises(InputError, match=expected) as caught:
        load_task(path)
    assert caught.value.line == 6
    assert run_task_file(path).kind == "input_error"


def test_a_huge_finite_force_plans_or_fails_cleanly(tmp_path: Path) -> None:
    # Found by scripts/fuzz_tasks.py: 1.8e308 N overflowed the norm of the force, the
    # default stiffness direction became zero and the stiffness index raised ValueError.
    path = tmp_path / "huge.yaml"
    path.write_text(SMALL_TASK.replace("force_n: [0.0, 0.0, -40.0]", "force_n: [1.7976931348623157e308, 0.0, 0.0]"))
    outcome = run_task_file(path)
    assert outcome.accepted, outcome.detail

"""Run a task file through the pipeline as ``plan run`` does and classify what happened.

:func:`run_task_file` calls the same functions, in the same order, as the ``run``
command of :mod:`pipeline.cli.app` (load, serial-arm check, sample and plan, infeasibility,
run record), then builds the summary and every archive message without writing
files. The only acceptable outcomes (:data:`ACCEPTED`) are a plan whose outputs pass
:func:`record_problems`, the project's :class:`~pipeline.exceptions.InputError` whose
message passes :func:`input_error_problems`, or an infeasibility. Anything else is a
failure (:data:`FAILURES`) carrying the traceback or the list of problems.
"""

from __future__ import annotations

import math
import traceback
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pipeline.exceptions import InfeasiblePlanError, InputError, UnreachablePoseError
from pipeline.planning.task_infeasible import raise_if_infeasible
from pipeline.planning.task_plan import plan_task, raise_if_collision_blocked, require_serial_arm
from pipeline.record.assemble import record_of
from pipeline.record.channels import CHANNELS_BY_TOPIC
from pipeline.record.messages import encoded_messages
from pipeline.record.run_record import RunRecord
from pipeline.record.summary import normalised_summary
from pipeline.robots import get_robot
from pipeline.sampling.sampler import SINGULAR_CONDITION_NUMBER
from pipeline.tasks.safe_yaml import load_yaml
from pipeline.tasks.task import load_task

ACCEPTED = frozenset({"planned", "infeasible", "input_error", "unreachable"})
# The failures: an exception that is not the project's, an error message without its
# location, outputs that do not fit their models or hold an unexplained NaN.
FAILURES = ("traceback", "bad_message", "bad_output")
NULL_REASONS = "null_reasons"

# Pose-row indices and the null reasons each may carry in a planned pose: λ_sat is
# unbounded when no joint saturates along the wrench, the condition number infinite
# at an exact singularity, the stiffness infinite along a direction the arm cannot
# yield in, the deflection (µm) infinite under a wrench near the float range (1e308 N);
# "nan" only where the robot has no identified joint stiffness.
_POSE_REASONS = {
    "lambda_sat": {"inf"},
    "condition_number": {"inf"},
    "stiffness_n_per_m": {"inf"},
    "deflection_um": {"inf"},
}
_NO_STIFFNESS_REASONS = {"stiffness_n_per_m": {"nan"}, "deflection_um": {"nan"}}
_FEASIBLE_SERIES = ("refined", "grid_optimum", "per_pose_grid_best")  # finite or +inf at every pose
_OPTIONAL_SERIES = ("standard", "best_constant")  # may be wholly infeasible (all nan)


@dataclass(frozen=True)
class Outcome:
    """What one task file gave: ``kind`` and the message, traceback or problems."""

    kind: str
    detail: str = ""
    warnings: tuple[str, ...] = field(default=())

    @property
    def accepted(self) -> bool:
        """True for a plan, an infeasibility or a well-formed input error."""
        return self.kind in ACCEPTED


def plan_record(path: Path) -> RunRecord:
    """The run record of the task file at ``path``, exactly as ``plan run`` computes it.

    Raises what the pipeline raises (the CLI maps :class:`~pipeline.exceptions.PlanError`).
    """
    task = load_task(path)
    require_serial_arm(task)
    planned = plan_task(task)
    raise_if_collision_blocked(planned)
    raise_if_infeasible(planned)
    return record_of(planned)


def run_task_file(path: Path) -> Outcome:
    """Load, sample, plan and record the task file at ``path``; classify the result."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            record = plan_record(path)
        except InfeasiblePlanError as error:
            outcome = _infeasible(error)
        except InputError as error:
            problems = input_error_problems(error, path)
            kind = "unreachable" if isinstance(error, UnreachablePoseError) else "input_error"
            outcome = Outcome(kind, str(error)) if not problems else Outcome("bad_message", "\n".join(problems))
        except Exception:
            outcome = Outcome("traceback", traceback.format_exc())
        else:
            problems = record_problems(record)
            outcome = Outcome("planned") if not problems else Outcome("bad_output", "\n".join(problems))
    seen = tuple(sorted({f"{w.category.__name__}: {w.message}" for w in caught}))
    return Outcome(outcome.kind, outcome.detail, seen)


def _infeasible(error: InfeasiblePlanError) -> Outcome:
    text = str(error)
    if not text.strip() or error.exit_code != 3:
        return Outcome("bad_message", f"infeasibility without an explanation or exit code 3: {text!r}")
    return Outcome("infeasible", text)


def input_error_problems(error: InputError, path: Path) -> list[str]:
    """What is wrong with ``error``'s location and message for the task file at ``path``.

    The message must start with ``file:line`` (or ``file``), name the pose and field
    it carries, and have a line within the file; an error raised after the file parsed
    (about its content) must give a line, and a field unless the document is not a
    mapping at all.
    """
    text, problems = str(error), []
    if error.file != str(path):
        problems.append(f"error names file {error.file!r}, not {str(path)!r}")
    where = f"{path}:{error.line}" if error.line is not None else str(path)
    if not text.startswith(where):
        problems.append(f"message does not start with {where!r}")
    if error.pose is not None and f"pose {error.pose!r}" not in text:
        problems.append(f"message does not name pose {error.pose!r}")
    if error.field is not None and f"field {error.field!r}" not in text:
        problems.append(f"message does not name field {error.field!r}")
    if not error.message.strip():
        problems.append("empty message")
    raw = path.read_bytes()
    lines = raw.count(b"\n") + 1
    if error.line is not None and not 1 <= error.line <= lines:
        problems.append(f"line {error.line} outside the file ({lines} lines)")
    if not _raised_in_parser(error) and (error.line is None or (error.field is None and _parses_as_mapping(raw))):
        problems.append("an error about the task's content without line or field")
    if problems:
        problems.append(f"the error was {type(error).__name__}: {text}")
    return problems


def _raised_in_parser(error: InputError) -> bool:
    """True when ``error`` comes from reading or parsing the file (pipeline.tasks.files, pipeline.tasks.safe_yaml),
    where a field does not exist yet and a line not always (a file too large)."""
    readers = {"safe_yaml.py", "files.py"}
    return any(Path(frame.filename).name in readers for frame in traceback.extract_tb(error.__traceback__))


def _parses_as_mapping(raw: bytes) -> bool:
    try:
        return isinstance(load_yaml(raw).data, dict)
    except InputError:
        return False


def _nulls(value: Any, here: str = "") -> list[str]:
    """Paths of nulls below ``value`` that are not inside a nested object."""
    if value is None:
        return [here]
    if isinstance(value, list):
        return [p for i, item in enumerate(value) for p in _nulls(item, f"{here}/{i}" if here else str(i))]
    return []


def _reasons(obj: dict[str, Any]) -> dict[str, str]:
    reasons: dict[str, str] = obj.get(NULL_REASONS, {})
    return reasons


def record_problems(record: RunRecord) -> list[str]:
    """Everything wrong with a feasible run's outputs (empty when they are sound).

    The summary and every archive message must fit their models; in pose rows and
    baselines a null must carry a reason, and the reason must be one that index can
    have in a feasible plan (see ``_POSE_REASONS``); a pose whose condition number
    exceeds the singular threshold must be flagged ``singular``.
    """
    try:
        summary = normalised_summary(record.summary)
        for topic, _, data in encoded_messages(record):
            CHANNELS_BY_TOPIC[topic].model.model_validate_json(data)
    except ValueError as error:
        return [f"outputs do not fit their models: {error}"]
    problems: list[str] = []
    stiff = get_robot(record.robot_name).joint_stiffness_nm_per_rad is not None
    objective = str(summary["objective"]["index"])
    for row in summary["poses"]:
        reasons = _reasons(row)
        for key, value in row.items():
            for path in _nulls(value, key):
                if path not in reasons and key != "saturating_joint":
                    problems.append(f"pose {row['name']}: {path} is null without a reason")
        for key, allowed in _POSE_REASONS.items():
            permitted = allowed | (set() if stiff or key == objective else _NO_STIFFNESS_REASONS.get(key, set()))
            if key in reasons and reasons[key] not in permitted:
                problems.append(f"pose {row['name']}: {key} is {reasons[key]} in a feasible plan")
        condition = row["condition_number"]
        singular_value = reasons.get("condition_number") == "inf" or (
            condition is not None and condition > SINGULAR_CONDITION_NUMBER
        )
        if singular_value and not row["singular"][0]:
            problems.append(f"pose {row['name']}: condition number {condition} but not flagged singular")
    baselines = summary["baselines"]
    for name in (*_FEASIBLE_SERIES, *_OPTIONAL_SERIES):
        problems += _series_problems(name, baselines[name])
    gains = baselines["gain_percent"]
    for name, gain in gains.items():
        if name == NULL_REASONS or gain is not None:
            continue
        if name not in _reasons(gains):
            problems.append(f"gain_percent {name} is null without a reason")
        elif _finite_positive(baselines[name]["worst"]) and _finite_positive(baselines["refined"]["worst"]):
            problems.append(f"gain_percent {name} is null though both worst values are finite and positive")
    return problems


def _finite_positive(value: float | None) -> bool:
    return value is not None and math.isfinite(value) and value > 0


def _series_problems(name: str, series: dict[str, Any]) -> list[str]:
    reasons = _reasons(series)
    problems = [f"baseline {name}: {p} is null without a reason"
                for key in ("worst", "values") for p in _nulls(series[key], key) if p not in reasons]  # fmt: skip
    kinds = {reason for path, reason in reasons.items() if path.startswith("values/")}
    wholly_infeasible = name in _OPTIONAL_SERIES and kinds == {"nan"} and len(reasons) == len(series["values"]) + 1
    if not wholly_infeasible and kinds - {"inf"}:
        problems.append(f"baseline {name}: values with reasons {sorted(kinds)} in a feasible plan")
    return problems

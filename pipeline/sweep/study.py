"""The study file: which base task to plan and which parameters to vary.

A study is one YAML document (format: ``docs/sweep.md``)::

    name: design
    task: holes.yaml                # the base task, relative to the study file
    max_variants: 100               # optional limit on the variant count
    redundancy: {step_deg: 10}      # optional: a coarser grid than the base task's
    vary:
      robot: [iiwa14, iiwa7]
      tool:
        offset_m: [0.0, 0.05, 0.10]
        tilt_deg: {start: 0, stop: 20, count: 2}
        length_m: [0.20]
        mass_kg: [5.0]
        com_m: [[0.0, 0.02, 0.08]]
      base:
        x_m: {start: -0.1, stop: 0.1, step: 0.05}
        y_m: [0.0]
        z_m: [0.0]
        yaw_deg: [0, 45]

A numeric axis is a list of values or a range ``{start, stop, count}`` (``count``
values, both ends included) or ``{start, stop, step}`` (``stop - start`` a whole
number of steps). The study is the Cartesian product of every given axis, in the
order of :data:`AXIS_ORDER`, the last varying fastest. Degrees stay degrees here
(``tilt_deg``, ``yaw_deg``): they are what people read in the results table; the
variants convert them.

:func:`load_study` validates the file and its base task and returns a
:class:`Study`. Every problem raises :class:`~pipeline.exceptions.InputError` naming
the study file, the line and the field path, e.g.
``tasks/studies/design.yaml:12, field 'vary.tool.tilt_deg[1]': must be a number``;
problems in the base task name the base task file.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TypeVar

from pydantic import (
    ValidationError,
)

from pipeline.exceptions import InputError, UnknownNameError
from pipeline.record.json_codec import canonical_bytes
from pipeline.robots import ROBOTS
from pipeline.robots.model import SerialArm
from pipeline.sweep.study_documents import MAX_VARIANTS, STEP_TOLERANCE, RangeModel, StudyDocument
from pipeline.tasks.files import read_limited
from pipeline.tasks.locate import Locator, ProblemsError, field_path
from pipeline.tasks.safe_yaml import YamlDocument, YamlPath, YamlValue, load_yaml
from pipeline.tasks.task import ObjectiveKind, Task, parse_task

# Every parameter a study can vary, in the order of the Cartesian product.
AXIS_ORDER = (
    "robot",
    "tool.offset_m",
    "tool.tilt_deg",
    "tool.length_m",
    "tool.mass_kg",
    "tool.com_m",
    "base.x_m",
    "base.y_m",
    "base.z_m",
    "base.yaw_deg",
)
TCP_DESIGN_AXES = ("tool.offset_m", "tool.tilt_deg", "tool.length_m")
# Allowed values of the numeric axes (inclusive), as typed in the study file.
_BOUNDS = {
    "tool.tilt_deg": (-90.0, 90.0),
    "tool.length_m": (0.0, math.inf),
    "tool.mass_kg": (0.0, math.inf),
    "base.yaw_deg": (-360.0, 360.0),
}

ParameterValue = float | str | tuple[float, float, float]


@dataclass(frozen=True)
class TcpDesign:
    """The base task's TCP as seed 001 Fig. 7 design parameters (m, rad)."""

    offset_m: float
    tilt_rad: float
    length_m: float


@dataclass(frozen=True)
class Axis:
    """One varied parameter and its values, in study units (``_deg`` keys in degrees)."""

    name: str
    values: tuple[ParameterValue, ...]
    line: int | None


@dataclass(frozen=True)
class Study:
    """A validated study: the base task (grid override applied) and the axes to vary.

    ``text`` and ``task_text`` are the study and base task files as read; the study
    folder keeps copies. ``tcp_design`` is the base task's TCP when it is given by
    design parameters (or the bare flange, design (0, 0, 0)), else ``None``.
    """

    name: str
    source: str
    text: bytes
    task: Task
    task_text: bytes
    task_file_sha256: str
    tcp_design: TcpDesign | None
    axes: tuple[Axis, ...]
    max_variants: int
    redundancy_override_deg: dict[str, float]  # written as "grid_override_deg" (fingerprint, keys, archive)

    @property
    def variant_count(self) -> int:
        """How many variants the Cartesian product has."""
        return math.prod(len(axis.values) for axis in self.axes)

    def axis(self, name: str) -> Axis | None:
        """The axis called ``name``, or ``None`` when the study does not vary it."""
        return next((axis for axis in self.axes if axis.name == name), None)

    def fingerprint(self) -> str:
        """SHA-256 (hex) of what decides the variants and their results: the name, the
        base task file, the grid override and every axis value."""
        axes = [{"name": a.name, "values": [parameter_json(v) for v in a.values]} for a in self.axes]
        document = {
            "name": self.name,
            "task_file_sha256": self.task_file_sha256,
            "grid_override_deg": self.redundancy_override_deg,
            "axes": axes,
        }
        return hashlib.sha256(canonical_bytes(document)).hexdigest()


_T = TypeVar("_T")


class StudyValidationError(ProblemsError):
    """Several problems in one study file."""


def load_study(path: str | Path) -> Study:
    """Read and validate the study file at ``path`` and its base task (see the module doc)."""
    raw = read_limited(path)
    return _StudyBuilder(load_yaml(raw, str(path)), raw, Path(path)).build()


class _StudyBuilder:
    """Validates a study document and resolves its base task."""

    def __init__(self, document: YamlDocument, raw: bytes, path: Path) -> None:
        self.doc = document
        self.raw = raw
        self.path = path
        self.locate = Locator(document)  # a study has no poses list: its errors name no pose
        self.error = self.locate.error

    def build(self) -> Study:
        """The :class:`Study` of the document; raises :class:`InputError` on any problem."""
        if not isinstance(self.doc.data, dict):
            raise self.error("the top level must be a mapping of study fields (name, task, vary, ...)", ())
        try:
            model = StudyDocument.model_validate(self.doc.data)
        except ValidationError as failure:
            found = sorted(
                (self.locate.problem(e) for e in failure.errors(include_url=False)), key=lambda p: p.line or 0
            )
            raise (found[0] if len(found) == 1 else StudyValidationError(found)) from None
        # Every check below that fails adds to ``problems``; they are raised together, as
        # the schema's problems are, and a check that needs what a failed one would give is skipped.
        problems: list[InputError] = []
        override: dict[str, float] | None = None
        axes = self._collect(problems, lambda: self._axes(model))
        if axes is not None and not axes:
            problems.append(
                self.error("give at least one parameter to vary (robot, tool or base)", ("vary",), key=True)
            )
        loaded = self._collect(problems, lambda: self._base_task(model))
        if loaded is not None:
            task, task_raw, task_doc = loaded
            override = self._collect(problems, lambda: self._redundancy_override(model, task))
            design = _tcp_design(task_doc)
            if axes:
                self._collect(problems, lambda: self._check_design(axes, design))
            self._collect(problems, lambda: self._check_robots(model, task))
        if problems:
            problems.sort(key=lambda p: (p.file != self.doc.source, p.line or 0))
            raise problems[0] if len(problems) == 1 else StudyValidationError(problems)
        if loaded is None or axes is None or override is None:
            raise RuntimeError("a study stage failed without a problem")  # cannot happen: each failure is a problem
        task = loaded[0]
        if override:
            task = replace(
                task,
                redundancy=replace(
                    task.redundancy,
                    step_rad=math.radians(override.get("step_deg", math.degrees(task.redundancy.step_rad))),
                    tool_rotation_step_rad=math.radians(
                        override.get("tool_rotation_step_deg", math.degrees(task.redundancy.tool_rotation_step_rad))
                    ),
                ),
            )
        study = Study(
            name=model.name,
            source=self.doc.source,
            text=self.raw,
            task=task,
            task_text=task_raw,
            task_file_sha256=hashlib.sha256(task_raw).hexdigest(),
            tcp_design=design,
            axes=axes,
            max_variants=model.max_variants,
            redundancy_override_deg=override,
        )
        if study.variant_count > model.max_variants:
            sizes = " × ".join(str(len(a.values)) for a in axes)
            raise self.error(
                f"the study has {study.variant_count} variants ({sizes}), more than max_variants = "
                f"{model.max_variants}: use fewer values or raise max_variants (at most {MAX_VARIANTS})",
                ("vary",),
                key=True,
            )
        return study

    @staticmethod
    def _collect(problems: list[InputError], check: Callable[[], _T]) -> _T | None:
        """``check()``, or ``None`` with its :class:`InputError` (each of a
        :class:`StudyValidationError`) added to ``problems``."""
        try:
            return check()
        except StudyValidationError as error:
            problems.extend(error.problems)
        except InputError as error:
            problems.append(error)
        return None

    def _base_task(self, model: StudyDocument) -> tuple[Task, bytes, YamlDocument]:
        """The base task, its bytes and its YAML document; :class:`InputError` naming the
        study's ``task`` field or the base task file."""
        task_path = self.path.parent / model.task
        if not task_path.is_file():
            raise self.error(f"no base task file at {task_path}", ("task",))
        task_raw = read_limited(task_path)
        task_doc = load_yaml(task_raw, str(task_path))
        task = parse_task(task_raw.decode("utf-8-sig"), str(task_path))
        if not isinstance(task.robot, SerialArm):
            message = f"the base task's robot {task.robot.name} is not a 7-DOF arm: a study varies SRS arms"
            raise self.error(message, ("task",))
        return task, task_raw, task_doc

    def _redundancy_override(self, model: StudyDocument, task: Task) -> dict[str, float]:
        spec = model.redundancy
        if spec is None:
            return {}
        pairs = (("step_deg", spec.step_deg), ("tool_rotation_step_deg", spec.tool_rotation_step_deg))
        given = {key: value for key, value in pairs if value is not None}
        if not given:
            raise self.error("give step_deg and/or tool_rotation_step_deg", ("redundancy",), key=True)
        step = given.get("step_deg")
        if step is not None and abs(360.0 / step - round(360.0 / step)) > STEP_TOLERANCE * 360.0 / step:
            raise self.error(f"step_deg = {step} does not divide 360", ("redundancy", "step_deg"))
        if "tool_rotation_step_deg" in given and task.redundancy.tool_rotation_step_rad <= 0:
            raise self.error(
                "the base task samples no tool rotation (it has no tool_rotation grid)",
                ("redundancy", "tool_rotation_step_deg"),
            )
        return given

    def _numbers(self, spec: list[float] | RangeModel, path: YamlPath) -> tuple[float, ...]:
        values = spec.values() if isinstance(spec, RangeModel) else tuple(float(v) for v in spec)
        low, high = _BOUNDS.get(field_path(path[1:]), (-math.inf, math.inf))
        for i, value in enumerate(values):
            if not low <= value <= high:
                where = path + ((i,) if not isinstance(spec, RangeModel) else ("start" if value < low else "stop",))
                raise self.error(f"{value:g} is outside the allowed range [{low:g}, {high:g}]", where)
        return values

    def _axes(self, model: StudyDocument) -> tuple[Axis, ...]:
        vary = model.vary
        found: dict[str, tuple[ParameterValue, ...]] = {}
        if vary.robot is not None:
            found["robot"] = tuple(vary.robot)
        for group, spec in (("tool", vary.tool), ("base", vary.base)):
            if spec is None:
                continue
            for key in type(spec).model_fields:
                value = getattr(spec, key)
                if value is None:
                    continue
                path: YamlPath = ("vary", group, key)
                if key == "com_m":
                    found[f"{group}.{key}"] = tuple((float(c[0]), float(c[1]), float(c[2])) for c in value)
                else:
                    found[f"{group}.{key}"] = self._numbers(value, path)
        axes = []
        for name in AXIS_ORDER:
            if name not in found:
                continue
            path = ("vary",) + tuple(name.split("."))
            values = found[name]
            seen: dict[ParameterValue, int] = {}
            for i, value in enumerate(values):  # ranges are strictly increasing: repeats are list items
                if value in seen:
                    raise self.error(f"{value!r} is given twice (also as item {seen[value]})", path + (i,))
                seen[value] = i
            axes.append(Axis(name=name, values=values, line=self.doc.line_of(path, key=True)))
        return tuple(axes)

    def _check_design(self, axes: tuple[Axis, ...], design: TcpDesign | None) -> None:
        given = {a.name for a in axes} & set(TCP_DESIGN_AXES)
        if design is None and given and given != set(TCP_DESIGN_AXES):
            missing = ", ".join(n.split(".")[1] for n in TCP_DESIGN_AXES if n not in given)
            raise self.error(
                f"the base task's TCP is a position and orientation, not offset_m/tilt_deg/length_m, so the "
                f"study must give all three design parameters (missing: {missing})",
                ("vary", "tool"),
                key=True,
            )

    def _check_robots(self, model: StudyDocument, task: Task) -> None:
        names = model.vary.robot or []
        objective = task.objective
        needs_stiffness = objective.kind is ObjectiveKind.STIFFNESS or objective.stiffness_min_n_per_m is not None
        for i, name in enumerate(names):
            path: YamlPath = ("vary", "robot", i)
            robot = ROBOTS.get(name)
            if robot is None:
                raise UnknownNameError(
                    "robot",
                    name,
                    sorted(ROBOTS),
                    file=self.doc.source,
                    line=self.doc.line_of(path),
                    field=field_path(path),
                )
            if all(m.name != task.masses.name for m in robot.mass_sets):
                valid = ", ".join(m.name for m in robot.mass_sets)
                message = f"{name} has no mass set {task.masses.name!r} (the base task's); it has: {valid}"
                raise self.error(message, path)
            if needs_stiffness and robot.joint_stiffness_nm_per_rad is None:
                raise self.error(
                    f"{name} has no identified joint stiffness, and the base task's objective needs it", path
                )


def _tcp_design(document: YamlDocument) -> TcpDesign | None:
    """The base task's TCP design parameters, from its validated document."""
    tool = document.value_at(("tool",))
    if tool is None:
        return TcpDesign(0.0, 0.0, 0.0)
    tcp = document.value_at(("tool", "tcp"))
    if not isinstance(tcp, dict) or "offset_m" not in tcp:
        return None
    offset, tilt, length = (_number(tcp[key]) for key in ("offset_m", "tilt_deg", "length_m"))
    return TcpDesign(offset, math.radians(tilt), length)


def _number(value: YamlValue) -> float:
    """A number of the validated task document."""
    if not isinstance(value, int | float):
        raise TypeError(f"expected a number in the validated task, got {value!r}")
    return float(value)


def parameter_json(value: ParameterValue) -> float | str | list[float]:
    """A parameter value as plain JSON (a triple becomes a list)."""
    return list(value) if isinstance(value, tuple) else value

"""Where a problem of a task or study file is: file, line, pose and field path.

:class:`Locator` turns a message about a document path into a located
:class:`~pipeline.exceptions.InputError`; :func:`located_problem` does the same for one
pydantic validation error, worded by :func:`validation_message`. Tasks
(:mod:`pipeline.tasks.task`) and studies (:mod:`pipeline.sweep.study`) share both.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

from pydantic_core import ErrorDetails

from pipeline.exceptions import InputError
from pipeline.tasks.safe_yaml import YamlDocument, YamlPath

# How many problems of one file an error message lists.
_MAX_LISTED_PROBLEMS = 10


def field_path(path: YamlPath) -> str:
    """``("poses", 2, "wrench", "force_n", 1)`` as ``"poses[2].wrench.force_n[1]"``."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out


class ProblemsError(InputError):
    """Several problems in one file; the attributes locate the first (lowest line).

    ``problems`` holds one :class:`InputError` per problem, in line order; the message
    lists the first :data:`_MAX_LISTED_PROBLEMS`.
    """

    def __init__(self, problems: Sequence[InputError]) -> None:
        first = problems[0]
        listed = [f"\n  also {p.describe()}" for p in problems[1:_MAX_LISTED_PROBLEMS]]
        if len(problems) > _MAX_LISTED_PROBLEMS:
            listed.append(f"\n  and {len(problems) - _MAX_LISTED_PROBLEMS} more")
        super().__init__(first.message + "".join(listed), file=first.file, line=first.line, pose=first.pose,
                         field=first.field)  # fmt: skip
        self.problems = tuple(problems)


class TaskValidationError(ProblemsError):
    """Several problems in one task file."""


class Locator:
    """Locates messages about paths of one YAML document (``pose``: the name of the
    ``poses`` entry the path is in, ``name-*`` for a ``generate:`` entry)."""

    def __init__(self, document: YamlDocument) -> None:
        self.doc = document

    def pose_label(self, path: YamlPath) -> str | None:
        """The pose ``path`` lies in, or ``None`` outside the ``poses`` list."""
        if len(path) < 2 or path[0] != "poses" or not isinstance(path[1], int):
            return None
        entry = self.doc.value_at(path[:2])
        name = entry.get("name") if isinstance(entry, dict) else None
        if not isinstance(name, str):
            return f"poses[{path[1]}]"
        return f"{name}-*" if isinstance(entry, dict) and "generate" in entry else name

    def error(
        self,
        message: str,
        path: YamlPath,
        *,
        pose: str | None = None,
        key: bool = False,
        line_path: YamlPath | None = None,
    ) -> InputError:
        """An :class:`InputError` about ``path``, on the line of ``line_path`` (default ``path``),
        of its key when ``key`` is true."""
        return InputError(
            message,
            file=self.doc.source,
            line=self.doc.line_of(path if line_path is None else line_path, key=key),
            pose=pose if pose is not None else self.pose_label(path),
            field=field_path(path) or None,
        )

    def relocate(self, error: InputError, path: YamlPath, pose: str | None = None) -> InputError:
        """A copy of ``error`` (same class and data) located at ``path``; its own
        ``field``, if any, is taken relative to ``path``."""
        full = path + tuple(error.field.split(".")) if error.field else path
        return error.located(
            file=self.doc.source,
            line=self.doc.line_of(full),
            pose=pose if pose is not None else self.pose_label(full),
            field=field_path(full),
        )

    def problem(self, error: ErrorDetails) -> InputError:
        """The located :class:`InputError` of one pydantic validation error of the document."""
        return located_problem(error, self.error)


def _describe_input(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


_TYPE_MESSAGES = {
    "finite_number": "must be a finite number: NaN and infinity are not allowed",
    "float_type": "must be a number",
    "int_type": "must be a whole number",
    "bool_type": "must be true or false",
    "string_type": "must be text",
    "list_type": "must be a list",
    "dict_type": "must be a mapping",
    "model_type": "must be a mapping",
    "model_attributes_type": "must be a mapping",
    "union_tag_not_found": "must be a mapping",
    "string_pattern_mismatch": "names use letters, digits, '_', '.' and '-' and start with a letter or digit",
}


# Error types raised by pipeline.tasks.documents, whose messages are already complete.
_CUSTOM_ERRORS = frozenset(
    ("unknown_key", "null_value", "exactly_one", "not_unit", "not_rotation", "bad_step", "bad_range", "zero_vector",
     "zero_angle", "approach_not_drill")
)  # fmt: skip


class ErrorAt(Protocol):
    """Builds the located :class:`InputError` of a message about document ``path``."""

    def __call__(
        self,
        message: str,
        path: tuple[str | int, ...],
        *,
        key: bool = False,
        line_path: tuple[str | int, ...] | None = None,
    ) -> InputError: ...


def located_problem(error: ErrorDetails, error_at: ErrorAt) -> InputError:
    """The :class:`InputError` of one pydantic error of a task or study document.

    Unknown keys and nulls are reported on the key's line, a missing key on its parent's;
    every other error on the value's line with :func:`validation_message`.
    """
    loc = tuple(p for p in error["loc"] if not (isinstance(p, str) and p.startswith("<")))
    if error["type"] in ("unknown_key", "null_value"):
        return error_at(error["msg"], loc + (str(error["ctx"]["key"]),), key=True)
    if error["type"] == "missing":
        return error_at("is required but missing", loc, line_path=loc[:-1], key=True)
    return error_at(validation_message(error, loc), loc)


def validation_message(error: ErrorDetails, path: tuple[str | int, ...]) -> str:
    """A plain-language message for one pydantic error at document ``path`` (no location)."""
    kind, ctx, given = error["type"], error.get("ctx", {}), error.get("input")
    if kind == "too_short" and path == ("poses",):
        return "the pose list is empty: a task needs at least one pose"
    if kind == "too_short":
        return f"has {ctx.get('actual_length')} items, fewer than the {ctx.get('min_length')} needed"
    if kind == "too_long":
        return f"has {ctx.get('actual_length')} items, more than the {ctx.get('max_length')} allowed"
    if kind == "literal_error":
        return f"must be one of {ctx.get('expected')} (got {_describe_input(given)})"
    if kind in _TYPE_MESSAGES:
        message = _TYPE_MESSAGES[kind]
    elif kind in _CUSTOM_ERRORS:
        return error["msg"]
    else:
        message = error["msg"].replace("Input should be", "must be").replace("String should", "must")
    if isinstance(given, dict | list):
        return message
    return f"{message} (got {_describe_input(given)})"

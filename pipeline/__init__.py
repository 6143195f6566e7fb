"""plan: batch task planning for redundant 7-DOF arms.

The public Python API (``docs/api.md``) is importable from here; each name is loaded
on first use, so ``import pipeline`` stays fast::

    from pipeline import load_task, plan_task, typed_summary, write_run, record_of

    planned = plan_task(load_task("tasks/holes.yaml"))
    summary = typed_summary(planned)
"""

from __future__ import annotations

import importlib
from importlib.metadata import PackageNotFoundError, version
from typing import TYPE_CHECKING, Any

from pipeline.kernel_cache import use_kernel_cache

use_kernel_cache()  # before any kernel module loads numba

try:
    __version__ = version("plan")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0"

# Public name -> the module that defines it.
_API = {
    "Task": "pipeline.tasks.task",
    "load_task": "pipeline.tasks.task",
    "parse_task": "pipeline.tasks.task",
    "task_from_dict": "pipeline.tasks.task",
    "PlannedTask": "pipeline.planning.task_plan",
    "plan_task": "pipeline.planning.task_plan",
    "summary_of": "pipeline.record.assemble",
    "typed_summary": "pipeline.record.assemble",
    "record_of": "pipeline.record.assemble",
    "Summary": "pipeline.record.summary",
    "RunRecord": "pipeline.record.run_record",
    "RunFiles": "pipeline.record.writer",
    "write_run": "pipeline.record.writer",
    "read_archive": "pipeline.record.mcap_archive",
    "read_plan_poses": "pipeline.record.mcap_archive",
    "RunWarning": "pipeline.run_warnings",
    "PlanError": "pipeline.exceptions",
    "InputError": "pipeline.exceptions",
    "InfeasiblePlanError": "pipeline.exceptions",
}
__all__ = [
    "InfeasiblePlanError",
    "InputError",
    "PlanError",
    "PlannedTask",
    "RunFiles",
    "RunRecord",
    "RunWarning",
    "Summary",
    "Task",
    "__version__",
    "load_task",
    "parse_task",
    "plan_task",
    "read_archive",
    "read_plan_poses",
    "record_of",
    "summary_of",
    "task_from_dict",
    "typed_summary",
    "write_run",
]

if TYPE_CHECKING:
    from pipeline.exceptions import InfeasiblePlanError, InputError, PlanError
    from pipeline.planning.task_plan import PlannedTask, plan_task
    from pipeline.record.assemble import record_of, summary_of, typed_summary
    from pipeline.record.mcap_archive import read_archive, read_plan_poses
    from pipeline.record.run_record import RunRecord
    from pipeline.record.summary import Summary
    from pipeline.record.writer import RunFiles, write_run
    from pipeline.run_warnings import RunWarning
    from pipeline.tasks.task import Task, load_task, parse_task, task_from_dict


def __getattr__(name: str) -> Any:
    module = _API.get(name)
    if module is None:
        raise AttributeError(f"module 'pipeline' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_API))

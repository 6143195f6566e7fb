"""What a run will need in memory, estimated before sampling, and the check that stops a
run that would not fit.

A run holds, beyond the loaded libraries (:data:`RUNTIME_BYTES`):

- per grid state — P poses × A tool rotations × B values of β or E1 × 8 branches —
  what planning and recording keep (:data:`HELD_BYTES_PER_STATE`): the validity and
  constraint masks, the objective's value once (in the path problem), the heat map and
  the transients of the stages that read them block by block. The other indices and
  the joint angles are evaluated again where they are read
  (:mod:`pipeline.sampling.grid_index`, :mod:`pipeline.sampling.joint_angles`). An
  objective with an unbounded stand-in (λ_sat) keeps one bit per state for where it
  stands in and a heat map of its own (not a view of the problem's values)
  (:data:`STAND_IN_BYTES_PER_STATE`); a task with a cell keeps the clearance and its
  pair (:data:`CLEARANCE_BYTES_PER_STATE`);
- the sampler's working set while it evaluates one chunk of states
  (:data:`IN_FLIGHT_BYTES_PER_STATE` for each of up to ``CHUNK_STATES × 8``);
- the dynamic programme's joint-step screening of one transition: for each state of a
  pose and each edge of its window (the β and tool-rotation offsets within the step
  limits), one pass flag and one source index (:data:`BYTES_PER_WINDOW_EDGE`);
- the joint angles of every state, 7 float64 each, when the grid is small enough for
  them to be kept once solved (:data:`~pipeline.sampling.joint_angles.KEPT_BYTES`).

The constants are upper envelopes of peak resident memory measured through ``plan
run`` (``tests/planning/test_memory.py`` checks the estimate against such runs), so the
estimate errs on the large side. :func:`check_run_memory` raises
:class:`RunTooLargeError` (exit 2) with the estimate and the settings that reduce it.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

from pipeline.exceptions import InputError
from pipeline.indices.registry import index_spec
from pipeline.kinematics.branches import N_BRANCHES
from pipeline.sampling.joint_angles import KEPT_BYTES
from pipeline.sampling.sampler import CHUNK_STATES, grid_rotations
from pipeline.tasks.task import Task

MIB = 2**20
GIB = 2**30
RUNTIME_BYTES = 430 * MIB  # interpreter, numpy, numba, Pinocchio, coal, cvxpy, rerun (a 1-pose run peaks at 395 MiB)
# Measured (peak RSS of plan run through pipeline.bench.runs, contact raster, E1 every 2°, minimising the
# condition number at one E1): 622 MiB at 3,000 poses and 1,055 MiB at 10,000 poses (14.4 million states)
# with the indices stored once and the heat map still copied: 40.5 bytes per state beyond the runtime and
# the sampler's chunk; 48 leaves room for the refinement and the recording of other paths.
HELD_BYTES_PER_STATE = 48
# a float64 heat map (not a view of the problem's values) and a bit per state; measured: the λ_sat objective
# at 10,000 poses (E1 every 2°, varying) peaks at 926 MiB, the condition number's run_long at 892 MiB
STAND_IN_BYTES_PER_STATE = 9
CLEARANCE_BYTES_PER_STATE = 10  # float64 distance and int16 pair
IN_FLIGHT_BYTES_PER_STATE = 2_200
BYTES_PER_WINDOW_EDGE = 9  # a bool and an int64 per (edge, target)


class RunTooLargeError(InputError):
    """A run whose estimated memory exceeds what the machine has (exit 2)."""


@dataclass(frozen=True)
class MemoryEstimate:
    """The estimate of a run's peak resident memory (bytes) and what it is made of."""

    poses: int
    tool_rotations: int
    parameters: int
    window_edges: int  # edges per state of one transition's window
    total_bytes: int

    @property
    def states(self) -> int:
        """Grid states held: poses × tool rotations × parameter values × branches."""
        return self.poses * self.tool_rotations * self.parameters * N_BRANCHES

    @property
    def total_gib(self) -> float:
        """The estimate in GiB."""
        return self.total_bytes / GIB


def _window_size(step_limit_rad: float, grid_step_rad: float, values: int) -> int:
    """Offsets a transition window spans on a periodic grid of ``values`` at ``grid_step_rad``."""
    if values <= 1 or grid_step_rad <= 0:
        return 1
    return min(values, 2 * math.floor(step_limit_rad / grid_step_rad + 1e-9) + 1)


def estimate_run_memory(task: Task) -> MemoryEstimate:
    """The estimated peak memory of sampling and planning ``task`` (see the module docstring)."""
    poses = len(task.poses)
    rotations = grid_rotations(task).size
    parameters = task.redundancy.parameter_values().size
    per_pose = rotations * parameters * N_BRANCHES
    states = poses * per_pose
    limits = task.limits
    edges = _window_size(limits.max_parameter_step_rad, task.redundancy.step_rad, parameters) * _window_size(
        limits.max_tool_rotation_step_rad, task.redundancy.tool_rotation_step_rad, rotations
    )
    if limits.allow_branch_change:
        edges *= N_BRANCHES
    in_flight = min(states, CHUNK_STATES * N_BRANCHES)
    screening = per_pose * edges * BYTES_PER_WINDOW_EDGE if poses > 1 else 0
    angles = states * task.robot.n_joints * 8
    kept = angles if angles <= KEPT_BYTES else 0
    held = HELD_BYTES_PER_STATE
    if index_spec(task.objective.kind).unbounded_at is not None:
        held += STAND_IN_BYTES_PER_STATE
    if task.environment is not None:
        held += CLEARANCE_BYTES_PER_STATE
    total = RUNTIME_BYTES + states * held + in_flight * IN_FLIGHT_BYTES_PER_STATE + screening + kept
    return MemoryEstimate(poses, rotations, parameters, edges, total)


def available_memory_bytes() -> int:
    """Memory this process may still use (bytes): the system's available memory, or less
    where a cgroup limit applies."""
    available = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    meminfo = Path("/proc/meminfo")
    if meminfo.exists():
        for line in meminfo.read_text().splitlines():
            if line.startswith("MemAvailable:"):
                available = int(line.split()[1]) * 1024
    limit, used = Path("/sys/fs/cgroup/memory.max"), Path("/sys/fs/cgroup/memory.current")
    if limit.exists() and used.exists():
        text = limit.read_text().strip()
        if text != "max":
            available = min(available, int(text) - int(used.read_text().strip()))
    return available


def _reductions(task: Task, estimate: MemoryEstimate) -> list[str]:
    """The settings that reduce the estimate, each with what it would give."""
    red = task.redundancy
    hints = [
        f"redundancy.step_deg {2 * math.degrees(red.step_rad):g} (now {math.degrees(red.step_rad):g}) "
        "about halves the grid"
    ]
    if estimate.tool_rotations > 1:
        step = math.degrees(red.tool_rotation_step_rad)
        hints.append(f"redundancy.tool_rotation.step_deg {2 * step:g} (now {step:g}) about halves it again")
    if estimate.poses > 1:
        hints.append(f"or plan the {estimate.poses:,} poses in parts")
    return hints


def check_run_memory(task: Task, limit_bytes: int | None = None) -> MemoryEstimate:
    """The estimate for ``task``; raises :class:`RunTooLargeError` when it exceeds ``limit_bytes``
    (default: :func:`available_memory_bytes`)."""
    estimate = estimate_run_memory(task)
    limit = available_memory_bytes() if limit_bytes is None else limit_bytes
    if estimate.total_bytes > limit:
        message = (
            f"this run would need about {estimate.total_gib:.1f} GiB of memory ({estimate.poses:,} poses × "
            f"{estimate.tool_rotations} tool rotations × {estimate.parameters} values × {N_BRANCHES} branches = "
            f"{estimate.states:,} states), but {limit / GIB:.1f} GiB is available; "
            + "; ".join(_reductions(task, estimate))
        )
        raise RunTooLargeError(message, file=task.source, line=task.redundancy.line, field="redundancy.step_deg")
    return estimate

"""Rich tables of the ``plan`` commands: robots, bench results, landscapes, plans, trade-offs.

Every function builds renderables from the pipeline's results and prints nothing;
angles are shown in degrees, the rest in the units named in the column headers.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING

import numpy as np
from rich.console import Console
from rich.markup import escape
from rich.table import Table
from rich.text import Text

from pipeline.exceptions import InputError
from pipeline.indices.registry import index_spec
from pipeline.table_fit import dropped_note, fit_columns
from pipeline.tasks.task import ObjectiveKind

if TYPE_CHECKING:
    from pipeline.bench import BenchResult
    from pipeline.planning.pareto import ParetoFront
    from pipeline.record.summary import PoseRow, Summary, WarningRow
    from pipeline.robots.model import SerialArm
    from pipeline.robots.planar3 import PlanarArm
    from pipeline.run_warnings import RunWarning
    from pipeline.sampling.grid import SampledGrid
    from pipeline.tasks.task import Task


def fmt(value: float | None, spec: str = ".3g", infinite: str = "∞") -> str:
    """``value`` formatted with ``spec``; ``infinite`` for +inf, ``—`` for None, NaN and -inf."""
    if value is None or not math.isfinite(value):
        return infinite if value == math.inf else "—"
    return format(value, spec)


def _mm(value: float | None) -> float | None:
    return None if value is None else value * 1000


def fmt_lambda(value: float | None) -> str:
    """λ_sat for a table: "unbounded" when no joint saturates, red below 1 (the wrench saturates a joint)."""
    text = fmt(value, ".4g", infinite="unbounded")
    return f"[bold red]{text}[/]" if value is not None and value < 1.0 else text


def _reported(value: float, kind: ObjectiveKind) -> float:
    """The planner's finite stand-in for an unbounded index (λ_sat) back as ``inf``."""
    unbounded_at = index_spec(kind).unbounded_at
    return math.inf if unbounded_at is not None and value >= unbounded_at else value


def robot_table(robot: SerialArm) -> Table:
    """The joint limits of ``robot`` (degrees and N·m)."""
    table = Table(title=f"{robot.name}: {robot.title}")
    for column in ("joint", "range (deg)", "velocity (deg/s)", "torque (N·m)", "stiffness (N·m/rad)"):
        table.add_column(column, justify="right")
    stiffness = robot.joint_stiffness_nm_per_rad
    for i in range(robot.n_joints):
        table.add_row(
            f"A{i + 1}",
            f"±{math.degrees(robot.q_max_rad[i]):.0f}",
            f"{math.degrees(robot.qd_max_rad_s[i]):.0f}",
            f"{robot.tau_max_nm[i]:.0f}",
            "—" if stiffness is None else f"{stiffness[i]:.3g}",
        )
    return table


def planar_table(robot: PlanarArm) -> Table:
    """The links of a planar arm: length (m), mass (kg), centre of mass and torque limit (N·m)."""
    table = Table(title=f"{robot.name}: planar {robot.n_joints}-DOF arm in the plane z = 0 ({robot.source})")
    for column in ("joint", "link length (m)", "mass (kg)", "centre of mass (of length)", "torque (N·m)"):
        table.add_column(column, justify="right")
    for i in range(robot.n_joints):
        table.add_row(
            f"A{i + 1}",
            f"{robot.lengths_m[i]:.3g}",
            f"{robot.masses_kg[i]:.3g}",
            f"{robot.com_fractions[i]:.3g}",
            f"±{robot.tau_max_nm[i]:.3g}",
        )
    return table


def robot_lengths_line(robot: SerialArm) -> str:
    """The link lengths (m) and mass set names of ``robot``, one line."""
    return (
        f"  lengths base–shoulder {robot.d_bs:.3f} m, shoulder–elbow {robot.d_se:.3f} m, "
        f"elbow–wrist {robot.d_ew:.3f} m, wrist–flange {robot.d_wf:.3f} m; "
        f"mass sets: {', '.join(m.name for m in robot.mass_sets)}"
    )


def bench_table(results: Iterable[BenchResult]) -> Table:
    """One row per benchmark: throughput, baseline, ratio, peak memory and notes."""
    table = Table(title="plan bench")
    for column in ("benchmark", "unit", "per second", "baseline per second", "ratio", "peak MiB", "notes"):
        table.add_column(column)
    for r in results:
        notes = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in r.extra.items())
        table.add_row(
            r.name,
            r.unit,
            f"{r.per_second:,.0f}",
            f"{r.baseline_per_second:,.0f}",
            f"{r.ratio:,.1f}×",
            f"{r.peak_mib:,.1f}",
            notes,
        )
    return table


def landscape_table(task: Task, grid: SampledGrid) -> Table:
    """Each pose's feasible fraction and worst … best index values before planning."""
    from pipeline.sampling.sampler import landscapes
    from pipeline.tasks.task import Parameterisation

    p, a, b, k = grid.shape
    parameter = task.redundancy.parameterisation
    if parameter is Parameterisation.NONE:  # a planar arm: its tool rotation is the pointing angle θ
        title = f"{task.name}: {p} poses × {a} pointing angles θ × {k} branches"
    else:
        title = f"{task.name}: {p} poses × {a} tool rotations × {b} {parameter.value} values × {k} branches"
    table = Table(title=title)
    # pose names and percentages never wrap or get cut; the "worst … best" ranges wrap at their spaces
    table.add_column("pose", justify="left", no_wrap=True, min_width=max(len(pose.name) for pose in task.poses))
    table.add_column("feasible", justify="right", no_wrap=True, min_width=8)
    for column in ("λ_sat worst … best", "stiffness N/m worst … best", "cond. worst … best"):
        table.add_column(column, justify="right")
    for pose, land in zip(task.poses, landscapes(grid), strict=True):
        table.add_row(
            pose.name,
            f"{100 * land.feasible_fraction:.1f} %",
            f"{fmt(land.lambda_sat[0], infinite='unbounded')} … {fmt(land.lambda_sat[1], infinite='unbounded')}",
            f"{fmt(land.stiffness_n_per_m[0], '.4g')} … {fmt(land.stiffness_n_per_m[1], '.4g')}",
            f"{fmt(land.condition_number[0])} … {fmt(land.condition_number[1])}",
        )
    return table


def front_table(front: ParetoFront, objective: ObjectiveKind, second: ObjectiveKind) -> Table:
    """The non-dominated grid plans between the objective and ``second``."""
    table = Table(title=f"trade-off: worst {objective.value} against worst {second.value} (non-dominated grid plans)")
    for column in (f"worst {objective.value}", f"worst {second.value}", "circular mean β (deg)"):
        table.add_column(column, justify="right")
    for point in front.points:
        mean_beta = math.degrees(float(np.angle(np.mean(np.exp(1j * point.plan.parameter_rad)))))
        table.add_row(
            fmt(_reported(point.objective, objective), ".4g", infinite="unbounded"),
            fmt(_reported(point.second, second), ".4g", infinite="unbounded"),
            f"{mean_beta:.1f}",
        )
    return table


def front_line(front: ParetoFront) -> str:
    """How many plans the trade-off found, from how many solves, in how long (s)."""
    return f"{len(front.points)} plans from {front.solves} exact solves in {front.seconds:.2f} s"


def _degrees(key: str) -> Callable[[PoseRow], str]:
    return lambda row: f"{math.degrees(row.number(key)):.1f}"


def _number(key: str, spec: str) -> Callable[[PoseRow], str]:
    return lambda row: fmt(row.number(key), spec)


# The plan table's columns: key (for --columns) -> header (its lines) and cell text of a pose row.
PLAN_COLUMNS: dict[str, tuple[str, Callable[[PoseRow], str]]] = {
    "pose": ("pose", lambda row: row.name),
    "beta": ("β\n(deg)", _degrees("beta_rad")),
    "tool_rotation": ("tool rot.\n(deg)", _degrees("tool_rotation_rad")),
    "branch": ("branch", lambda row: str(row.branch)),
    "e1": ("E1\n(deg)", _degrees("e1_rad")),
    "status": ("status", lambda row: str(row.status)),
    "turn": ("turn", lambda row: str(row.turn)),
    "lambda_sat": ("λ_sat", lambda row: fmt_lambda(row.number("lambda_sat"))),
    "saturating_joint": ("sat.\njoint", lambda row: f"A{row.saturating_joint}" if row.saturating_joint else "—"),
    "stiffness": ("stiffness\n(N/m)", _number("stiffness_n_per_m", ".4g")),
    "deflection": ("deflection\n(µm)", _number("deflection_um", ".1f")),
    "condition_number": ("cond.", _number("condition_number", ".3g")),
    "clearance": ("clearance\n(mm)", lambda row: fmt(_mm(row.clearance_m), ".1f")),
    "nearest_pair": ("nearest\npair", lambda row: row.nearest_pair or "—"),
}
# When the table is wider than the terminal, columns are dropped in this order (least
# important first), except the pose name and the objective's own index.
DROP_ORDER = (
    "turn", "status", "e1", "deflection", "nearest_pair", "branch", "saturating_joint", "condition_number",
    "stiffness", "clearance", "tool_rotation", "beta", "lambda_sat",
)  # fmt: skip
_OBJECTIVE_COLUMN = {"lambda_sat": "lambda_sat", "stiffness": "stiffness", "condition_number": "condition_number"}


def default_plan_columns(summary: Summary) -> list[str]:
    """The plan table's columns for ``summary``: all, without the tool rotation when every pose has 0
    (no tool rotation was sampled) and without clearance unless the task has an environment."""
    keys = list(PLAN_COLUMNS)
    if all(row.tool_rotation_rad == 0.0 for row in summary.poses):
        keys.remove("tool_rotation")
    if summary.clearance is None:
        keys.remove("clearance")
        keys.remove("nearest_pair")
    return keys


def parse_columns(text: str) -> list[str]:
    """The column keys of a ``--columns`` value (comma-separated); ``pose`` is always first."""
    keys = [k.strip() for k in text.split(",") if k.strip()]
    unknown = [k for k in keys if k not in PLAN_COLUMNS]
    if unknown or not keys:
        problem = f"unknown column {unknown[0]!r}" if unknown else "no column given"
        raise InputError(f"{problem}; valid: {', '.join(PLAN_COLUMNS)}", field="--columns")
    return ["pose", *(k for k in dict.fromkeys(keys) if k != "pose")]


def _min_width(header: str, cells: list[str]) -> int:
    """The narrowest a column can be without cutting: its widest cell or header line (neither wraps)."""
    words = [Text.from_markup(cell).cell_len for cell in cells] + [len(line) for line in header.splitlines()]
    return max(words)


def _plan_table_of(summary: Summary, keys: list[str]) -> tuple[Table, int]:
    """The plan table with ``keys`` and the narrowest width (characters) it fits without cutting."""
    table = Table(title="plan")
    rows = [[PLAN_COLUMNS[key][1](row) for key in keys] for row in summary.poses]
    narrowest = 1
    for index, key in enumerate(keys):
        header, _ = PLAN_COLUMNS[key]
        width = _min_width(header, [row[index] for row in rows])
        narrowest += width + 3  # one space of padding each side and a rule
        table.add_column(header, justify="left" if key in ("pose", "nearest_pair") else "right",
                         min_width=width, no_wrap=key != "nearest_pair")  # fmt: skip
    for row in rows:
        table.add_row(*row)
    return table, narrowest


def plan_table(summary: Summary, console: Console, columns: list[str] | None = None) -> tuple[Table, list[str]]:
    """The per-pose plan table of a run's summary, fitted to ``console``'s width, and the columns dropped.

    ``columns`` (keys of :data:`PLAN_COLUMNS`, ``pose`` first) defaults to
    :func:`default_plan_columns`. Columns are dropped in :data:`DROP_ORDER` (for
    explicit ``columns``: from the last) until no name or number is cut; the pose name
    and the objective's index are kept.
    """
    keys = list(columns) if columns is not None else default_plan_columns(summary)
    keep = {"pose", _OBJECTIVE_COLUMN.get(summary.objective.kind, "pose")}
    order = [k for k in (DROP_ORDER if columns is None else reversed(keys)) if k not in keep]
    return fit_columns(lambda kept: _plan_table_of(summary, kept), keys, order, console.width)


def dropped_line(dropped: list[str], width: int) -> str:
    """The note under a fitted plan table naming the columns left out."""
    return dropped_note(dropped, width, DROP_ORDER)


def clearance_line(summary: Summary) -> str:
    """The worst clearance (mm) of the plan and of the joint motions between its poses, one line
    (empty without an environment)."""
    info = summary.clearance
    if info is None:
        return ""
    motion = info.motion
    return (
        f"clearance: worst {fmt(_mm(info.worst_m), '.1f')} mm at {info.worst_pose} "
        f"({info.worst_pair}), limit {fmt(_mm(info.min_clearance_m), '.1f')} mm; "
        f"joint motions: {motion.checks} checks at ≤ 1°, worst {fmt(_mm(motion.worst_m), '.1f')} mm, "
        f"{len(motion.colliding)} below the limit, {len(motion.refused)} refused and re-planned"
    )


def warning_lines(warnings: Iterable[RunWarning | WarningRow]) -> list[str]:
    """One line (rich markup) per warning of a task or a run's summary."""
    return [f"[bold yellow]warning ({w.code}):[/] {escape(w.message)}" for w in warnings]


def baselines_table(summary: Summary) -> Table:
    """The worst objective value of each strategy, the plan's gain over it, and why a value is missing;
    the caption says no row is a bound."""
    from pipeline.record.summary import BASELINE_NAMES

    baselines = summary.baselines
    objective = summary.objective
    strategies = Table(title=f"worst {objective.index} along the path ({objective.sense})")
    reasons = baselines.reasons
    # names and numbers never wrap or get cut; the reason wraps at spaces
    strategies.add_column("strategy", justify="right", no_wrap=True, min_width=max(map(len, BASELINE_NAMES)))
    strategies.add_column("worst", justify="right", no_wrap=True, min_width=9)
    strategies.add_column("gain of\nthe plan", justify="right", no_wrap=True, min_width=8)
    if reasons:
        strategies.add_column("why no value", justify="left")
    strategies.caption = (
        "per_pose_grid_best: each pose's best grid value alone; per_pose_continuous_best: each pose refined "
        "alone off the grid. Neither is a bound."
    )
    for name in BASELINE_NAMES:
        gain = baselines.gain_percent.number(name)
        cells = [
            name,
            fmt(getattr(baselines, name).number("worst"), ".4g", infinite="unbounded"),
            "—" if not math.isfinite(gain) else f"{gain:+.1f} %",
        ]
        strategies.add_row(*cells, *([escape(reasons.get(name, ""))] if reasons else []))
    return strategies


def seconds_line(seconds: dict[str, float]) -> str:
    """The time of each stage (s), one line."""
    return ", ".join(f"{stage} {value:.2f} s" for stage, value in seconds.items())

"""Dependencies point down the data flow (docs/architecture.md): no stage imports a later one.

Every module of ``pipeline/`` is parsed (no import is run) and every ``import`` in it is
checked, at module level or inside a function alike. The stages in flow order, each
free to import the ones below it:

    cli → sweep → record → planning → sampling → indices, collision → kinematics → robots

``tasks`` (the task documents; it resolves robot names, so it sits just above
``robots``) is usable by every stage above ``robots``; ``exceptions``, ``run_warnings``,
``geometry`` and ``types`` by all, and they import none. ``bench`` times every stage and
may import any; only ``cli`` imports it. ``pipeline/__init__.py`` is the public API and
may import any stage; stages take only ``__version__`` from it.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "pipeline"

# Rank of each stage: a module may import its own stage, any shared module, and stages of
# lower rank. Stages of one rank (indices, collision) do not import each other.
RANKS: dict[str, float] = {
    "cli": 8,
    "sweep": 7,
    "record": 6,
    "planning": 5,
    "sampling": 4,
    "indices": 3,
    "collision": 3,
    "kinematics": 2,
    "tasks": 1.5,
    "robots": 1,
}
SHARED = {"exceptions", "run_warnings", "geometry", "types", "table_fit", "kernel_cache", "__version__"}
ANYTHING = {"bench"}  # imports any stage; imported by cli only
FACADE = "__init__"  # pipeline/__init__.py: the public API, loaded lazily from every stage


def _top(module: str) -> str | None:
    """The stage or shared module of a dotted ``pipeline.…`` name (``None`` outside pipeline)."""
    parts = module.split(".")
    if parts[0] != "pipeline":
        return None
    return parts[1] if len(parts) > 1 else "__init__"


def _module_name(path: Path, root: Path) -> str:
    relative = path.relative_to(root.parent).with_suffix("")
    parts = list(relative.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imported_modules(path: Path, root: Path) -> list[tuple[int, str]]:
    """``(line, dotted module)`` of every import in the file, relative ones resolved."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    package = _module_name(path, root).split(".")
    if path.name != "__init__.py":
        package = package[:-1]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.extend((node.lineno, alias.name) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = ".".join(package[: len(package) - node.level + 1])
                module = f"{base}.{node.module}" if node.module else base
            else:
                module = node.module or ""
            if module == "pipeline":  # a stage, or a name of the public API in pipeline/__init__.py
                out.extend((node.lineno, f"pipeline.{alias.name}") for alias in node.names)
            else:
                out.append((node.lineno, module))
    return out


def violations(path: Path, root: Path = PACKAGE) -> list[str]:
    """Imports of ``path`` (a module below the package folder ``root``) that reach a later
    stage; empty when it keeps to the order."""
    own = _top(_module_name(path, root))
    if own in ANYTHING or own == FACADE:
        return []
    where = path.relative_to(root.parent)
    problems = []
    for line, module in imported_modules(path, root):
        target = _top(module)
        if target is None or target == own or target in SHARED:
            continue
        if own in SHARED:
            problems.append(f"{where}:{line}: shared module {own} imports stage {module}")
        elif target in ANYTHING:
            if own != "cli":
                problems.append(f"{where}:{line}: {own} imports {module}")
        elif target not in RANKS or own not in RANKS or RANKS[target] >= RANKS[own]:
            problems.append(f"{where}:{line}: {own} imports {module}")
    return problems


def test_every_top_level_entry_is_a_known_stage_or_shared_module() -> None:
    entries = {p.stem for p in PACKAGE.iterdir() if p.suffix == ".py" or (p / "__init__.py").exists()}
    assert entries - set(RANKS) - SHARED - ANYTHING - {FACADE} == set(), (
        "place new packages in RANKS and docs/architecture.md"
    )


def test_no_stage_imports_a_later_one() -> None:
    problems = [problem for path in sorted(PACKAGE.rglob("*.py")) for problem in violations(path)]
    assert problems == []


@pytest.mark.parametrize(
    ("source", "expected"),
    [
        ("from pipeline.sweep import run_study\n", ["pipeline/record/probe.py:1: record imports pipeline.sweep"]),
        ("def f():\n    import pipeline.cli.app\n", ["pipeline/record/probe.py:2: record imports pipeline.cli.app"]),
        ("from ..sweep.study import Study\n", ["pipeline/record/probe.py:1: record imports pipeline.sweep.study"]),
        ("from pipeline import planning, sweep\n", ["pipeline/record/probe.py:1: record imports pipeline.sweep"]),
        ("from pipeline.bench import registry\n", ["pipeline/record/probe.py:1: record imports pipeline.bench"]),
        ("from pipeline import load_task\n", ["pipeline/record/probe.py:1: record imports pipeline.load_task"]),
        ("from pipeline import __version__\nimport pipeline.geometry\n", []),
        ("from pipeline.planning import solve\nfrom pipeline.tasks.task import Task\nimport numpy\n", []),
        ("from . import writer\nfrom .summary import write_summary\n", []),
    ],
)
def test_the_check_catches_imports_of_later_stages(tmp_path: Path, source: str, expected: list[str]) -> None:
    """The checker itself, on a module placed in ``record/`` (imports at any depth, relative ones)."""
    fake = tmp_path / "pipeline"
    (fake / "record").mkdir(parents=True)
    probe = fake / "record" / "probe.py"
    probe.write_text(source)
    assert violations(probe, fake) == expected


def test_the_command_line_loads_numba_only_when_a_kernel_runs() -> None:
    # Loading numba takes about a second and 120 MiB; --version, input errors and listing
    # commands must not pay it.
    code = "import sys; from pipeline.cli.app import app; print('numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False", out.stderr

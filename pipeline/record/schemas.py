"""Write the JSON Schemas of the MCAP channels to ``schemas/mcap/``.

``python -m pipeline.record.schemas [DIR]`` (default ``schemas/mcap``) writes one
``<schema name>.schema.json`` per distinct channel schema, generated from the models
in :mod:`pipeline.record.channels`, byte-identical to the schema records the archive
writer embeds. ``--check`` writes nothing and exits 1 when a file differs.
"""

from __future__ import annotations

import sys
from pathlib import Path

from pipeline.record.channels import schema_bytes, schema_models
from pipeline.record.output_dir import atomic_write_bytes

DEFAULT_DIR = Path("schemas") / "mcap"


def schema_files() -> dict[str, bytes]:
    """File name -> content of every channel schema."""
    return {f"{name}.schema.json": schema_bytes(model) for name, model in schema_models().items()}


def stale_files(directory: Path) -> list[str]:
    """Schema files in ``directory`` that are missing or differ from the generated ones."""
    stale = []
    for name, content in schema_files().items():
        path = directory / name
        if not path.is_file() or path.read_bytes() != content:
            stale.append(name)
    return stale


def write_schema_files(directory: Path) -> list[Path]:
    """Write every channel schema into ``directory``; returns the paths written."""
    return [atomic_write_bytes(directory / name, content) for name, content in schema_files().items()]


def main(argv: list[str]) -> int:
    """Entry point of ``python -m pipeline.record.schemas [--check] [DIR]``."""
    check = "--check" in argv
    rest = [arg for arg in argv if arg != "--check"]
    directory = Path(rest[0]) if rest else DEFAULT_DIR
    if check:
        stale = stale_files(directory)
        for name in stale:
            sys.stderr.write(f"{directory / name} is out of date; run python -m pipeline.record.schemas\n")
        return 1 if stale else 0
    for path in write_schema_files(directory):
        sys.stdout.write(f"{path}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))

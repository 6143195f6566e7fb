"""The compiled kernels' cache folder follows every change to a module that uses numba, and no other."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from pipeline import kernel_cache
from pipeline.kernel_cache import PACKAGE, kernel_cache_dir, kernel_sources_digest, use_kernel_cache


def _package(folder: Path) -> Path:
    package = folder / "package"
    (package / "planning").mkdir(parents=True)
    (package / "planning" / "helper_kernels.py").write_text("import numba\n\ndef helper():\n    return 1\n")
    (package / "planning" / "caller_kernels.py").write_text("import numba\nfrom .helper_kernels import helper\n")
    (package / "plain.py").write_text("VALUE = 1\n")
    return package


def test_the_digest_follows_the_kernel_modules_alone(tmp_path: Path) -> None:
    package = _package(tmp_path)
    first = kernel_sources_digest(package)
    (package / "plain.py").write_text("VALUE = 2\n")
    assert kernel_sources_digest(package) == first
    # A helper another kernel module uses, changed: the caller's own file is not.
    (package / "planning" / "helper_kernels.py").write_text("import numba\n\ndef helper():\n    return 2\n")
    assert kernel_sources_digest(package) != first


def test_a_new_digest_gets_a_fresh_folder_and_the_old_ones_go(tmp_path: Path) -> None:
    package = _package(tmp_path)
    first = kernel_cache_dir(package)
    assert first is not None and first.is_dir() and first.name == kernel_sources_digest(package)
    assert first.parent == package / "__pycache__" / "numba-kernels"
    (first / "caller_kernels.nbi").write_bytes(b"index")
    assert kernel_cache_dir(package) == first and (first / "caller_kernels.nbi").exists()  # unchanged: kept
    (package / "planning" / "helper_kernels.py").write_text("import numba\n")
    second = kernel_cache_dir(package)
    assert second is not None and second != first and second.is_dir() and not first.exists()


def test_a_folder_named_by_the_environment_is_kept(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    use_kernel_cache()
    assert os.environ["NUMBA_CACHE_DIR"] == str(tmp_path / "mine")


def test_without_one_the_cache_is_the_digests_folder(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    import numba

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setattr(kernel_cache, "kernel_cache_dir", lambda: tmp_path / "digest")
    monkeypatch.setattr(numba.config, "CACHE_DIR", numba.config.CACHE_DIR)
    use_kernel_cache()
    assert os.environ["NUMBA_CACHE_DIR"] == str(tmp_path / "digest") == numba.config.CACHE_DIR


def test_importing_the_package_points_numba_at_the_digests_folder() -> None:
    """In a fresh interpreter without ``NUMBA_CACHE_DIR``: numba, loaded after the package, reads the folder."""
    environment = {key: value for key, value in os.environ.items() if key != "NUMBA_CACHE_DIR"}
    shown = subprocess.run(
        [sys.executable, "-c", "import pipeline, numba; print(numba.config.CACHE_DIR)"],
        env=environment, capture_output=True, text=True, check=True, cwd=PACKAGE.parent,
    ).stdout.strip()  # fmt: skip
    assert Path(shown) == PACKAGE / "__pycache__" / "numba-kernels" / kernel_sources_digest(PACKAGE)

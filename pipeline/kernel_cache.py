"""Where numba keeps the compiled kernels: one folder per version of the kernels' sources.

numba checks a cached function against its own source file only: a kernel that inlines
or calls a helper of another file (``window_kernels.window_maxima`` in the planner's
passes, say) would, after that helper changed — an update of the source tree — be
loaded as compiled against the old helper. So the cache folder is named after a digest
of every package module that uses numba: any change to one of them starts a fresh cache
(the kernels compile once again), and the folders of other digests are removed.

:func:`use_kernel_cache` sets ``NUMBA_CACHE_DIR`` (and numba's config, when numba is
loaded already) unless the environment names a folder itself. The folder lies in the
package's ``__pycache__`` when that is writable, else in the user's cache folder.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
_DIGEST_CHARACTERS = 16


def kernel_sources_digest(package: Path = PACKAGE) -> str:
    """A digest of the paths and contents of the modules below ``package`` that use numba."""
    digest = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        text = path.read_bytes()
        if b"numba" in text:
            digest.update(path.relative_to(package).as_posix().encode() + b"\0" + text + b"\0")
    return digest.hexdigest()[:_DIGEST_CHARACTERS]


def kernel_cache_dir(package: Path = PACKAGE) -> Path | None:
    """The cache folder of the current kernel sources (created), or ``None`` when no folder is writable."""
    digest = kernel_sources_digest(package)
    user = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "plan"
    for root in (package / "__pycache__", user):
        versions = root / "numba-kernels"
        try:
            (versions / digest).mkdir(parents=True, exist_ok=True)
        except OSError:
            continue
        if os.access(versions / digest, os.W_OK):
            for stale in versions.iterdir():
                if stale.name != digest:
                    shutil.rmtree(stale, ignore_errors=True)
            return versions / digest
    return None


def use_kernel_cache() -> None:
    """Points numba's cache at :func:`kernel_cache_dir` unless ``NUMBA_CACHE_DIR`` is set."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    folder = kernel_cache_dir()
    if folder is None:
        return
    os.environ["NUMBA_CACHE_DIR"] = str(folder)
    numba = sys.modules.get("numba")
    if numba is not None:
        numba.config.CACHE_DIR = str(folder)

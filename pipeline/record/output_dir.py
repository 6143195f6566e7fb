"""Run folders that appear complete or not at all, and atomic file writes.

A run is written into a hidden staging folder next to its final place,
``.<name>.tmp-<pid>-<token>``, and renamed into place only when every file is
complete, so a process killed at any moment leaves either the whole run or nothing
of it. Writers of the same final folder exclude each other with an advisory lock
(``fcntl.flock`` on ``.<name>.lock`` in the parent folder; the kernel drops it when
its holder dies, so a killed run never blocks the next one). Every run cleans up the
staging folders, lock files and set-aside old runs that killed runs left behind in
its parent folder. Any file-system failure (read-only, full, a file where a folder
should be) becomes :class:`~pipeline.exceptions.OutputError` naming the path.

Every published folder holds a marker file, :data:`MARKER_NAME`, listing the folder's
own files with their sizes. ``force`` replaces an existing folder only when it is
recognisably such a folder: its marker reads, and the folder holds exactly the files
the marker lists, each a regular file of the recorded size. Anything else (a folder
of the user's, an empty folder, a run with a file added, a symbolic link) is refused
and left untouched.
"""

from __future__ import annotations

import fcntl
import json
import os
import re
import secrets
import shutil
import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path

from pipeline.exceptions import OutputError

DEFAULT_OUTPUTS = Path("outputs")
MARKER_NAME = ".plan-run"
_MARKER_KIND = "plan run folder"
_MARKER_MAX_BYTES = 64 * 1024
_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")
_LEFTOVER = re.compile(r"^\.(?P<name>.+)\.(?:(?P<tmp>tmp-\d+-[0-9a-f]+)|(?P<old>old-[0-9a-f]+)|(?P<lock>lock))$")


def _cannot(path: Path, error: OSError) -> OutputError:
    for ancestor in path.parents:
        if ancestor.exists() and not ancestor.is_dir():
            return OutputError(f"cannot write {path}: {ancestor} is a file, not a folder")
    return OutputError(f"cannot write {path}: {error.strerror or error}")


def folder_name(text: str) -> str:
    """``text`` made safe as one folder name (letters, digits, ``.``, ``_``, ``-``)."""
    return _UNSAFE.sub("_", text).strip("._") or "task"


def utc_stamp(now: datetime | None = None) -> str:
    """A sortable UTC timestamp for folder names, e.g. ``20250102T030405.678901Z``."""
    moment = datetime.now(UTC) if now is None else now.astimezone(UTC)
    return moment.strftime("%Y%m%dT%H%M%S.%fZ")


def default_run_dir(task_name: str, root: Path = DEFAULT_OUTPUTS, now: datetime | None = None) -> Path:
    """``<root>/<task name>/<UTC timestamp>/``, the default place of a run."""
    return root / folder_name(task_name) / utc_stamp(now)


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


@contextmanager
def atomic_path(path: Path) -> Iterator[Path]:
    """Yield a fresh temporary sibling of ``path`` to write; on success it is flushed to
    disk and renamed to ``path`` (replacing it), on failure removed."""
    temporary = path.with_name(f".{path.name}.tmp-{os.getpid()}-{secrets.token_hex(4)}")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        os.close(os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644))
    except OSError as error:
        raise _cannot(path, error) from error
    try:
        yield temporary
        fd = os.open(temporary, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(temporary, path)
        _fsync_dir(path.parent)
    except OSError as error:
        temporary.unlink(missing_ok=True)
        raise _cannot(path, error) from error
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


def atomic_write_bytes(path: Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; returns ``path``."""
    with atomic_path(path) as temporary:
        temporary.write_bytes(data)
    return path


class _Lock:
    """An exclusive, non-blocking ``flock`` on ``.<name>.lock`` beside ``target``."""

    def __init__(self, target: Path) -> None:
        self.path = target.with_name(f".{target.name}.lock")
        self._fd: int | None = None

    def try_acquire(self) -> bool:
        """Take the lock; ``False`` if another open file holds it."""
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                return False
            try:
                on_disk = os.stat(self.path)
            except FileNotFoundError:
                os.close(fd)
                continue
            held = os.fstat(fd)
            if (on_disk.st_dev, on_disk.st_ino) != (held.st_dev, held.st_ino):
                os.close(fd)  # the previous holder removed it between our open and flock
                continue
            self._fd = fd
            return True

    def release(self) -> None:
        """Remove the lock file and drop the lock (in that order, so waiters re-check)."""
        if self._fd is None:
            return
        self.path.unlink(missing_ok=True)
        os.close(self._fd)
        self._fd = None


def _clean_leftovers(parent: Path, own_name: str) -> None:
    """Remove what killed runs left in ``parent``; restore a set-aside run whose
    replacement never arrived."""
    leftovers: dict[str, list[tuple[str, Path]]] = {}
    for entry in sorted(parent.iterdir()):
        if match := _LEFTOVER.match(entry.name):
            leftovers.setdefault(match["name"], []).append((str(match.lastgroup), entry))
    for name, entries in leftovers.items():
        lock = _Lock(parent / name)
        if name != own_name and not lock.try_acquire():
            continue  # another process is writing that run right now
        try:
            final = parent / name
            for kind, entry in entries:
                if kind == "lock":
                    continue
                try:
                    if kind == "old" and not final.exists():
                        entry.rename(final)
                    elif entry.is_dir():
                        shutil.rmtree(entry)
                    else:
                        entry.unlink()
                except FileNotFoundError:
                    continue  # its writer finished between our listing and our lock
        finally:
            if name != own_name:
                lock.release()


def _size(entry: Path) -> int | None:
    return entry.lstat().st_size if entry.is_file() and not entry.is_symlink() else None


def _marker_bytes(files: dict[str, int | None]) -> bytes:
    return json.dumps({"kind": _MARKER_KIND, "files": files}, sort_keys=True, indent=2).encode("utf-8") + b"\n"


def _write_marker(staging: Path) -> None:
    """List the staging folder's files (name -> size in bytes) in its marker, flushed to disk."""
    files = {entry.name: _size(entry) for entry in sorted(staging.iterdir()) if entry.name != MARKER_NAME}
    data = _marker_bytes(files)
    fd = os.open(staging / MARKER_NAME, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
    try:
        os.write(fd, data)
        os.fsync(fd)
    finally:
        os.close(fd)


def adopt_into_run(folder: Path, paths: list[Path]) -> None:
    """Record files written later into the published run ``folder`` (exports) in its
    marker, so that ``--force`` still recognises the folder; nothing when ``folder``
    has no marker of this project (a folder of an older version) or a path lies elsewhere."""
    marker = Path(folder) / MARKER_NAME
    try:
        document = json.loads(marker.read_bytes()) if marker.is_file() and not marker.is_symlink() else None
    except (OSError, ValueError):
        return
    if not isinstance(document, dict) or document.get("kind") != _MARKER_KIND:
        return
    files = dict(document.get("files") or {})
    for path in paths:
        if Path(path).parent.resolve() == Path(folder).resolve():
            files[Path(path).name] = _size(Path(path))
    atomic_write_bytes(marker, _marker_bytes(files))


def _not_replaceable(final: Path) -> str | None:
    """Why ``final`` is not a complete earlier run folder that ``--force`` may replace
    (``None`` when it is one)."""
    if final.is_symlink():
        return f"{final} is a symbolic link; --force replaces only a run folder written by plan, not a link"
    refuse = (
        f"--force replaces only a complete earlier run folder written by plan; "
        f"remove {final} yourself or choose another folder"
    )
    marker = final / MARKER_NAME
    try:
        info = marker.lstat()
        if not marker.is_file() or marker.is_symlink() or info.st_size > _MARKER_MAX_BYTES:
            return f"{final} has no readable {MARKER_NAME} marker; {refuse}"
        document = json.loads(marker.read_bytes())
    except (OSError, ValueError):
        entries = sorted(p.name for p in final.iterdir()) if final.is_dir() else []
        what = (
            "is an empty folder" if not entries else f"holds {', '.join(entries[:5])}{' …' if len(entries) > 5 else ''}"
        )
        return f"{final} {what} and no {MARKER_NAME} marker, so it is not a run of plan; {refuse}"
    files = document.get("files") if isinstance(document, dict) else None
    if not isinstance(document, dict) or document.get("kind") != _MARKER_KIND or not isinstance(files, dict):
        return f"{final}/{MARKER_NAME} is not a plan marker; {refuse}"
    present = {p.name for p in final.iterdir()} - {MARKER_NAME}
    extra = sorted(present - set(files))
    if extra:
        return f"{final} holds files that are not the run's own ({', '.join(extra[:5])}); {refuse}"
    for name, size in files.items():
        path = final / name
        if name not in present or path.is_symlink() or not path.is_file() or path.lstat().st_size != size:
            return f"{final}/{name} is missing or was changed since the run wrote it; {refuse}"
    return None


@contextmanager
def _signals_deferred() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back until the block is done: a signal arriving while a run
    is published is delivered just after, when the caller knows whether the run is complete.

    The main thread's handlers are swapped for one that only notes the signal, and the
    noted signals are raised again once the old handlers are back. (Blocking the signals
    in the main thread alone would not do: any other thread — BLAS, numba or the sampler's
    workers — can take a process-directed signal, and Python then runs the handler in the
    main thread at once.) Outside the main thread, where handlers cannot be set, nothing
    is held.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    noted: list[int] = []

    def note(number: int, _frame: object) -> None:
        noted.append(number)

    numbers = (signal.SIGINT, signal.SIGTERM)
    previous = {number: signal.getsignal(number) for number in numbers}
    for number in numbers:
        signal.signal(number, note)
    try:
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, signal.SIG_DFL if handler is None else handler)
        for pending in dict.fromkeys(noted):
            signal.raise_signal(pending)


@contextmanager
def run_directory(
    final: Path, *, force: bool = False, on_publish: Callable[[Path], None] | None = None
) -> Iterator[Path]:
    """Lock ``final``, yield an empty staging folder, and publish it at ``final``.

    Raises :class:`OutputError` when ``final`` names no folder (empty, ``.``, ``..``,
    ``/``), when it exists and ``force`` is false or it is not a complete earlier run
    (see the module's docstring), when another process is writing ``final``, or when
    the location cannot be written. If the body raises, the staging folder is removed
    and ``final`` is left untouched. The marker is written after the body returns.
    """
    final = Path(final)
    if final.name in ("", ".", ".."):
        raise OutputError(
            f"the run folder {str(final)!r} names no new folder (an empty path, '.', '..' or '/'); "
            "give the folder to create, e.g. --out outputs/my-run"
        )
    parent = final.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise _cannot(final, error) from error
    lock = _Lock(final)
    try:
        locked = lock.try_acquire()
    except OSError as error:
        raise _cannot(final, error) from error
    if not locked:
        raise OutputError(f"{final} is being written by another process (lock {lock.path} is held)")
    try:
        _clean_leftovers(parent, final.name)
        exists = final.exists() or final.is_symlink()
        if exists and not final.is_dir() and not final.is_symlink():
            raise OutputError(f"{final} exists and is not a folder; --force replaces only an earlier run folder")
        if exists and not force:
            raise OutputError(f"{final} already exists; choose another folder or pass --force to replace it")
        if exists and (reason := _not_replaceable(final)) is not None:
            raise OutputError(reason)
        staging = parent / f".{final.name}.tmp-{os.getpid()}-{secrets.token_hex(4)}"
        try:
            # Made inside the block that removes it: a signal handled just after the folder is
            # made (SIGTERM raises SystemExit there) must not leave it behind.
            staging.mkdir()
            try:
                yield staging
            except OutputError as error:  # name the file where the user will look for it
                raise OutputError(str(error).replace(str(staging), str(final))) from error
            _write_marker(staging)
            _fsync_dir(staging)
            with _signals_deferred():
                old = None
                if final.exists():
                    old = parent / f".{final.name}.old-{secrets.token_hex(4)}"
                    final.rename(old)
                staging.rename(final)
                _fsync_dir(parent)
                if on_publish is not None:
                    on_publish(final)
            if old is not None:
                shutil.rmtree(old, ignore_errors=True)  # a leftover is cleaned by the next run
        except BaseException:
            shutil.rmtree(staging, ignore_errors=True)
            raise
    except OSError as error:
        raise _cannot(final, error) from error
    finally:
        lock.release()

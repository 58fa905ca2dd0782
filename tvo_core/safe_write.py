"""Saving files that people also edit by hand: atomic, with a backup, never over someone's edit.

A save writes a temporary file beside the target, fsyncs it, keeps the previous version as
``NAME.bak`` and renames the new file into place, so a crash at any instant leaves the old file
or the new one, never a torn one. It refuses to replace a file that changed on disk since it
was read; the caller decides whether to reload, save elsewhere or overwrite.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import os
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from .errors import ConflictError


@dataclass(frozen=True)
class Fingerprint:
    """What a file looked like when it was read: enough to tell that it changed since."""

    size: int
    mtime_ns: int
    sha256: str


def fingerprint_bytes(path: Path, data: bytes) -> Fingerprint:
    stat = path.stat()
    return Fingerprint(stat.st_size, stat.st_mtime_ns, hashlib.sha256(data).hexdigest())


def fingerprint(path: str | os.PathLike) -> Fingerprint | None:
    """The file's fingerprint now, or None if it does not exist."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return None
    return fingerprint_bytes(path, data)


def _fsync_dir(directory: Path) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _write_temp(directory: Path, name: str, data: bytes, mode: int | None) -> Path:
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        if mode is not None:
            os.chmod(tmp, mode)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return Path(tmp)


@contextlib.contextmanager
def locked(path: Path) -> Iterator[None]:
    """Hold an exclusive advisory lock (``fcntl.flock``) on ``.NAME.lock`` beside ``path``, so that
    "is it still as I read it?" and "replace it" happen as one step for every tvo process."""
    lock = path.with_name(f".{path.name}.lock")
    fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # closing releases the lock


def atomic_write(
    path: str | os.PathLike,
    data: bytes,
    *,
    expected: Fingerprint | None = None,
    check: bool = True,
    backup: bool = True,
) -> Fingerprint:
    """Replace ``path`` with ``data`` atomically; returns the new fingerprint.

    With ``check`` (the default) the file must still match ``expected`` (None: must not exist),
    else :class:`ConflictError`. ``backup`` keeps the replaced version as ``NAME.bak``.
    """
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    directory.mkdir(parents=True, exist_ok=True)
    if not check:
        return _replace(path, directory, data, backup)
    with locked(path):  # the check and the rename are one step: no save slips in between
        current = fingerprint(path)
        if current != expected:
            if expected is None:
                raise ConflictError(f"{path}: a file of that name already exists; not overwritten")
            if current is None:
                raise ConflictError(f"{path}: the file was deleted or moved since it was read")
            raise ConflictError(f"{path}: the file changed on disk since it was read; not overwritten")
        return _replace(path, directory, data, backup)


def _replace(path: Path, directory: Path, data: bytes, backup: bool) -> Fingerprint:
    mode = None
    if path.exists():
        mode = path.stat().st_mode & 0o7777
        if backup:
            old = path.read_bytes()
            bak = _write_temp(directory, path.name + ".bak", old, mode)
            os.replace(bak, path.with_name(path.name + ".bak"))
    tmp = _write_temp(directory, path.name, data, mode)
    os.replace(tmp, path)
    _fsync_dir(directory)
    return fingerprint_bytes(path, data)

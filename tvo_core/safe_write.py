"""Saving files that people also edit by hand: atomic, with a backup, never over someone's edit.

A save writes a temporary file beside the target, fsyncs it, keeps the previous version as
``NAME.bak`` and renames the new file into place, so a crash at any instant leaves the old file
or the new one, never a torn one. It refuses to replace a file that changed on disk since it
was read; the caller decides whether to reload, save elsewhere or overwrite.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import hashlib
import os
import stat
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from .errors import ConflictError, ReadOnlyError, WriteError


@dataclass(frozen=True)
class Fingerprint:
    """What a file looked like when it was read: enough to tell that it changed since."""

    size: int
    mtime_ns: int
    sha256: str


def fingerprint_bytes(path: Path, data: bytes) -> Fingerprint:
    info = path.stat()
    return Fingerprint(info.st_size, info.st_mtime_ns, hashlib.sha256(data).hexdigest())


def fingerprint(path: str | os.PathLike[str]) -> Fingerprint | None:
    """The file's fingerprint now, or None if it does not exist."""
    path = Path(path)
    data = _existing_bytes(path)
    return None if data is None else fingerprint_bytes(path, data)


def _existing_bytes(path: Path) -> bytes | None:
    """The bytes of the file about to be replaced, or None when there is none. A FIFO, device or
    socket of that name is refused: reading one would wait for a writer, or never end."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except FileNotFoundError:
        return None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise ReadOnlyError(f"{path}: is not a regular file (a FIFO, a device or a socket); not overwritten")
        with os.fdopen(fd, "rb", closefd=False) as handle:
            return handle.read()
    finally:
        os.close(fd)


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


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _write_temp(directory: Path, name: str, data: bytes, like: os.stat_result | None) -> Path:
    """A fsynced temporary file beside the target, with the target's mode and owner (or, for a
    new file, the mode the umask gives, as editors do). Its name carries our pid, so a later save
    can tell a leftover of a killed writer from a save in progress."""
    import tempfile  # here: only a save needs it, and a one-shot reader need not load it

    fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{name}.{os.getpid()}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, (like.st_mode & 0o7777) if like is not None else 0o666 & ~_umask())
        if like is not None and (like.st_uid, like.st_gid) != (os.getuid(), os.getgid()):
            try:
                os.chown(tmp, like.st_uid, like.st_gid)  # root saving a user's file leaves it theirs
            except PermissionError:
                pass
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return Path(tmp)


def _sweep(directory: Path, name: str) -> None:
    """Remove temporary files that killed writers left beside ``name`` (their pid is gone)."""
    import glob

    for leftover in directory.glob(f".{glob.escape(name)}.*.tmp"):
        parts = leftover.name[len(name) + 2 :].split(".")
        if parts and parts[0].isdigit() and not pid_alive(int(parts[0])):
            leftover.unlink(missing_ok=True)


def pid_alive(pid: object) -> bool:
    """Is there a process with this id (under any user)? For a writer's leftovers, a service's state."""
    if not isinstance(pid, int) or isinstance(pid, bool) or pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # it exists, under another user
    return True


@contextlib.contextmanager
def locked(path: Path) -> Iterator[None]:
    """Hold an exclusive advisory lock (``fcntl.flock``) on ``.NAME.lock`` beside ``path``, so that
    "is it still as I read it?" and "replace it" happen as one step for every tvo process."""
    lock = path.with_name(f".{path.name}.lock")
    try:  # never through a link: a planted ``.NAME.lock`` symlink would make us create its target
        fd = os.open(lock, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK, 0o644)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise ReadOnlyError(f"{lock}: is a symbolic link, not tvo's lock file; not saved") from None
        raise
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise ReadOnlyError(f"{lock}: is not a regular file, so it cannot be tvo's lock file; not saved")
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # closing releases the lock


def atomic_write(
    path: str | os.PathLike[str],
    data: bytes,
    *,
    expected: Fingerprint | None = None,
    check: bool = True,
    backup: bool = True,
    through_links: bool = False,
) -> Fingerprint:
    """Replace ``path`` with ``data`` atomically; returns the new fingerprint.

    With ``check`` (the default) the file must still match ``expected`` (None: must not exist),
    else :class:`ConflictError`. ``backup`` keeps the replaced version as ``NAME.bak``. With
    ``through_links`` a symlink is followed and its target replaced (a schedule kept elsewhere);
    without, the link itself is replaced (an export never writes into another file). A file
    nobody may write (mode 0444) is refused with :class:`ReadOnlyError`, even for root.
    """
    path = Path(path)
    try:
        return _atomic_write(path, data, expected, check, backup, through_links)
    except OSError as exc:
        raise WriteError(f"{path}: cannot write it there: {exc.strerror or exc}") from None


def _atomic_write(
    path: Path, data: bytes, expected: Fingerprint | None, check: bool, backup: bool, through_links: bool
) -> Fingerprint:
    if through_links and path.is_symlink():
        path = Path(os.path.realpath(path))
    directory = path.parent if str(path.parent) else Path(".")
    directory.mkdir(parents=True, exist_ok=True)
    if path.is_dir():
        raise ReadOnlyError(f"{path}: is a folder; give a file name")
    if not check and not backup:  # an export or a published map: nobody else edits it
        return _replace(path, directory, data, backup)
    with locked(path):  # the check and the rename are one step: no save slips in between
        current = fingerprint(path)
        if check and current != expected:
            if expected is None:
                raise ConflictError(f"{path}: a file of that name already exists; not overwritten")
            if current is None:
                raise ConflictError(f"{path}: the file was deleted or moved since it was read")
            raise ConflictError(f"{path}: the file changed on disk since it was read; not overwritten")
        return _replace(path, directory, data, backup)


def _replace(path: Path, directory: Path, data: bytes, backup: bool) -> Fingerprint:
    like = path.stat() if path.exists() and not path.is_symlink() else None
    if like is not None and not like.st_mode & 0o222:
        raise ReadOnlyError(f"{path}: the file is read-only (mode {like.st_mode & 0o777:o}); not overwritten")
    bak = path.with_name(path.name + ".bak")
    if backup and like is not None and (bak.is_symlink() or (bak.exists() and not bak.is_file())):
        raise ReadOnlyError(f"{bak}: is not a regular file, so the backup cannot go there; not saved")
    _sweep(directory, path.name)
    temps: list[Path] = []
    try:
        if backup and like is not None:
            temps.append(_write_temp(directory, bak.name, _existing_bytes(path) or b"", like))
            os.replace(temps[-1], bak)
        temps.append(_write_temp(directory, path.name, data, like))
        os.replace(temps[-1], path)
    finally:
        for tmp in temps:
            tmp.unlink(missing_ok=True)  # renamed ones are gone already; this clears a failed one
    _fsync_dir(directory)
    return fingerprint_bytes(path, data)

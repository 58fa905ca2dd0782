"""Reading the files people hand us: regular files only, and never more than a stated size.

A FIFO, a device such as ``/dev/zero`` or a folder given as a map or a schedule (directly or
through a symlink) is refused before a byte is read, so it can neither hang tvo nor fill its
memory; so is a file larger than its cap. The open itself does not block (``O_NONBLOCK``), in
case a FIFO appears between the check and the open.
"""

from __future__ import annotations

import os
import stat

from .errors import ReadError

#: The caps, stated in the README: far above any real file of each kind.
MAX_MAP_YAML_BYTES = 1 << 20  # a map YAML is a few hundred bytes
MAX_SCHEDULE_BYTES = 16 << 20  # about 100,000 closures
MAX_CALENDAR_BYTES = 16 << 20  # a shared calendar of many years of events is a few megabytes
MAX_IMAGE_BYTES = 512 << 20  # a 64 M-cell map as ASCII PGM is about 256 MB


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def check_regular(path: str | os.PathLike[str], cap: int) -> int:
    """The size of ``path`` if it is a regular file (after symlinks) of at most ``cap`` bytes."""
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise ReadError(path, "file not found") from None
    except OSError as exc:
        raise ReadError(path, f"cannot read: {exc.strerror or exc}") from None
    if not stat.S_ISREG(info.st_mode):
        raise ReadError(path, f"is {_kind(info.st_mode)}, not a file tvo can read")
    if info.st_size > cap:
        raise ReadError(path, f"is {info.st_size:,} bytes, more than the {cap:,} tvo reads for this kind of file")
    return info.st_size


def read_regular(path: str | os.PathLike[str], cap: int) -> bytes:
    """The bytes of ``path``, a regular file of at most ``cap`` bytes; :class:`ReadError` else."""
    check_regular(path, cap)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except OSError as exc:
        raise ReadError(path, f"cannot read: {exc.strerror or exc}") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):  # swapped for something else since the check
            raise ReadError(path, f"is {_kind(info.st_mode)}, not a file tvo can read")
        with os.fdopen(fd, "rb", closefd=False) as handle:
            data = handle.read(cap + 1)
    finally:
        os.close(fd)
    if len(data) > cap:
        raise ReadError(path, f"is more than the {cap:,} bytes tvo reads for this kind of file")
    return data

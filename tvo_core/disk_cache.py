"""Arrays worked out from a file's content, kept in the user's cache folder for the next process.

A one-shot command (``tvo plan``, ``tvo check``) decodes the map's image in every fresh process,
and importing Pillow to do it costs more than the decoding. The cells are kept here instead,
under a hash of the image's bytes and of how they were read (:mod:`tvo_core.maps.mapio`), so an
edited map is simply another key, never a stale entry.

An entry carries the name it was stored under and a hash of its own content, and is checked
against both when read: a cell read wrongly could open a wall, so a damaged entry, or one moved
under another name, is worked out again, never used; so is one that is not a plain numeric array.
The folder is used only when it is this user's alone (:mod:`.private_folder`): an entry planted
by someone who may write it could be consistent with itself and still wrong. The folder is
``$XDG_CACHE_HOME/tvo`` (``~/.cache/tvo``), or ``TVO_CACHE_DIR``; ``TVO_CACHE_DIR=off`` turns the
cache off. It is a cache and nothing more: a folder that cannot be written, a file that does
not read, a full disk, all mean "work it out again", never an error. Entries are written as every
file tvo writes is (:func:`tvo_core.safe_write.atomic_write`), so processes sharing the folder
never read half of one, and the least recently used go once a kind holds more than
:data:`MAX_BYTES`.
"""

from __future__ import annotations

import hashlib
import os
import re
from pathlib import Path

import numpy as np

from .errors import TvoError
from .private_folder import private_folder
from .safe_write import atomic_write

#: The most bytes one kind of entry may keep on disk; past it the least recently used go.
MAX_BYTES = 512 << 20
MAGIC = b"tvo-cache-3\n"
_DIGEST = 32  # SHA-256: computed in hardware on most CPUs, twice as fast here as BLAKE2
_NAME = 64  # the entry's own name (a hex SHA-256, as key() makes), kept inside it
_HEAD = len(MAGIC) + _NAME + 8 + 8 + 8 + _DIGEST  # magic, name, dtype, height, width, digest
_NAME_PATTERN = re.compile(r"[0-9a-f]{64}")
#: The element types an entry may hold: plain numbers (never objects, which numpy would unpickle).
DTYPES = frozenset(np.dtype(t).str for t in ("i1", "u1", "i2", "u2", "i4", "u4", "i8", "u8", "f4", "f8", "?"))


def folder() -> Path | None:
    """Where entries live, or None when the cache is off."""
    chosen = os.environ.get("TVO_CACHE_DIR")
    if chosen is not None:
        return None if chosen.strip().lower() in ("", "off", "0", "no") else Path(chosen)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "tvo"


_trusted: dict[Path, bool] = {}


def _trusted_root() -> Path | None:
    """The folder, made private if missing; None when it is off or someone else may write it
    (asked once per folder and process)."""
    root = folder()
    if root is None:
        return None
    if root not in _trusted:
        _trusted[root] = private_folder(root)
    return root if _trusted[root] else None


def key(*parts: bytes) -> str:
    """A name for what ``parts`` (in order) determine."""
    digest = hashlib.sha256()
    for part in parts:
        digest.update(len(part).to_bytes(8, "little"))
        digest.update(part)
    return digest.hexdigest()


def _digest(payload: bytes | memoryview) -> bytes:
    return hashlib.sha256(payload).digest()


def _path(kind: str, name: str) -> Path | None:
    root = _trusted_root()
    if root is None or not _NAME_PATTERN.fullmatch(name):
        return None
    return root / kind / name


def load(kind: str, name: str) -> np.ndarray | None:
    """The 2-D array kept under ``name``, writable and the caller's own; None when there is none
    or it does not check out."""
    path = _path(kind, name)
    if path is None:
        return None
    try:
        with open(path, "rb") as handle:
            data = bytearray(handle.read())
    except OSError:
        return None
    if len(data) < _HEAD or not data.startswith(MAGIC):
        return None
    at = len(MAGIC)
    if bytes(data[at : at + _NAME]) != name.encode("ascii"):  # moved here from another name
        return None
    at += _NAME
    text = bytes(data[at : at + 8]).rstrip(b"\0")
    if text.decode("ascii", "replace") not in DTYPES:
        return None
    dtype = np.dtype(text.decode("ascii"))
    height = int.from_bytes(data[at + 8 : at + 16], "little")
    width = int.from_bytes(data[at + 16 : at + 24], "little")
    digest = bytes(data[at + 24 : at + 24 + _DIGEST])
    payload = memoryview(data)[_HEAD:]
    if len(payload) != height * width * dtype.itemsize or _digest(payload) != digest:
        return None
    try:
        os.utime(path)  # recently used: among the last to go
    except OSError:
        pass
    return np.frombuffer(data, dtype, offset=_HEAD).reshape(height, width)


def store(kind: str, name: str, array: np.ndarray) -> bool:
    """Keep the 2-D ``array`` under ``name``; False (and the cache as it was) when that fails."""
    path = _path(kind, name)
    if path is None:
        return False
    if array.dtype.str not in DTYPES or array.ndim != 2:
        return False
    payload = np.ascontiguousarray(array).tobytes()
    height, width = array.shape
    head = MAGIC + name.encode("ascii") + array.dtype.str.encode("ascii").ljust(8, b"\0")
    head += height.to_bytes(8, "little") + width.to_bytes(8, "little") + _digest(payload)
    try:  # whole or not at all, a temporary file per writer: the project's one way to replace a file
        atomic_write(path, head + payload, check=False, backup=False)
    except TvoError:
        return False
    _evict(path.parent)
    return True


def _evict(where: Path) -> None:
    try:
        entries = []
        for entry in os.scandir(where):
            if not entry.name.startswith("."):
                info = entry.stat()
                entries.append((info.st_mtime, info.st_size, entry.path))
    except OSError:
        return
    total = sum(size for _, size, _ in entries)
    for _, size, name in sorted(entries):
        if total <= MAX_BYTES:
            return
        try:
            os.unlink(name)
        except OSError:
            continue
        total -= size

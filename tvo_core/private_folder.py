"""Folders tvo loads from without checking each file: only ones no other user can write.

numba unpickles the index files of its cache folder, and the decoded-map cache hands its cells
to the planner: a file another user could plant there would run their code, or open a wall. So
such a folder is used only when it is a real folder (not a symlink), owned by this user, and not
writable by its group or others; when missing it is made so (mode 0700).
"""

from __future__ import annotations

import os
import stat
from pathlib import Path


def is_private(path: Path) -> bool:
    """Is ``path`` a folder (not a symlink to one) of ours that no one else may write?"""
    try:
        info = os.lstat(path)
    except OSError:
        return False
    if not stat.S_ISDIR(info.st_mode):
        return False
    owner_ok = not hasattr(os, "getuid") or info.st_uid == os.getuid()
    return owner_ok and not info.st_mode & (stat.S_IWGRP | stat.S_IWOTH)


def private_folder(path: Path) -> bool:
    """Make ``path`` (mode 0700) if it is missing; then say whether it :func:`is_private`. An
    existing folder is never loosened or taken over: if it is not ours alone, the answer is no."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.mkdir(mode=0o700)
    except FileExistsError:
        pass
    except OSError:
        return False
    return is_private(path)

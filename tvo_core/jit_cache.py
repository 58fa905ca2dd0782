"""Where numba keeps the compiled kernels, decided before numba is imported.

numba caches beside the source (``__pycache__``) or in the user's cache folder, and gives up with
``RuntimeError: cannot cache function ...: no locator available`` when neither can be written: a
read-only install with a read-only HOME. Then tvo points numba at a folder of its own in the
temporary directory (``NUMBA_CACHE_DIR``) and says so once; kernels compile on first use there.
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

_done = False


def _writable(folder: Path) -> bool:
    """Can files be made in ``folder`` (or, if it does not exist yet, in its nearest parent)?"""
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    return os.access(folder, os.W_OK | os.X_OK)


def user_cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "numba"


def ensure(package_dir: Path | None = None) -> str | None:
    """Give numba a writable cache folder when it would find none; returns the folder chosen
    (None: numba's own choice stands). Call before the first ``import numba``."""
    global _done
    if _done or os.environ.get("NUMBA_CACHE_DIR"):
        return None
    _done = True
    here = package_dir or Path(__file__).resolve().parent / "planning" / "__pycache__"
    if _writable(here) or _writable(user_cache_dir()):
        return None
    folder = Path(tempfile.gettempdir()) / f"tvo-numba-{os.getuid() if hasattr(os, 'getuid') else 'user'}"
    folder.mkdir(mode=0o700, exist_ok=True)
    os.environ["NUMBA_CACHE_DIR"] = str(folder)
    if "numba" in sys.modules:  # imported already: its config was read; set it there too
        import numba

        setattr(numba.config, "CACHE_DIR", str(folder))  # noqa: B010 - numba has no stubs for its config
    print(f"tvo: the install and HOME are read-only; compiled kernels are cached in {folder}", file=sys.stderr)
    return str(folder)

"""numba, set up once for tvo's kernels: where it caches them, and a leaner first load.

Kernel modules take ``njit`` from here, not from numba, so both happen before numba is used.

numba caches beside the source (``__pycache__``) or in the user's cache folder, and gives up with
``RuntimeError: cannot cache function ...: no locator available`` when neither can be written: a
read-only install with a read-only HOME. Then tvo points numba at a folder of its own in the
temporary directory (``NUMBA_CACHE_DIR``) and says so once; kernels compile on first use there.
That folder is used only if it is this user's alone (:mod:`.private_folder`): numba unpickles
what it finds there, so a folder someone else made first is passed over for a fresh one.

The first kernel call loads numba's array support, which asks ``scipy.linalg`` whether a BLAS
is there: a fifth of a second of imports in every fresh process (``benchmarks/bench_tricks.py``),
for linear algebra that no tvo kernel does. tvo loads that support with ``scipy.linalg`` hidden, so numba records "no BLAS" and moves
on; ``scipy.linalg`` imports normally afterwards for anyone who wants it.
"""

from __future__ import annotations

import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

from .private_folder import private_folder

Kernel = TypeVar("Kernel", bound=Callable[..., Any])

_done = False


def _writable(folder: Path) -> bool:
    """Can files be made in ``folder`` (or, if it does not exist yet, in its nearest parent)? Tried,
    not asked: ``os.access`` says yes to root on a folder whose writes will fail all the same."""
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    try:
        handle, probe = tempfile.mkstemp(dir=folder, prefix=".tvo-probe-")
    except OSError:
        return False
    os.close(handle)
    os.unlink(probe)
    return True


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
    uid = os.getuid() if hasattr(os, "getuid") else "user"
    folder = Path(tempfile.gettempdir()) / f"tvo-numba-{uid}"
    if not private_folder(folder):
        # Someone else made it, or may write it: numba would unpickle what they put there.
        print(f"tvo: {folder} is not this user's alone; not using it", file=sys.stderr)
        folder = Path(tempfile.mkdtemp(prefix=f"tvo-numba-{uid}-"))  # fresh and private (0700)
    os.environ["NUMBA_CACHE_DIR"] = str(folder)
    if "numba" in sys.modules:  # imported already: its config was read; set it there too
        import numba

        setattr(numba.config, "CACHE_DIR", str(folder))  # noqa: B010 - numba has no stubs for its config
    print(f"tvo: the install and HOME are read-only; compiled kernels are cached in {folder}", file=sys.stderr)
    return str(folder)


def _load_array_support_without_blas() -> None:
    if "numba.np.arraymath" in sys.modules:
        return
    hide = "scipy.linalg" not in sys.modules
    if hide:
        sys.modules["scipy.linalg"] = None  # type: ignore[assignment]  # import raises ImportError
    try:
        import numba.np.arraymath  # noqa: F401  # its BLAS probe finds none and says so
    finally:
        if hide and sys.modules.get("scipy.linalg", 0) is None:
            del sys.modules["scipy.linalg"]


def njit(**options: Any) -> Callable[[Kernel], Kernel]:
    """numba's ``njit(**options)``, with the cache folder chosen and the array support loaded
    first. Typed as giving back the function it compiles: a dispatcher is called the same way."""
    ensure()
    _load_array_support_without_blas()
    from numba import njit as numba_njit

    decorate: Callable[[Kernel], Kernel] = numba_njit(**options)
    return decorate

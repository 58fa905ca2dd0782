"""The jump point search compiled ahead of time, when the install could build it.

A fresh process that plans once (``tvo plan``, the console's first route) would otherwise spend
most of its time importing numba and loading its cached kernels (about 0.5 s), not searching.
``pip install`` builds the kernels of :mod:`._jps` into a C extension with ``numba.pycc``
(see ``setup.py``); the extension needs only numpy, so planning loads it in milliseconds.

The extension is named after a hash of the kernel sources and of the signatures it was built
with, so a kernel edited after the install never runs stale: the name no longer matches and
tvo falls back to numba's just-in-time kernels, which are the same code. Without a C compiler
the install goes on without the extension, and tvo plans the same way, only slower to start.
"""

from __future__ import annotations

import hashlib
import importlib
from pathlib import Path
from types import ModuleType
from typing import Any

HERE = Path(__file__).resolve().parent
SOURCES = (
    "_jps.py",
    "_astar.py",
    "_timed.py",
    "_guided.py",
    "_field.py",
    "_field_state.py",
    "_compiled.py",
)  # the kernels, and these signatures
#: Exported kernels: the module each comes from and its numba signature (arrays C-contiguous
#: where the callers make them so; ``A`` layout where a kernel hands back a view).
KERNELS = {
    "jps": (
        "_jps",
        "UniTuple(i8, 2)(u1[:, ::1], i2[:, :, ::1], i8, i8, i8, i8, i4[::1], f8[::1], u1[::1], i4[::1],"
        " f8[::1], f8[::1], i8[::1], i8[::1])",
    ),
    "trace": ("_jps", "i8[:, ::1](i4[::1], i8, i8)"),
    "timed_astar": (
        "_timed",
        "UniTuple(i8, 2)(u1[:, ::1], f8[:, ::1], f8, i8, i8, i8, i8, i8[::1], f8[::1], f8[::1], i8[::1])",
    ),
    "astar_trace": ("_astar", "i8[:, ::1](i8[::1], i8, i8)"),
    "guided_astar": (
        "_guided",
        "UniTuple(i8, 2)(u1[:, ::1], f8[:, ::1], i8, i8, i8, i8, i8[::1], f8[::1], u1[::1], f8[::1], f8[::1], i8[::1],"
        " i8[::1])",
    ),
    "distance_field": ("_field", "f8[:, :](u1[:, ::1], i8, i8, i8[:, ::1])"),
    "settle": ("_field", "void(u1[::1], f8[::1], i8, i8, i8)"),
    "descend": ("_field", "i8[::1](f8[:, :], u1[:, ::1], i8, i8)"),
}
_loaded: list[ModuleType | None] = []


def module_name() -> str:
    """The extension's name for the kernel sources as they are now."""
    digest = hashlib.sha256()
    for name in SOURCES:
        digest.update((HERE / name).read_bytes())
    return f"_jps_aot_{digest.hexdigest()[:16]}"


def load() -> ModuleType | None:
    """The compiled kernels (see :data:`KERNELS`) if the install built them for these sources."""
    if not _loaded:
        try:
            _loaded.append(importlib.import_module(f"{__package__}.{module_name()}"))
        except Exception:  # noqa: BLE001 - absent, stale or built for another numpy: numba's kernels serve
            _loaded.append(None)
    return _loaded[0]


def kernel(name: str) -> Any:
    """One kernel of :data:`KERNELS`: compiled ahead of time if it was, else numba's."""
    ahead = load()
    if ahead is not None:
        return getattr(ahead, name)
    return getattr(importlib.import_module(f"{__package__}.{KERNELS[name][0]}"), name)


def build(output_dir: Path) -> Path:
    """Compile the kernels into ``output_dir`` (this imports numba: for the install only)."""
    from unittest import mock

    pycc: Any = importlib.import_module("numba.pycc")  # untyped: its names are Any here
    CC, compiler = pycc.CC, pycc.compiler
    Flags: Any = compiler.Flags

    class KernelFlags(Flags):
        """As the kernels' own ``njit`` flags: the GIL released (the console plans in a worker
        while it draws) and numpy's error model. pycc takes no flags, so its own are replaced."""

        def __init__(self, *args: object, **kwargs: object) -> None:
            super().__init__(*args, **kwargs)
            options: Any = self  # numba types these as its Option descriptors
            options.release_gil = True
            options.error_model = "numpy"

    cc = CC(module_name())
    cc.output_dir = str(output_dir)
    cc.verbose = False
    for name, (module, signature) in KERNELS.items():
        cc.export(name, signature)(getattr(importlib.import_module(f"{__package__}.{module}"), name).py_func)
    with mock.patch.object(compiler, "Flags", KernelFlags):
        cc.compile()
    return output_dir / module_name()

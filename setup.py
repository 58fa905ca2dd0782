"""Build step: tvo's jump point search compiled ahead of time (tvo_core/planning/_compiled.py).

Everything else is declared in pyproject.toml. The kernels are compiled by ``numba.pycc`` into
a C extension that needs only numpy at run time, so a fresh process plans without importing
numba. If that fails (no C compiler, say), the install goes on without it and tvo uses numba's
just-in-time kernels, the same code: slower to start, as fast once started.
"""

from __future__ import annotations

import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


class BuildKernels(build_ext):
    """Compile the kernels with numba.pycc instead of C sources of our own."""

    def run(self) -> None:
        here = self.inplace or getattr(self, "editable_mode", False)
        target = ROOT / "tvo_core" / "planning" if here else Path(self.build_lib) / "tvo_core" / "planning"
        target.mkdir(parents=True, exist_ok=True)
        sys.path.insert(0, str(ROOT))
        try:
            from tvo_core.planning import _compiled

            for stale in target.glob("_jps_aot_*"):
                stale.unlink()
            _compiled.build(target)
            self._built = [str(p) for p in target.glob(_compiled.module_name() + ".*")]
            print(f"tvo: jump point search compiled ahead of time in {target}")
        except Exception as exc:  # noqa: BLE001 - any failure leaves the just-in-time kernels
            self._built = []
            print(f"tvo: not compiled ahead of time ({exc}); numba compiles the kernels on first use")
        finally:
            sys.path.remove(str(ROOT))

    def get_outputs(self) -> list[str]:
        return list(getattr(self, "_built", []))


# A placeholder the build step replaces: it makes the wheel platform-specific, as it is.
setup(ext_modules=[Extension("tvo_core.planning._jps_aot", sources=[])], cmdclass={"build_ext": BuildKernels})

"""Test settings: hypothesis is derandomized on CI so a landing never depends on luck.

Locally it explores afresh on each run; TVO_FUZZ=N runs N examples per fuzzed property.
"""

import os

from hypothesis import settings

# Tests never read or fill the user's cache of decoded maps; the cache's own tests point it at
# a folder of their own. Set here, so processes the tests start inherit it too.
os.environ["TVO_CACHE_DIR"] = "off"

settings.register_profile("ci", derandomize=True, deadline=None)
if os.environ.get("CI"):
    settings.load_profile("ci")


def pytest_configure(config) -> None:
    """Compile tvo's own modules once, before any test starts a ``tvo`` process: with
    ``PYTHONDONTWRITEBYTECODE`` set (as on this machine and CI) no process writes them, so every
    process the tests start compiled all of tvo from source again (about a second each)."""
    if hasattr(config, "workerinput"):  # an xdist worker: the controller has done it
        return
    import compileall
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    for package in ("tvo_core", "tvo_tui"):
        compileall.compile_dir(root / package, quiet=1, workers=1)


def pytest_sessionstart(session) -> None:
    from .pilot_waits import wait_on_queues_not_cpu

    wait_on_queues_not_cpu()

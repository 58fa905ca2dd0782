"""Test settings: hypothesis is derandomized on CI so a landing never depends on luck.

Locally it explores afresh on each run; TVO_FUZZ=N runs N examples per fuzzed property.
"""

import gc
import os

from hypothesis import settings

# Tests never read or fill the user's cache of decoded maps; the cache's own tests point it at
# a folder of their own. Set here, so processes the tests start inherit it too.
os.environ["TVO_CACHE_DIR"] = "off"

# Collect cyclic garbage less often in the test processes. Each pilot test builds a console
# whose widgets, styles and strips survive a young collection or two and then die together:
# at Python's default (700, 10, 10) a worker spent a quarter of tests/test_console.py in the
# collector (68 full collections of ~0.3 s each); at 50,000 young objects, under a tenth (7),
# for about 0.5 GB more at its peak. The console and the service keep Python's default.
gc.set_threshold(50_000, 10, 10)

# No deadline anywhere: hypothesis fails an example that takes over 200 ms of wall time by
# default, and on a busy machine a file written and synced can (a test then fails on load,
# not on a fault). CI (CI=true, which .ci/run sets) also draws the same examples every run.
settings.register_profile("local", deadline=None)
settings.register_profile("ci", derandomize=True, deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "local")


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


def pytest_sessionfinish(session) -> None:
    """Collect here the garbage that pytest collects at exit, then freeze what is left. At exit
    pytest collects five times over to find exceptions raised in ``__del__``; each pass walks the
    whole heap of a worker that ran a few hundred tests, and on a busy machine the five took
    longer than the 5 s that xdist's controller allows a finished worker before it interrupts it
    (a KeyboardInterrupt, reported as an unraisable exception). Here, the worker has not yet said
    it is finished; what the passes find is still reported (pytest's hook is in place), and its
    own five at exit walk only what is made after this. Two passes here, not five (each walks a
    worker's whole heap, about a second at the end of a run): the second finds what the first's
    finalizers let go; what a third would is frozen with the rest as the process ends."""
    for _ in range(2):
        gc.collect()
    gc.freeze()


#: Test files that spend most of their time waiting on real processes (Chromium, ``tvo serve``'s
#: clocks, hooks and settling edits), handed to the workers first. At the end of a run they left
#: a core idle while one worker waited out the browser and the service; first, their waits
#: overlap the CPU-bound tests. Same tree, same hour, alternating: 117 to 125 s against 131 to
#: 149 s on 2 quiet cores (docs/performance.md).
WAITING_FIRST = ("test_web.py", "test_serve.py")


def pytest_collection_modifyitems(session, config, items) -> None:
    """Every worker collects alike and xdist's controller hands out tests in this order."""
    items.sort(key=lambda item: item.path.name not in WAITING_FIRST)  # stable: file order kept within

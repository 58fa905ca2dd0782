"""Waking the service when the schedule file changes."""

from __future__ import annotations

import threading
from dataclasses import dataclass
from pathlib import Path

#: How often watchfiles' loop looks for collected changes (and Python signals): the cost of
#: waiting (a few wake-ups a second) against how soon an edit is seen (within about this long).
STEP_MS = 200


@dataclass
class Watcher:
    """Wakes the service when the schedule file changes (inotify through watchfiles, no polling).

    A daemon thread that blocks in watchfiles' Rust side, the GIL released, until the folder
    changes: no stop event to poll, so it costs nothing while nothing happens, and it ends with
    the process."""

    path: Path
    wake: threading.Event

    def start(self) -> threading.Thread:
        thread = threading.Thread(target=self._watch, name="tvo-watch", daemon=True)
        thread.start()
        return thread

    def _watch(self) -> None:
        from watchfiles import watch

        target = self.path.resolve()
        # Watch the folder (not recursively): editors and git replace a file by renaming another over it.
        for _ in watch(
            target.parent,
            watch_filter=lambda _change, p: Path(p) == target,
            recursive=False,
            debounce=50,
            step=STEP_MS,
            rust_timeout=0,
            yield_on_timeout=False,
        ):
            self.wake.set()

"""Waking the service when the schedule file (or a calendar file beside it) changes."""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, field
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
    #: Other files in the schedule's folder whose change is an edit (its ``ical:`` calendars),
    #: asked on each change; one elsewhere is seen by the service's look on every wake-up.
    also: Callable[[], list[Path]] = field(default=lambda: [])

    def start(self) -> threading.Thread:
        thread = threading.Thread(target=self._watch, name="tvo-watch", daemon=True)
        thread.start()
        return thread

    def _watch(self) -> None:
        from watchfiles import watch

        target = self.path.resolve()

        def wanted(_change: object, path: str) -> bool:
            found = Path(path)
            return found == target or found in {p.resolve() for p in self.also()}

        # Watch the folder (not recursively): editors and git replace a file by renaming another over it.
        for _ in watch(
            target.parent,
            watch_filter=wanted,
            recursive=False,
            debounce=50,
            step=STEP_MS,
            rust_timeout=0,
            yield_on_timeout=False,
        ):
            self.wake.set()

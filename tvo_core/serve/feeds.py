"""The calendar feeds (``ical: https://...``) a running ``tvo serve`` follows.

Each feed's last good copy is kept on disk in the output folder (``feeds/<key>.ics``, with what
was last heard of it in ``feeds/<key>.json``), and the schedule is always checked against that
copy, never against the network: a feed that fails, times out or turns to garbage leaves the
closures it gave in force, and a restart without a network applies them too.

A thread of its own re-reads every feed at an interval with a conditional GET (ETag and
Last-Modified, so an unchanged feed costs a 304); a new copy is checked as the schedule's
calendars are (:func:`~..schedules.calendar_in.read_calendar`) before it replaces the old one,
and the service is woken to apply it.
"""

from __future__ import annotations

import hashlib
import json
import threading
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from datetime import datetime, tzinfo
from pathlib import Path
from typing import Any

from ..errors import CalendarError, ReadError, WriteError
from ..reading import MAX_CALENDAR_BYTES, read_regular
from ..safe_write import atomic_write
from ..schedules.calendar_in import is_url, read_calendar
from ..schedules.feeds import Fetched, fetch, read_source
from ..schedules.schedule import Schedule
from ..schedules.timeparse import iso

#: Seconds between two reads of a feed (``--feed-interval``): a calendar edited in the morning
#: reaches the robots within this long.
FEED_INTERVAL_S = 900.0
#: The last good copies' folder, in the service's output folder.
FEEDS_FOLDER = "feeds"
#: /healthz fails once a feed has failed this many reads running (one failure is a blip).
FEED_UNHEALTHY_AFTER = 3


@dataclass(frozen=True)
class FeedState:
    """What was last heard of a feed; ``copy_sha256`` names the copy in force (None: none yet)."""

    url: str
    etag: str | None = None
    last_modified: str | None = None
    checked: str | None = None  # when it was last read (ISO, the service's clock)
    changed: str | None = None  # when the copy in force was taken
    copy_sha256: str | None = None
    error: str | None = None  # why the last read did not give a new copy, or None
    failures: int = 0  # reads failed running

    def as_json(self) -> dict[str, Any]:
        return asdict(self)


def feed_urls(schedule: Schedule) -> list[str]:
    """The URLs the schedule's windows read, in the order they appear, each once."""
    return [f.location for f in schedule.calendars() if is_url(f.location)]


def calendar_files(schedule: Schedule) -> list[Path]:
    """The .ics files (not URLs) the schedule's windows read: the service watches them."""
    return [Path(f.location) for f in schedule.calendars() if not is_url(f.location)]


_TEXT_FIELDS = ("etag", "last_modified", "checked", "changed", "copy_sha256", "error")


def kept_copy(folder: Path, url: str) -> bytes | None:
    """The last good copy of ``url`` kept in ``folder``, or None if there is none."""
    try:
        return read_regular(folder / f"{feed_key(url)}.ics", MAX_CALENDAR_BYTES)
    except ReadError:
        return None


def feed_key(url: str) -> str:
    """The name of a feed's files in the folder: the URL may hold anything a file name may not."""
    return hashlib.sha256(url.encode("utf-8")).hexdigest()[:16]


class Feeds:
    """The feeds' last good copies and states, in ``folder``; safe to use from two threads."""

    def __init__(self, folder: Path, now: Callable[[], datetime], tz: Callable[[], tzinfo]) -> None:
        self.folder = folder
        self.now, self.tz = now, tz
        self.lock = threading.Lock()
        self.fetch: Callable[..., Fetched] = fetch  # a test's stand-in may answer instead

    def _copy(self, url: str) -> Path:
        return self.folder / f"{feed_key(url)}.ics"

    def state(self, url: str) -> FeedState:
        try:
            data = json.loads(read_regular(self.folder / f"{feed_key(url)}.json", 1 << 20))
            if isinstance(data, dict) and data.get("url") == url:
                text = {k: v if isinstance(v := data.get(k), str) else None for k in _TEXT_FIELDS}
                failures = data.get("failures")
                return FeedState(url, **text, failures=failures if isinstance(failures, int) else 0)
        except (OSError, ValueError, TypeError, ReadError):
            pass
        return FeedState(url)

    def _save(self, state: FeedState, body: bytes | None = None) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        if body is not None:
            atomic_write(self._copy(state.url), body, check=False, backup=False)
        data = json.dumps(state.as_json(), indent=2).encode("utf-8") + b"\n"
        atomic_write(self.folder / f"{feed_key(state.url)}.json", data, check=False, backup=False)

    def read(self, location: str) -> bytes:
        """The schedule's reader: a URL is its last good copy (fetched now if there is none yet)."""
        if not is_url(location):
            return read_source(location)
        if not self._copy(location).exists():
            self.refresh(location)
        kept = kept_copy(self.folder, location)
        if kept is None:
            why = self.state(location).error or "it was never read"
            raise CalendarError(
                f"calendar feed {location}: there is no good copy of it yet in {self.folder} ({why})"
            ) from None
        return kept

    def _stamp(self) -> str:
        return iso(self.now(), self.tz())

    def refresh(self, url: str) -> bool:
        """Read ``url`` again; True if a new good copy replaced the one in force."""
        with self.lock:
            state = self.state(url)
            have_copy = state.copy_sha256 is not None and self._copy(url).exists()
            try:
                got = self.fetch(
                    url,
                    etag=state.etag if have_copy else None,
                    last_modified=state.last_modified if have_copy else None,
                )
                if got.status == 304 or got.body is None:
                    state = replace(state, checked=self._stamp(), error=None, failures=0)
                    self._save(state)
                    return False
                sha = hashlib.sha256(got.body).hexdigest()
                if have_copy and sha == state.copy_sha256:
                    state = replace(state, etag=got.etag, last_modified=got.last_modified, checked=self._stamp())
                    self._save(replace(state, error=None, failures=0))
                    return False
                read_calendar(url, got.body, url)  # a broken feed never replaces a good copy
            except CalendarError as exc:
                kept = " (the last good copy stays in force)" if have_copy else ""
                self._save(replace(state, checked=self._stamp(), error=f"{exc}{kept}", failures=state.failures + 1))
                return False
            stamp = self._stamp()
            new = FeedState(url, got.etag, got.last_modified, stamp, stamp, sha, None, 0)
            try:
                self._save(new, got.body)
            except WriteError as exc:
                self._save(replace(state, checked=stamp, error=str(exc), failures=state.failures + 1))
                return False
            return True

    def refresh_all(self, urls: list[str]) -> bool:
        """Read every feed; True if any of them gave a new copy."""
        changed = False
        for url in urls:
            try:
                changed = self.refresh(url) or changed
            except (OSError, WriteError):  # the folder taken away: said in the state, tried again next time
                continue
        return changed

    def states(self, urls: list[str]) -> list[dict[str, Any]]:
        return [self.state(url).as_json() for url in urls]


def kept_or_read(folder: Path) -> Callable[[str], bytes]:
    """A reader that answers a URL with the copy a service keeps in ``folder`` when there is one
    (the check before ``tvo serve`` starts must pass offline if the service would), else reads it."""

    def read(location: str) -> bytes:
        kept = kept_copy(folder, location) if is_url(location) else None
        return kept if kept is not None else read_source(location)

    return read


class FeedPoller:
    """Re-reads the feeds at once and then every ``interval_s`` real seconds, in a daemon thread;
    ``on_read(changed)`` is called from that thread after each round that read a feed."""

    def __init__(
        self, feeds: Feeds, urls: Callable[[], list[str]], interval_s: float, on_read: Callable[[bool], None]
    ) -> None:
        self.feeds, self.urls, self.interval_s, self.on_read = feeds, urls, interval_s, on_read
        self.stopping = threading.Event()

    def start(self) -> threading.Thread:
        thread = threading.Thread(target=self._run, name="tvo-feeds", daemon=True)
        thread.start()
        return thread

    def _run(self) -> None:
        while not self.stopping.is_set():
            urls = self.urls()
            if urls:
                self.on_read(self.feeds.refresh_all(urls))
            self.stopping.wait(self.interval_s)

    def stop(self) -> None:
        self.stopping.set()

"""``tvo serve``: apply the schedule to running robots, on time, with nobody awake.

At start and at every instant at which the set of active closures changes, the service publishes
the Nav2 keepout mask (and, if asked, the merged map) into its output folder, runs the operator's
hook so the robots reload it, and records what it did:

* ``state.json``: what holds now (``at``, ``active``, ``next_change``, the schedule applied and its
  sha256, and ``error``: why the latest edit of the file was not applied, or null);
* ``applied.jsonl``: one line per application, appended and flushed: the audit trail of what was
  closed, when, and whether the robots were told.

The schedule file is watched; a good edit is applied at once, a bad one is refused and the last
good schedule stays in force. Restarted after a crash, the service applies what holds now, and
adds nothing to the log when the state on disk already says so.

The service never reads the wall clock: a :class:`Clock` is passed in (the command line brings the
real one, or a simulated one for trials), and it sleeps until the next change or a file edit.

Reading the schedule and its map is :mod:`.loading`'s, the log :mod:`.audit`'s, the hook
:mod:`.hook`'s and HTTP :mod:`.http`'s. What is left is over 400 lines because it is one state
(the applied state, the retry, the edit settling, the clock last read) under one lock, and the
loop, applying, edits, clock jumps and what ``state.json`` and ``/healthz`` say all read it.
"""

from __future__ import annotations

import json
import os
import stat
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from datetime import datetime, timedelta, timezone, tzinfo
from pathlib import Path
from typing import Any, Protocol

from ..errors import HorizonError, TvoError, WriteError
from ..maps.grid import OccupancyGrid
from ..maps.nav2_rules import Rules
from ..nav2.masks import effective_map, keepout_mask
from ..nav2.publish import publish, published_name
from ..nav2.speed_mask import encoding_for, schedule_unit, speed_mask
from ..safe_write import atomic_write
from ..schedules.closure import Closure
from ..schedules.timeline import active, next_change, timeline
from ..schedules.timeparse import iso
from .audit import MAX_LOG_BYTES, AuditLog
from .feeds import FEED_INTERVAL_S, FEED_UNHEALTHY_AFTER, FEEDS_FOLDER, FeedPoller, Feeds, calendar_files, feed_urls
from .hook import HookResult, run_hook, system_reason
from .loading import Loaded, file_sha256, load_site, schedule_bytes, stamp_of

#: How far back the service looks for the instant the current state began (for ``at``): an hour
#: first, then further, so a minutely schedule costs as little as a daily one.
LOOKBACKS = (timedelta(hours=1), timedelta(days=1), timedelta(days=8), timedelta(days=400), timedelta(days=3660))
#: When nothing changed within the longest look-back (an ``always`` closure), the state is said
#: to hold since this instant: the same at every restart, so a restart finds it applied already.
SINCE_EVER = datetime(2000, 1, 1, tzinfo=timezone.utc)
#: Hook retries wait ``hook_retry_s``, then twice as long each time, at most this long.
MAX_BACKOFF_S = 300.0
#: /healthz fails once the hook has failed this many times running for the state applied now.
UNHEALTHY_AFTER = 3
#: A clock that moves this many seconds more or less than the real time elapsed (NTP stepping
#: it, an operator setting it back, a laptop waking) has jumped: the state at the new time is applied.
CLOCK_JUMP_S = 2.0


class Clock(Protocol):
    """Where the service's "now" comes from, and how it waits for a later one; ``speed`` is how
    many of its seconds pass in one real second (1 for the wall clock)."""

    speed: float

    def now(self) -> datetime: ...

    def wait(self, until: datetime | None, wake: threading.Event, timeout_s: float | None = None) -> None:
        """Return at ``until`` (None: never), when ``wake`` is set, or after ``timeout_s`` real seconds."""
        ...


@dataclass(frozen=True)
class Applied:
    """One application of a state: what was closed from ``at``, and why it was applied now."""

    at: datetime
    active: tuple[str, ...]
    reason: str  # start, schedule, edit, restart, retry, clock
    next_change: datetime | None
    hook: HookResult | None = None
    seq: int = 0  # grows with every application (a retry keeps its number): TVO_SEQ


@dataclass
class ServeOptions:
    schedule: Path
    out: Path
    map_path: Path | None = None
    effective: bool = False
    hook: Path | None = None
    hook_timeout_s: float = 30.0
    until: datetime | None = None
    hook_retry_s: float = 2.0
    #: The Nav2 map rules (None: the schedule's ``nav2:``, else the current ones).
    nav2: Rules | None = None
    #: Closures grown by this many metres in the keepout mask (a robot's body kept out).
    grow_m: float = 0.0
    #: An edited schedule is applied once its bytes have stayed the same this long (real seconds):
    #: an editor that writes in two chunks, the first a valid schedule itself, is not applied half-way.
    edit_settle_s: float = 1.0
    #: applied.jsonl is rotated at this size (the last ``audit.LOG_KEEP`` kept).
    log_max_bytes: int = MAX_LOG_BYTES
    #: Calendar feeds (``ical: https://...``) are read again this often (real seconds).
    feed_interval_s: float = FEED_INTERVAL_S


class Service:
    """The running service. :meth:`run` blocks until ``until`` or :meth:`stop`."""

    def __init__(
        self,
        options: ServeOptions,
        clock: Clock,
        *,
        log: Callable[[str], None] = lambda _: None,
        on_apply: Callable[[Applied], None] = lambda _: None,
    ) -> None:
        self.options = options
        self.clock = clock
        self.log = log
        self.on_apply = on_apply
        self.wake = threading.Event()
        self.stopping = threading.Event()
        self.lock = threading.Lock()
        self.error: str | None = None
        self.last: Applied | None = None
        self._retry: tuple[float, int] | None = None  # (monotonic deadline, attempt) of a failed hook
        self._settling: tuple[str, float] | None = None  # (sha256, monotonic time first seen) of an edit
        self.audit = AuditLog(options.out / "applied.jsonl", options.log_max_bytes)
        self._failures = 0  # hook failures running for the state applied now
        self._clock_read = (clock.now(), time.monotonic())  # the clock and real time, read together
        self.feeds = Feeds(options.out / FEEDS_FOLDER, clock.now, self._zone)
        self._feeds_read: bool | None = None  # set by the feeds' thread: None, or whether a copy changed
        self.loaded = self._load_or_raise()
        self._file_seen = self._file_stamp()  # the schedule and its calendar files as last looked at (see follow)
        self._poller = FeedPoller(
            self.feeds, lambda: feed_urls(self.loaded.schedule), options.feed_interval_s, self._feeds_answered
        )

    # -- the schedule and its map -------------------------------------------------------------

    def _zone(self) -> tzinfo:
        loaded = getattr(self, "loaded", None)
        return loaded.schedule.tz if loaded is not None else timezone.utc

    def _feeds_answered(self, changed: bool) -> None:
        """From the feeds' thread: a round of reads is done (``changed``: a feed has a new copy)."""
        with self.lock:
            self._feeds_read = bool(self._feeds_read) or changed
        self.wake.set()

    def _backoff(self, attempt: int) -> float:
        """Seconds before retry ``attempt + 1``: ``--hook-retry``, doubling, at most MAX_BACKOFF_S."""
        doublings = min(attempt - 1, 64)  # past that the cap holds anyway; 2.0 ** 1024 would overflow
        return min(MAX_BACKOFF_S, self.options.hook_retry_s * 2.0**doublings)

    def _read(self, data: bytes | None = None) -> tuple[Loaded | None, str | None]:
        """The schedule file now (or ``data``, its bytes just read), checked against its map;
        (None, why) if it does not pass. The map is read again only if it changed."""
        options = self.options
        if data is None:
            data, why = schedule_bytes(options.schedule)
            if data is None:
                return None, why
        previous = getattr(self, "loaded", None)
        return load_site(options.schedule, data, options.map_path, options.nav2, previous, self.feeds.read)

    def _load_or_raise(self) -> Loaded:
        loaded, why = self._read()
        if loaded is None:
            raise TvoError(why or "the schedule cannot be applied")
        return loaded

    @property
    def closures(self) -> tuple[Closure, ...]:
        return self.loaded.schedule.closures

    # -- what holds at an instant ---------------------------------------------------------------

    def state_at(self, now: datetime) -> tuple[datetime, tuple[str, ...], datetime | None]:
        """(when the current state began, the active ids, the next change), at ``now``."""
        tz = self.loaded.schedule.tz
        began = min(now, SINCE_EVER)
        for span in LOOKBACKS:
            try:
                segments = timeline(self.closures, now - span, now + timedelta(microseconds=1), tz)
            except HorizonError:  # windows too dense to walk that far back: they changed recently
                break
            if segments and segments[-1].start > now - span:
                began = segments[-1].start
                break
        ids = tuple(c.id for c in active(self.closures, now, tz))
        return began, ids, next_change(self.closures, now, tz)

    # -- applying -------------------------------------------------------------------------------

    def _on(self, ids: tuple[str, ...]) -> list[Closure]:
        return [c for c in self.closures if c.id in ids]

    def _keepout(self, ids: tuple[str, ...]) -> OccupancyGrid:
        """The keepout mask these closures give on the map loaded now (grown as asked)."""
        return keepout_mask(self.loaded.grid, self._on(ids), grow_m=self.options.grow_m)

    def _slows(self) -> bool:
        """Whether the schedule has slow zones: then a speed mask is published beside the keepout mask."""
        return any(c.limit is not None for c in self.closures)

    def _speed(self, ids: tuple[str, ...]) -> OccupancyGrid:
        """The speed mask of the slow zones among these closures (grown as the keepout mask's)."""
        encoding = encoding_for(schedule_unit(self.closures))
        return speed_mask(self.loaded.grid, self._on(ids), encoding, grow_m=self.options.grow_m)

    def _write_maps(self, ids: tuple[str, ...]) -> tuple[Path, Path | None, Path | None]:
        out = self.options.out
        keepout = publish(self._keepout(ids), out, "keepout").yaml
        effective = (
            publish(effective_map(self.loaded.grid, self._on(ids)), out, "effective").yaml
            if self.options.effective
            else None
        )
        speed = publish(self._speed(ids), out, "speed", raw=True).yaml if self._slows() else None
        return keepout, effective, speed

    def _hook_env(self, applied: Applied, maps: tuple[Path, Path | None, Path | None]) -> dict[str, str]:
        tz = self.loaded.schedule.tz
        keepout, effective, speed = maps
        return {
            "TVO_AT": iso(applied.at, tz),
            "TVO_ACTIVE": ",".join(applied.active),
            "TVO_KEEPOUT": str(keepout.resolve()),
            "TVO_SPEED": str(speed.resolve()) if speed else "",
            "TVO_EFFECTIVE": str(effective.resolve()) if effective else "",
            "TVO_NEXT_CHANGE": iso(applied.next_change, tz) if applied.next_change else "",
            "TVO_SCHEDULE": self.loaded.resolved,
            "TVO_SEQ": str(applied.seq),  # hooks run at least once: this lets one tell a repeat
        }

    def apply(
        self, at: datetime, ids: tuple[str, ...], following: datetime | None, reason: str, *, attempt: int = 1
    ) -> Applied:
        """Publish the maps for ``ids``, tell the robots (the hook) and write it down.

        If the maps cannot be written (a full disk, a folder gone), that is logged, recorded as the
        state's ``error`` and retried like a failed hook: the service stays up."""
        last = self.last
        seq = last.seq if reason == "retry" and last is not None else self.audit.next_seq()
        try:
            maps = self._write_maps(ids)
            applied = Applied(at, ids, reason, following, seq=seq)
            with self.lock:
                self.last = applied
                if self.error is not None and self.error.startswith("cannot write the maps"):
                    self.error = None
            self._write_state()  # the maps are on disk before the hook runs: the robots may read them now
        except (OSError, WriteError) as exc:  # the maps or the state beside them (a folder gone)
            backoff = self._backoff(attempt)
            why = f"cannot write the maps into {self.options.out}: {system_reason(exc)}"
            self.log(f"{why}; retrying in {backoff:.3g} s")
            applied = Applied(at, ids, reason, following, seq=seq)
            with self.lock:
                self.last, self.error = applied, why
            self._retry = (time.monotonic() + backoff, attempt + 1)
            self._record_state()
            return applied
        hook = None
        if self.options.hook is not None:
            env = self._hook_env(applied, maps)
            hook = run_hook(self.options.hook, env, self.options.hook_timeout_s, self.stopping)
            if hook.ok:
                self._retry = None
            elif hook.stopped:
                self._retry = None
                self.log("hook ended with the service; not told, so it runs again at the next start")
            else:
                backoff = self._backoff(attempt)
                self._retry = (time.monotonic() + backoff, attempt + 1)
                what = "timed out" if hook.timed_out else f"exited {hook.exit}"
                self.log(
                    f"hook {what} after {hook.seconds:.1f} s; retrying in {backoff:.3g} s: {hook.stderr.strip()[-200:]}"
                )
        applied = Applied(at, ids, reason, following, hook, seq)
        with self.lock:
            self.last = applied
            self._failures = 0 if hook is None or hook.ok else (self._failures + 1 if reason == "retry" else 1)
        self._append_log(applied, attempt)
        self._record_state()
        self.on_apply(applied)
        return applied

    def _append_log(self, applied: Applied, attempt: int) -> None:
        tz = self.loaded.schedule.tz
        self._audit(
            {
                "seq": applied.seq,
                "at": iso(applied.at, tz),
                "active": list(applied.active),
                "reason": applied.reason,
                "next_change": iso(applied.next_change, tz) if applied.next_change else None,
                "applied_at": iso(self.clock.now(), tz),
                "schedule": self.loaded.sha256,
                "attempt": attempt,
                "hook": applied.hook.as_json() if applied.hook else None,
            }
        )

    def _log_merged(self, start: datetime, end: datetime) -> None:
        """The states that held from ``start`` to ``end`` and passed before the service could act
        (it was busy with a slow hook, or asleep): never applied, but written down."""
        tz = self.loaded.schedule.tz
        for stretch in timeline(self.loaded.schedule.closures, start, end, tz):
            self._audit(
                {
                    "at": iso(stretch.start, tz),
                    "until": iso(stretch.end, tz),
                    "active": list(stretch.active),
                    "reason": "merged",
                    "applied_at": None,
                    "schedule": self.loaded.sha256,
                }
            )

    def _audit(self, line: dict[str, Any]) -> None:
        try:
            self.audit.append(line)
        except OSError as exc:  # the folder taken away since the maps went in: say so, stay up
            self.log(f"cannot append to {self.audit.path}: {system_reason(exc)}: {json.dumps(line)}")

    def _said(self, error: str) -> str:
        """``error`` as state.json and HTTP may say it: a refusal quotes the schedule's lines, so
        for a schedule others may not read (mode 0600, or a link to such a file) only that there
        is one; the whole reason is on the service's stderr."""
        try:
            private = not (self.options.schedule.stat().st_mode & stat.S_IROTH)
        except OSError:
            private = False
        return (
            "the schedule on disk is refused (it is not readable by all: the reason is in the service's log)"
            if private
            else error
        )

    def health(self) -> tuple[bool, list[str]]:
        """Whether the robots hold what the schedule says now, and if not why: nothing applied
        yet, stopping, an edit on disk refused, maps that cannot be written, or a hook that has
        failed ``UNHEALTHY_AFTER`` times running (the robots may not have the closures)."""
        with self.lock:
            last, error, failures = self.last, self.error, self._failures
        why = []
        if not self.ready:
            why.append("nothing applied yet")
        if self.stopping.is_set():
            why.append("stopping")
        if error:
            why.append(self._said(error))
        for feed in self.feeds.states(feed_urls(self.loaded.schedule)):
            if feed["failures"] >= FEED_UNHEALTHY_AFTER:
                why.append(f"calendar feed {feed['url']} has failed {feed['failures']} reads running: {feed['error']}")
        if failures >= UNHEALTHY_AFTER and last is not None and last.hook is not None:
            what = "timed out" if last.hook.timed_out else f"exited {last.hook.exit}"
            why.append(f"the hook has failed {failures} times running for the state applied now (last: {what})")
        return not why, why

    def state(self) -> dict[str, Any]:
        """What ``state.json`` and ``GET /state`` say."""
        with self.lock:
            last, error, loaded = self.last, self.error, self.loaded
        tz = loaded.schedule.tz
        out = {
            "now": iso(self.clock.now(), tz),
            "at": iso(last.at, tz) if last else None,
            "active": list(last.active) if last else [],
            "next_change": iso(last.next_change, tz) if last and last.next_change else None,
            "schedule": {
                "path": loaded.resolved,
                "sha256": loaded.sha256,
                # the calendars its windows read, as applied (a feed: its last good copy)
                "calendars": [{"source": where, "sha256": sha} for where, sha in loaded.calendars],
            },
            "error": self._said(error) if error else None,
            "hook": last.hook.as_json() if last and last.hook else None,
            "edit_settling": self._settling is not None,  # an edit seen, waiting for the file to stay the same
            "feeds": self.feeds.states(feed_urls(loaded.schedule)),
            "pid": os.getpid(),
        }
        if any(c.limit is not None for c in loaded.schedule.closures):  # the speed mask, and how Nav2 reads it
            slowed = [c.id for c in loaded.schedule.closures if c.limit is not None and last and c.id in last.active]
            info = encoding_for(schedule_unit(loaded.schedule.closures)).as_params()
            out["speed_filter"] = {"mask": "speed.yaml", "slowing": slowed, **info}
        return out

    @property
    def ready(self) -> bool:
        """A state has been applied (or found already applied) since the service started."""
        with self.lock:
            return self.last is not None

    def _write_state(self) -> None:
        data = json.dumps(self.state(), indent=2).encode("utf-8") + b"\n"
        atomic_write(self.options.out / "state.json", data, check=False, backup=False)

    def _record_state(self) -> None:
        """Write ``state.json`` if the folder lets us; a folder taken away is said in the log (the
        next change or retry writes it again), and never stops the service."""
        try:
            self._write_state()
        except (OSError, WriteError) as exc:
            self.log(f"cannot write {self.options.out / 'state.json'}: {system_reason(exc)}")

    # -- restart ----------------------------------------------------------------------------------

    def _already_applied(self, at: datetime, ids: tuple[str, ...]) -> bool:
        """Does the state on disk already say that ``ids`` hold from ``at``, told to the robots?"""
        out = self.options.out
        try:
            state = json.loads((out / "state.json").read_text(encoding="utf-8"))
            last = self.audit.last()
            image = (out / "keepout.yaml").read_text(encoding="utf-8").split("image:", 1)[1].split()[0]
        except (OSError, ValueError, IndexError):
            return False
        if not isinstance(state, dict) or not isinstance(last, dict) or not isinstance(state.get("schedule"), dict):
            return False  # not what this service writes (a [], a null, a hand edit): apply afresh
        tz = self.loaded.schedule.tz
        same = (
            state.get("at") == iso(at, tz)
            and state.get("active") == list(ids)
            and (state.get("schedule") or {}).get("sha256") == self.loaded.sha256
        )
        logged = last is not None and last.get("at") == iso(at, tz) and last.get("active") == list(ids)
        hook = last.get("hook")
        told = self.options.hook is None or (isinstance(hook, dict) and hook.get("exit") == 0)
        files = (out / image).is_file() and (not self.options.effective or (out / "effective.yaml").is_file())
        return (
            same
            and logged
            and told
            and files
            and image == published_name(self._keepout(ids), "keepout")
            and self._speed_published(ids)
        )

    def _speed_published(self, ids: tuple[str, ...]) -> bool:
        """The speed mask on disk is these slow zones' (or the schedule has none)."""
        if not self._slows():
            return True
        out = self.options.out
        try:
            image = (out / "speed.yaml").read_text(encoding="utf-8").split("image:", 1)[1].split()[0]
        except (OSError, ValueError, IndexError):
            return False
        return (out / image).is_file() and image == published_name(self._speed(ids), "speed", raw=True)

    # -- the loop ---------------------------------------------------------------------------------

    def start(self) -> None:
        """Apply what holds now: ``start`` in a fresh folder, ``restart`` where a state was left."""
        self.options.out.mkdir(parents=True, exist_ok=True)
        now = self.clock.now()
        began, ids, following = self.state_at(now)
        if (self.options.out / "state.json").exists():
            if self._already_applied(began, ids):
                with self.lock:
                    self.last = Applied(began, ids, "restart", following)
                self._record_state()
                since = iso(began, self.loaded.schedule.tz)
                self.log(f"resumed: {', '.join(ids) or 'nothing'} closed since {since} was applied already")
                return
            self.apply(began, ids, following, "restart")
        else:
            self.apply(began, ids, following, "start")

    def _settled(self, data: bytes | None) -> bool:
        """Whether these bytes (and the calendar files) have stayed the same for ``edit_settle_s``;
        if not, the time to look again is kept (``settle_deadline``) and the change waits."""
        sha = self._fingerprint(data)
        now = time.monotonic()
        if self._settling is None or self._settling[0] != sha:
            self._settling = (sha, now)
        if now - self._settling[1] >= self.options.edit_settle_s:
            self._settling = None
            return True
        return False

    @property
    def settle_deadline(self) -> float | None:
        """When (monotonic) a changing schedule file is looked at again, or None."""
        return self._settling[1] + self.options.edit_settle_s if self._settling else None

    def _file_stamp(self) -> tuple[tuple[int, ...] | None, ...]:
        """The schedule's and its calendar files' size, time and inode: a change is an edit."""
        return tuple(stamp_of(p) for p in [self.options.schedule, *calendar_files(self.loaded.schedule)])

    def _calendar_shas(self) -> list[tuple[str, str]]:
        """Each calendar file the schedule reads, with the sha256 of its bytes on disk now."""
        found = []
        for path in calendar_files(self.loaded.schedule):
            try:
                found.append((str(path), file_sha256(path.read_bytes())))
            except OSError:
                found.append((str(path), "unreadable"))
        return found

    def _fingerprint(self, data: bytes | None) -> str:
        """What an edit is: the schedule's bytes and those of the calendar files it reads."""
        parts = [file_sha256(data) if data is not None else "unreadable"]
        return "|".join(parts + [sha for _, sha in self._calendar_shas()])

    def _unchanged(self, data: bytes) -> bool:
        """Whether the schedule's bytes and its calendar files are those applied now."""
        if file_sha256(data) != self.loaded.sha256 or self.error is not None:
            return False
        applied = dict(self.loaded.calendars)
        return all(applied.get(path) == sha for path, sha in self._calendar_shas())

    def check_edit(self, reason: str = "edit") -> None:
        """Apply the schedule file (and the calendars it reads) if it changed, has stayed the same
        for the settle time, and passes; else keep the last good one. ``reason`` "feed": a feed
        has a new copy, applied at once (it was checked before it was kept)."""
        self._file_seen = self._file_stamp()
        data, unreadable = schedule_bytes(self.options.schedule)
        if reason != "feed" and data is not None and self._unchanged(data):
            self._settling = None  # changed and changed back: nothing to apply
            return
        if reason != "feed" and not self._settled(data):
            self._record_state()
            return
        loaded, why = self._read(data) if data is not None else (None, unreadable)
        if loaded is None:
            if why != self.error:
                self.log(f"edit refused, the last good schedule stays in force: {why}")
                with self.lock:
                    self.error = why
                self._record_state()
            return
        if (loaded.sha256, loaded.calendars) == (self.loaded.sha256, self.loaded.calendars) and self.error is None:
            return
        same_file = loaded.sha256 == self.loaded.sha256
        with self.lock:
            self.loaded, self.error = loaded, None
        self._file_seen = self._file_stamp()  # the calendar files it reads now
        now = self.clock.now()
        began, ids, following = self.state_at(now)
        self.apply(began, ids, following, "calendar" if same_file else "edit")

    def run(self) -> None:
        """Apply what holds now, then follow the schedule (and its feeds) until stopped."""
        self.start()
        self._poller.start()
        try:
            self.follow()
        finally:
            self._poller.stop()

    def follow(self) -> None:
        """Sleep until the next change, a file edit or a hook retry; apply; repeat."""
        while not self.stopping.is_set():
            now = self.clock.now()
            until = self.options.until
            if until is not None and now >= until:
                return
            following = self.last.next_change if self.last else None
            targets = [t for t in (following, until) if t is not None]
            deadlines = [d for d in (self._retry[0] if self._retry else None, self.settle_deadline) if d is not None]
            timeout = max(0.0, min(deadlines) - time.monotonic()) if deadlines else None
            self.clock.wait(min(targets) if targets else None, self.wake, timeout)
            if self.stopping.is_set():
                return
            self._notice_jump()
            settle = self.settle_deadline
            # The file is also looked at on every wake-up (at most 2 s apart): an edit made before
            # the watcher's inotify watch was in place, or one it missed, is not lost.
            touched = self._file_stamp() != self._file_seen
            with self.lock:
                feeds_read, self._feeds_read = self._feeds_read, None
            if feeds_read is not None:
                self.check_edit("feed") if feeds_read else self._record_state()  # a feed's state to say
            if self.wake.is_set() or touched or (settle is not None and time.monotonic() >= settle):
                self.wake.clear()
                self.check_edit()
            now = self.clock.now()
            following = self.last.next_change if self.last else None
            if following is not None and now >= following:
                began, ids, after = self.state_at(now)  # the latest state, even if we woke late
                if began > following:
                    self._log_merged(following, began)
                self.apply(began, ids, after, "schedule")
            elif self._retry is not None and time.monotonic() >= self._retry[0] and self.last is not None:
                last = self.last
                self.apply(last.at, last.active, last.next_change, "retry", attempt=self._retry[1])

    def _notice_jump(self) -> None:
        """Apply the state that holds now if the clock jumped since it was last read (either way:
        set back from 11:35 to 09:00, the lunch closure is lifted again at once)."""
        now, real = self.clock.now(), time.monotonic()
        (before, then), self._clock_read = self._clock_read, (now, real)
        drift = (now - before).total_seconds() - (real - then) * self.clock.speed
        if abs(drift) <= CLOCK_JUMP_S * self.clock.speed or self.last is None:
            return
        self.log(f"the clock jumped {drift:+.0f} s; applying the state at {iso(now, self.loaded.schedule.tz)}")
        began, ids, following = self.state_at(now)
        last = self.last
        if (began, ids) != (last.at, last.active) or following != last.next_change:
            self.apply(began, ids, following, "clock")

    def stop(self) -> None:
        self.stopping.set()
        self._poller.stop()
        self.wake.set()

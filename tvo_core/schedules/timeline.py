"""Time on a schedule: which closures apply at an instant, and when that changes.

Every function takes the time as an argument; none reads the clock.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, timedelta, tzinfo
from typing import Iterable, Sequence

from ..errors import HorizonError
from .closure import Closure
from .timeparse import UTC
from .windows import merge_intervals

WindowCache = dict[tuple[object, datetime, datetime], list[tuple[datetime, datetime]]]


def merged_occurrences(
    closure: Closure, t0: datetime, t1: datetime, tz: tzinfo, cache: WindowCache
) -> list[tuple[datetime, datetime]]:
    """``closure.occurrences(t0, t1, tz)``, with each distinct window worked out once per
    ``cache``: sites reuse a few windows ("11:30-13:30 daily") across many closures."""
    t0, t1 = t0.astimezone(UTC), t1.astimezone(UTC)
    if not closure.enabled or t1 <= t0:
        return []
    raw = []
    for window in closure.windows:
        key = (window, t0, t1)
        if key not in cache:
            cache[key] = window.occurrences(t0, t1, tz)
        raw += cache[key]
    clipped = [(max(a, t0), min(b, t1)) for a, b in raw]
    return [iv for iv in merge_intervals(clipped) if iv[0] < iv[1]]


def active(closures: Iterable[Closure], at: datetime, tz: tzinfo) -> tuple[Closure, ...]:
    """The closures that apply at ``at``, in file order."""
    return tuple(c for c in closures if c.active_at(at, tz))


@dataclass(frozen=True)
class Segment:
    """A stretch of time ``[start, end)`` during which the same closures apply."""

    start: datetime
    end: datetime
    active: tuple[str, ...]


def timeline(closures: Sequence[Closure], t0: datetime, t1: datetime, tz: tzinfo) -> list[Segment]:
    """Contiguous segments covering ``[t0, t1)``, each with the ids active throughout it."""
    t0, t1 = t0.astimezone(UTC), t1.astimezone(UTC)
    if t1 <= t0:
        return []
    events: dict[datetime, list[tuple[int, int]]] = {}
    cache: WindowCache = {}
    for index, closure in enumerate(closures):
        for start, end in merged_occurrences(closure, t0, t1, tz, cache):
            events.setdefault(start, []).append((index, +1))
            events.setdefault(end, []).append((index, -1))
    counts = [0] * len(closures)
    ids = [c.id for c in closures]
    # The closures active now as the bits of one int: a boundary costs the changes at it, and
    # each distinct set's ids (in the schedule's order) are worked out once and shared.
    on = 0
    named: dict[int, tuple[str, ...]] = {}
    starts: list[datetime] = []
    sets: list[tuple[str, ...]] = []
    last = -1
    for left in sorted(set(events) | {t0}):
        if left >= t1:
            break
        for index, delta in events.get(left, ()):
            counts[index] += delta
            if counts[index] > 0:
                on |= 1 << index
            else:
                on &= ~(1 << index)
        if on != last:
            if on not in named:
                named[on] = _ids_of(on, ids)
            starts.append(left)
            sets.append(named[on])
            last = on
    ends = starts[1:] + [t1]
    return [Segment(a, b, active) for a, b, active in zip(starts, ends, sets)]


def _ids_of(bits: int, ids: list[str]) -> tuple[str, ...]:
    """The ids whose bits are set, lowest bit first."""
    out = []
    while bits:
        low = bits & -bits
        out.append(ids[low.bit_length() - 1])
        bits ^= low
    return tuple(out)


#: How far ahead ``next_change`` looks before saying nothing will change (a leap-day cron
#: changes once in four years, so look a little further).
HORIZON = timedelta(days=366 * 8 + 2)


def next_change(
    closures: Sequence[Closure], after: datetime, tz: tzinfo, horizon: timedelta = HORIZON
) -> datetime | None:
    """The first instant after ``after`` at which the set of active closures changes."""
    after = after.astimezone(UTC)
    span = timedelta(days=1)
    while True:
        span = min(span, horizon)
        try:
            segments = timeline(closures, after, after + span, tz)
        except HorizonError:
            return None  # windows that follow each other without a gap for longer than tvo looks
        if len(segments) > 1:
            return segments[0].end
        if span >= horizon:
            return None
        span *= 8


class Ledger:
    """Every closure's merged intervals over ``[t0, t1)``, worked out once: what is active at any
    instant in the span, and when each closure is closed, without asking croniter again. A
    console with thousands of closures reads its clock, its timeline and its list from one."""

    def __init__(self, closures: Sequence[Closure], t0: datetime, t1: datetime, tz: tzinfo) -> None:
        self.t0, self.t1 = t0.astimezone(UTC), t1.astimezone(UTC)
        self.order = tuple(c.id for c in closures)
        cache: WindowCache = {}
        self.intervals = {c.id: merged_occurrences(c, self.t0, self.t1, tz, cache) for c in closures}

    def covers(self, at: datetime) -> bool:
        return self.t0 <= at.astimezone(UTC) < self.t1

    def active_at(self, at: datetime) -> tuple[str, ...]:
        """The ids active at ``at`` (which must lie in the span), in file order."""
        at = at.astimezone(UTC)
        return tuple(cid for cid in self.order if any(s <= at < e for s, e in self.intervals[cid]))

    def next_interval(self, closure_id: str, at: datetime) -> tuple[datetime, datetime] | None:
        """The closure's first interval ending after ``at``, when the ledger knows it whole: it
        lies in the span and ends before the span does. None means ask the closure itself."""
        if not self.covers(at):
            return None
        at = at.astimezone(UTC)
        found = next(((s, e) for s, e in self.intervals.get(closure_id, ()) if e > at), None)
        return found if found is not None and found[1] < self.t1 else None

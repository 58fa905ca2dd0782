"""Time on a schedule: which closures apply at an instant, and when that changes.

Every function takes the time as an argument; none reads the clock.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, timedelta, tzinfo
from typing import Iterable, Sequence

from .closure import Closure
from .timeparse import UTC
from .windows import HorizonError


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
    for index, closure in enumerate(closures):
        for start, end in closure.occurrences(t0, t1, tz):
            events.setdefault(start, []).append((index, +1))
            events.setdefault(end, []).append((index, -1))
    counts = [0] * len(closures)
    boundaries = sorted(set(events) | {t0, t1})
    segments: list[Segment] = []
    for left, right in zip(boundaries[:-1], boundaries[1:]):
        for index, delta in events.get(left, ()):
            counts[index] += delta
        ids = tuple(c.id for i, c in enumerate(closures) if counts[i] > 0)
        if segments and segments[-1].active == ids:
            segments[-1] = Segment(segments[-1].start, right, ids)
        else:
            segments.append(Segment(left, right, ids))
    return segments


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

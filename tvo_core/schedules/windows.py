"""When a closure applies: its windows (cron, daily between, one-off, always) and their occurrences.

An occurrence is a half-open interval ``[start, end)`` of aware datetimes: active at its start,
inactive at its end. Cron starts are exactly the instants croniter yields when iterating forward
from an aware datetime in the schedule's zone: a start in the skipped hour of a spring-forward
day moves to the first valid minute after it, and a start in the repeated hour of a fall-back
day happens twice. A ``duration`` is elapsed time; the end of ``between`` is a wall-clock time.
This module wraps croniter and turns its errors into ours; it never reads the clock.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from datetime import date, datetime, time, timedelta, tzinfo
from typing import Iterator, Union

from croniter import CroniterError, croniter

from ..errors import HorizonError, WindowError, brief
from .calendar_in import IcalWindow as IcalWindow  # a window kind, read here with the rest
from .exceptions import Exceptions
from .intervals import Interval as Interval
from .intervals import skip_words, without_skipped
from .timeparse import UTC, format_duration, localize

#: The day sets with a name, as the cron day-of-week field they stand for; the one table every
#: reader, writer and the console use.
DAY_PRESETS = {"daily": "*", "weekdays": "mon-fri", "weekends": "sat,sun"}
DAY_ALIASES = {**DAY_PRESETS, "every day": "*"}
#: The name of a preset's cron field (``mon-fri`` is said and written ``weekdays``).
DAY_NAMES = {cron: name for name, cron in DAY_PRESETS.items()}


def days_to_cron(days: object) -> str:
    """The cron day-of-week field for ``days`` (``weekdays``, ``mon-fri``, ``sat,sun``, ``1-5``)."""
    if isinstance(days, list):
        if len(days) > 7 or not all(isinstance(d, (str, int)) and not isinstance(d, bool) for d in days):
            raise WindowError(f"days {brief(days)} must be a list of at most seven day names or numbers")
        days = ",".join(str(d) for d in days)
    if isinstance(days, int) and not isinstance(days, bool):
        days = str(days)
    if days is not None and not isinstance(days, str):
        raise WindowError(f"days {brief(days)} must be daily, weekdays, weekends, mon-fri, sat,sun or a cron day list")
    return _days_field(days)


@functools.lru_cache(maxsize=256)
def _days_field(days: str | None) -> str:
    if days is None:
        return "*"
    if not days.strip():
        raise WindowError(f"days {brief(days)} must be daily, weekdays, weekends, mon-fri, sat,sun or a cron day list")
    text = days.strip().lower().replace(" ", "")
    field_ = DAY_ALIASES.get(text, text)
    try:
        croniter(f"0 0 * * {field_}")
    except (CroniterError, ValueError, KeyError):
        raise WindowError(
            f"days {brief(days)} is not daily, weekdays, weekends, a range like mon-fri, a list like "
            "sat,sun, or a cron day-of-week field like 1-5"
        ) from None
    return field_


#: What tvo accepts of croniter's syntax; the rest is refused with the line.
CRON_ACCEPTS = (
    "five fields (minute hour day-of-month month day-of-week) with ranges, lists, steps, month and "
    "day names, L, W, # and ?, or @yearly, @annually, @monthly, @weekly, @daily, @midnight, @hourly"
)
_ALIASES = {"@yearly", "@annually", "@monthly", "@weekly", "@daily", "@midnight", "@hourly"}
#: A window that overlaps itself more than this many times (a minutely cron lasting a day) is
#: refused: every query would walk all of its starts, and it means "always" anyway.
MAX_OVERLAP = 1000
#: No query walks more window starts than this; past it the question is too big to answer.
MAX_STARTS = 50_000


_CRON_FIELDS = (
    ("minute", "0-59"),
    ("hour", "0-23"),
    ("day-of-month", "1-31"),
    ("month", "1-12 or jan-dec"),
    ("day-of-week", "0-7 or sun-sat"),
)


def _cron_fault(fields: list[str], exc: Exception) -> str:
    """Which field croniter refused, and what that field takes; croniter's own words if none
    alone is at fault (or the expression is an @alias)."""
    if len(fields) == 5:
        for index, (name, takes) in enumerate(_CRON_FIELDS):
            alone = " ".join(f if i == index else "*" for i, f in enumerate(fields))
            try:
                croniter(alone, datetime(2026, 1, 1, tzinfo=UTC))
            except (CroniterError, ValueError, KeyError, TypeError, OverflowError):
                return f"its {name} field {brief(fields[index])} is out of range or malformed ({name} takes {takes})"
    return str(exc).rstrip(".") or type(exc).__name__


def check_cron(expr: object, duration: timedelta | None = None) -> str:
    if not isinstance(expr, str) or not expr.strip():
        raise WindowError(f'cron {brief(expr)} must be an expression like "30 11 * * 1-5" or @daily')
    expr = " ".join(expr.split())
    fields = expr.split(" ")
    if expr.startswith("@"):
        if expr.lower() not in _ALIASES:
            raise WindowError(f"cron {brief(expr)} is not one of {', '.join(sorted(_ALIASES))}")
    elif len(fields) != 5:
        extra = {6: " (a seconds field)", 7: " (seconds and year fields)"}.get(len(fields), "")
        raise WindowError(f"cron {brief(expr)} has {len(fields)} fields{extra}; tvo accepts {CRON_ACCEPTS}")
    elif any(token in ("R", "H") or token.startswith(("R(", "H(")) for f in fields for token in f.split(",")):
        raise WindowError(
            f"cron {brief(expr)} uses a random or hashed field (R, H), which would give another "
            f"window on every query; tvo accepts {CRON_ACCEPTS}"
        )
    try:
        iterator = croniter(expr, datetime(2026, 1, 1, tzinfo=UTC))
        starts = [iterator.get_next(datetime) for _ in range(64)]
    except (CroniterError, ValueError, KeyError, TypeError, OverflowError) as exc:
        raise WindowError(f"cron {brief(expr)} is not valid: {_cron_fault(fields, exc)}") from None
    if duration is not None:
        period = min(b - a for a, b in zip(starts, starts[1:]))
        overlap = duration / period
        if overlap > MAX_OVERLAP:
            raise WindowError(
                f"cron {brief(expr)} for {format_duration(duration)} overlaps itself {int(overlap):,} times "
                f"(a start every {format_duration(period)}); for a closure that never lifts use 'always: true'"
            )
    return expr


def _croniter_starts(expr: str, after: datetime, before: datetime, tz: tzinfo) -> Iterator[datetime]:
    """Cron starts s with after < s < before, as croniter yields them in ``tz``, in UTC (no limit)."""
    iterator = croniter(expr, after.astimezone(tz))
    before = before.astimezone(UTC)
    while True:
        start = iterator.get_next(datetime).astimezone(UTC)
        if start >= before:
            return
        yield start


@functools.lru_cache(maxsize=1024)
def _period(expr: str) -> timedelta | None:
    """How often the starts of ``expr`` repeat in wall-clock time, when its days are only the
    days of the week: a day (any day) or a week. None when it names days of the month, months,
    or the n-th / last weekday, whose starts follow the calendar."""
    fields, nth_weekday = croniter.expand(expr)
    if len(fields) != 5 or nth_weekday or fields[2] != ["*"] or fields[3] != ["*"]:
        return None
    return timedelta(days=1) if fields[4] == ["*"] else timedelta(days=7)


def _steady_until(after: datetime, before: datetime, tz: tzinfo) -> datetime:
    """The last whole day from ``after`` (before ``before``) over which ``tz`` keeps one UTC
    offset, sampled daily: zones change their offset for months at a time, never back within a day."""
    day = timedelta(days=1)
    offset = after.astimezone(tz).utcoffset()
    end = after
    while end + day < before and (end + day).astimezone(tz).utcoffset() == offset:
        end += day
    return end


def _periodic_starts(expr: str, period: timedelta, after: datetime, before: datetime, tz: tzinfo) -> Iterator[datetime]:
    """As :func:`_croniter_starts` for an expression that repeats every ``period``: while the
    zone keeps one offset it repeats exactly in UTC too, so croniter is asked for one period and
    the rest are copies; across an offset change croniter walks the day it falls in."""
    tick = timedelta(microseconds=1)  # (cursor, end]: a start on a seam belongs to one stretch
    cursor = after
    while cursor < before:
        steady = _steady_until(cursor, before, tz)
        if steady - cursor >= 2 * period:
            first = list(_croniter_starts(expr, cursor, cursor + period + tick, tz))
            yield from _copies(first, period, min(steady, before - tick))
            cursor = steady
        else:
            until = min(steady + timedelta(days=1), before)
            yield from _croniter_starts(expr, cursor, min(until + tick, before), tz)
            cursor = until


def _copies(first: list[datetime], period: timedelta, last: datetime) -> Iterator[datetime]:
    """``first`` (the starts of one period, in order) and its copies a period apart, up to
    ``last``: in order as made, since each period's lie after the one before, so a caller
    that stops at a limit has made no more than it took."""
    k = 0
    while True:
        for start in first:
            copy = start + k * period
            if copy > last:
                return
            yield copy
        if not first:
            return
        k += 1


def _cron_starts(expr: str, after: datetime, before: datetime, tz: tzinfo) -> Iterator[datetime]:
    """Cron starts s with after < s < before, as croniter yields them in ``tz``, in UTC.

    Everything here is compared in UTC: Python compares two datetimes of the same zone by their
    wall-clock reading and ignores ``fold``, which is wrong in the repeated hour of a fall-back day.
    A weekly or daily expression is copied by its period (a year of "every 3 hours on weekdays"
    costs 40 croniter steps, not 2,000); one that follows the calendar is walked.
    """
    after, before = after.astimezone(UTC), before.astimezone(UTC)
    period = _period(expr)
    starts = _periodic_starts(expr, period, after, before, tz) if period else _croniter_starts(expr, after, before, tz)
    for count, start in enumerate(starts, 1):
        if count > MAX_STARTS:
            raise HorizonError(
                f"cron {brief(expr)} starts more than {MAX_STARTS:,} times between {after:%Y-%m-%d %H:%M} and "
                f"{before:%Y-%m-%d %H:%M}; ask about a shorter span"
            )
        yield start


@dataclass(frozen=True)
class CronWindow:
    """Recurring: starts at each cron instant and lasts ``duration`` (elapsed time)."""

    cron: str
    duration: timedelta
    skip: Exceptions | None = None  # the days it does not start on (``except:``)

    def occurrences(self, t0: datetime, t1: datetime, tz: tzinfo) -> list[Interval]:
        found = [(s, s + self.duration) for s in _cron_starts(self.cron, t0 - self.duration, t1, tz)]
        return without_skipped(found, self.skip, tz)

    def describe(self, tz: tzinfo) -> str:
        return f"cron {self.cron} for {format_duration(self.duration)}" + skip_words(self.skip)


@dataclass(frozen=True)
class BetweenWindow:
    """Daily (or on some days): from one wall-clock time to another, across midnight if need be."""

    start: time
    end: time
    days: str = "*"
    skip: Exceptions | None = None  # the days it does not start on (``except:``)

    @property
    def crosses_midnight(self) -> bool:
        return self.end <= self.start

    def _cron(self) -> str:
        return f"{self.start.minute} {self.start.hour} * * {self.days}"

    def _end_for(self, start: datetime, tz: tzinfo) -> datetime | None:
        local = start.astimezone(tz)
        day: date = local.date() + (timedelta(days=1) if self.crosses_midnight else timedelta(0))
        naive = datetime.combine(day, self.end)
        # In a repeated hour the end is the reading that comes after the start.
        for candidate in (localize(naive, tz), naive.replace(tzinfo=tz, fold=1)):
            end = candidate.astimezone(UTC)
            if end > start:
                return end
        return None

    def occurrences(self, t0: datetime, t1: datetime, tz: tzinfo) -> list[Interval]:
        out = []
        t0 = t0.astimezone(UTC)
        # An occurrence lasts under 25 hours, so a start more than that before t0 cannot reach it.
        for s in _cron_starts(self._cron(), t0 - timedelta(hours=26), t1, tz):
            end = self._end_for(s, tz)
            if end is not None and end > t0:
                out.append((s, end))
        return without_skipped(out, self.skip, tz)

    def describe(self, tz: tzinfo) -> str:
        days = DAY_NAMES.get(self.days, self.days)
        return f"{self.start:%H:%M}-{self.end:%H:%M} {days}" + skip_words(self.skip)


@dataclass(frozen=True)
class OneOffWindow:
    """Once, from ``start`` to ``end``: the paper's transient obstacle."""

    start: datetime
    end: datetime

    def occurrences(self, t0: datetime, t1: datetime, tz: tzinfo) -> list[Interval]:
        start, end = self.start.astimezone(UTC), self.end.astimezone(UTC)
        if start < t1 and end > t0:
            return [(start, end)]
        return []

    def describe(self, tz: tzinfo) -> str:
        """In the schedule's zone, as the file's naive times and the closure list's times are."""
        return f"once {self.start.astimezone(tz):%Y-%m-%d %H:%M} for {format_duration(self.end - self.start)}"


@dataclass(frozen=True)
class AlwaysWindow:
    """Active until the closure is removed or disabled."""

    def occurrences(self, t0: datetime, t1: datetime, tz: tzinfo) -> list[Interval]:
        return [(t0.astimezone(UTC), t1.astimezone(UTC))] if t0 < t1 else []

    def describe(self, tz: tzinfo) -> str:
        return "always"


Window = Union[CronWindow, BetweenWindow, OneOffWindow, AlwaysWindow, IcalWindow]


def applies_at(windows: tuple[Window, ...], at: datetime, tz: tzinfo) -> bool:
    """Whether one of ``windows`` holds at the instant ``at``."""
    at = at.astimezone(UTC)
    tiny = at + timedelta(microseconds=1)
    return any(s <= at < e for w in windows for s, e in w.occurrences(at, tiny, tz))


def merge_intervals(intervals: list[Interval]) -> list[Interval]:
    """Union of intervals, sorted, in UTC; touching intervals join."""
    out: list[Interval] = []
    for start, end in sorted((s.astimezone(UTC), e.astimezone(UTC)) for s, e in intervals):
        if out and start <= out[-1][1]:
            if end > out[-1][1]:
                out[-1] = (out[-1][0], end)
        else:
            out.append((start, end))
    return out


def next_occurrences(window: Window, after: datetime, tz: tzinfo, count: int = 3) -> list[Interval]:
    """The first ``count`` occurrences of ``window`` that end after ``after``.

    Looks a day ahead, then further, so a per-minute cron is as quick as a leap-day one."""
    span = timedelta(days=1)
    found: list[Interval] = []
    while span <= timedelta(days=366 * 9):
        found = window.occurrences(after, after + span, tz)
        if len(found) >= count or isinstance(window, (OneOffWindow, AlwaysWindow)):
            break
        span *= 8
    return found[:count]

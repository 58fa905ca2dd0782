"""Durations, clock times and instants as operators write them, and their errors.

A naive time is a wall-clock time in the schedule's zone; an ISO time with an offset is taken
as given. Wall-clock times that do not exist (the skipped hour of a spring-forward day) move to
the first valid minute after them, as croniter does for cron starts.
"""

from __future__ import annotations

import re
from datetime import date, datetime, time, timedelta, timezone, tzinfo
from zoneinfo import ZoneInfo, ZoneInfoNotFoundError

from ..errors import TimeFormatError, brief

UTC = timezone.utc


MAX_DURATION_S = 366 * 86400
#: Instants outside these years are refused: schedules look years ahead, and datetime ends at 9999.
EARLIEST, LATEST = datetime(1970, 1, 2), datetime(9000, 12, 31)
_DURATION = re.compile(r"^\s*(?:(\d+)\s*d)?\s*(?:(\d+)\s*h)?\s*(?:(\d+)\s*m)?\s*(?:(\d+)\s*s)?\s*$")


def parse_duration(text: object) -> timedelta:
    """``2h``, ``90m``, ``1h30m``, ``45s``, ``1d``: a positive elapsed time."""
    if isinstance(text, bool) or not isinstance(text, str):
        raise TimeFormatError(f"duration {brief(text)} must be text like 2h, 90m, 1h30m, 45s or 1d")
    match = _DURATION.match(text)
    if not match or not any(match.groups()):
        raise TimeFormatError(f"duration {brief(text)} is not like 2h, 90m, 1h30m, 45s or 1d")
    days, hours, minutes, seconds = (int(g) if g else 0 for g in match.groups())
    total = ((days * 24 + hours) * 60 + minutes) * 60 + seconds
    if total > MAX_DURATION_S:
        raise TimeFormatError(f"duration {brief(text)} is longer than a year; use 'always: true' or a cron window")
    value = timedelta(seconds=total)
    if value <= timedelta(0):
        raise TimeFormatError(f"duration {brief(text)} must be longer than zero")
    return value


def format_duration(value: timedelta) -> str:
    """The shortest of our duration spellings for ``value`` (``1h30m``)."""
    seconds = int(value.total_seconds())
    parts = []
    for unit, size in (("d", 86400), ("h", 3600), ("m", 60), ("s", 1)):
        if seconds >= size:
            parts.append(f"{seconds // size}{unit}")
            seconds %= size
    return "".join(parts) or "0s"


_CLOCK = re.compile(r"^\s*(\d{1,2}):(\d{2})\s*$")


def parse_clock(text: str) -> time:
    """``HH:MM`` on a 24-hour clock; ``24:00`` is accepted as midnight at the end of the day."""
    match = _CLOCK.match(text)
    if not match:
        raise TimeFormatError(f"time {brief(text)} is not HH:MM")
    hour, minute = int(match.group(1)), int(match.group(2))
    if hour == 24 and minute == 0:
        return time(0, 0)
    if not (0 <= hour < 24 and 0 <= minute < 60):
        raise TimeFormatError(f"time {brief(text)} is not a time of day")
    return time(hour, minute)


def parse_between(text: object) -> tuple[time, time]:
    """``"11:30-13:30"``; an end not after the start means the window crosses midnight."""
    if not isinstance(text, str) or text.count("-") != 1:
        raise TimeFormatError(f'between {brief(text)} must be two times like "11:30-13:30"')
    first, second = text.split("-")
    start, end = parse_clock(first), parse_clock(second)
    if start == end:
        raise TimeFormatError(f"between {brief(text)} starts and ends at the same time")
    return start, end


def zone(name: object) -> ZoneInfo:
    """An IANA time zone by name (``Asia/Tokyo``)."""
    if not isinstance(name, str) or not name.strip():
        raise TimeFormatError(f"timezone {brief(name)} must be an IANA name like Asia/Tokyo")
    try:
        return ZoneInfo(name.strip())
    except (ZoneInfoNotFoundError, ValueError, OSError):
        raise TimeFormatError(f"unknown timezone {brief(name)} (expected an IANA name like Europe/Berlin)") from None


def localize(naive: datetime, tz: tzinfo) -> datetime:
    """Attach ``tz`` to a wall-clock time; a time in a skipped hour moves to the first valid minute.

    An ambiguous time (the repeated hour of a fall-back day) is its first occurrence.
    """
    aware = naive.replace(tzinfo=tz, fold=0)
    round_trip = aware.astimezone(UTC).astimezone(tz)
    if round_trip.replace(tzinfo=None) != naive:  # does not exist: a spring-forward gap
        # The gap ends where the new offset begins; that is the first valid wall time after it.
        # The two readings of the missing time bracket the transition; walk forward from the
        # earlier one a minute at a time to the first wall time at or after ``naive``.
        probe = min(_utc(naive.replace(tzinfo=tz, fold=1)), _utc(naive.replace(tzinfo=tz, fold=0)))
        probe = probe.astimezone(tz)
        while probe.replace(tzinfo=None) < naive:
            probe = (probe.astimezone(UTC) + timedelta(minutes=1)).astimezone(tz)
        return probe
    return aware


def _utc(dt: datetime) -> datetime:
    return dt.astimezone(UTC)


def _from_iso(text: str) -> datetime | None:
    """ISO 8601 text (``Z`` for UTC too) as a datetime, or None when it is not that."""
    text = text.strip()
    if text.endswith("Z"):
        text = text[:-1] + "+00:00"
    try:
        return datetime.fromisoformat(text)
    except ValueError:
        return None


def parse_instant(value: object, tz: tzinfo) -> datetime:
    """An instant from YAML or the command line: ISO text, a datetime or a date."""
    if isinstance(value, datetime):
        dt = value
    elif isinstance(value, date):
        dt = datetime.combine(value, time(0, 0))
    elif isinstance(value, str):
        parsed = _from_iso(value)
        if parsed is None:
            raise TimeFormatError(f"time {brief(value)} is not ISO 8601 like 2026-12-14T09:00")
        dt = parsed
    else:
        raise TimeFormatError(f"time {brief(value)} must be ISO 8601 like 2026-12-14T09:00")
    if not EARLIEST <= dt.replace(tzinfo=None) <= LATEST:
        raise TimeFormatError(
            f"time {brief(value)} is outside the years tvo handles ({EARLIEST.year} to {LATEST.year})"
        )
    if dt.tzinfo is None:
        return localize(dt, tz)
    return dt


def iso(dt: datetime, tz: tzinfo | None = None) -> str:
    """ISO text with the UTC offset, in ``tz`` if given, to the second."""
    if tz is not None:
        dt = dt.astimezone(tz)
    return dt.isoformat(timespec="seconds")


def parse_when(text: str, tz: tzinfo, now: datetime) -> datetime:
    """``HH:MM`` (that time on ``now``'s day, in ``tz``) or an ISO instant, as operators type them."""
    stripped = text.strip()
    if _CLOCK.match(stripped):
        day = now.astimezone(tz).date()
        clock = parse_clock(stripped)
        if clock == time(0, 0) and stripped.startswith("24"):  # 24:00 is the midnight that ends the day
            day += timedelta(days=1)
        return localize(datetime.combine(day, clock), tz)
    if _from_iso(stripped) is None:
        raise TimeFormatError(f"time {brief(stripped)} is neither HH:MM nor ISO 8601 like 2026-12-14T09:00")
    return parse_instant(stripped, tz)

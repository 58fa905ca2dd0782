"""The agenda: day by day, what closes when. Operators plan a week at a time ("what is closed on
Thursday?"), and a timeline of instants does not say it in days.

A day is midnight to midnight in the schedule's zone (23 or 25 hours on a DST night); each
closure's windows are merged, and a closure open across midnight is listed on both days, cut at
midnight, with which side goes on. Disabled closures apply nowhere and are left out.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from datetime import date, datetime, time, timedelta, tzinfo

from .closure import Closure

#: Days one agenda may span: a year, day by day.
MAX_AGENDA_DAYS = 366


@dataclass(frozen=True)
class AgendaEntry:
    """One closure closed over part of a day (``start``, ``end`` cut at the day's midnights)."""

    closure_id: str
    label: str
    start: datetime
    end: datetime
    from_day_before: bool  # it was already closed at the day's first midnight
    into_next_day: bool  # it is still closed at the day's last midnight
    whole_day: bool = False  # closed from the first midnight to the last


@dataclass(frozen=True)
class AgendaDay:
    day: date
    start: datetime  # the day's first midnight, in the schedule's zone
    end: datetime  # the next day's
    entries: tuple[AgendaEntry, ...]


def _midnight(day: date, tz: tzinfo) -> datetime:
    """The day's first instant in ``tz`` (a zone whose clocks skip midnight starts it later)."""
    at = datetime.combine(day, time(0), tz)
    return datetime.fromtimestamp(at.timestamp(), tz)


def agenda(closures: Sequence[Closure], first: date, days: int, tz: tzinfo) -> list[AgendaDay]:
    """``days`` days from ``first``, each with the closures closed during it, by start time."""
    if not 1 <= days <= MAX_AGENDA_DAYS:
        raise ValueError(f"an agenda spans 1 to {MAX_AGENDA_DAYS} days, not {days}")
    out = []
    for k in range(days):
        day = first + timedelta(days=k)
        t0, t1 = _midnight(day, tz), _midnight(day + timedelta(days=1), tz)
        entries = []
        for closure in closures:
            for start, end in closure.whole_occurrences(t0, t1, tz):
                entries.append(
                    AgendaEntry(
                        closure.id,
                        closure.label or closure.id,
                        max(start, t0).astimezone(tz),
                        min(end, t1).astimezone(tz),
                        start < t0,
                        end > t1,
                        start <= t0 and end >= t1,
                    )
                )
        entries.sort(key=lambda e: (e.start, e.label))
        out.append(AgendaDay(day, t0, t1, tuple(entries)))
    return out


def entry_text(entry: AgendaEntry) -> str:
    """``11:30-13:30``, ``22:00 on into the next day``, ``until 06:00, from the day before``."""
    if entry.whole_day:
        return "all day"
    if entry.from_day_before:
        return f"until {entry.end:%H:%M}, from the day before"
    if entry.into_next_day:
        return f"from {entry.start:%H:%M} on into the next day"
    return f"{entry.start:%H:%M}-{entry.end:%H:%M}"


def agenda_lines(days: Sequence[AgendaDay]) -> list[str]:
    """The agenda as the command line and the console show it: a heading a day, a line a closure."""
    lines = []
    for day in days:
        lines.append(f"{day.day:%a %d %b %Y}")
        if not day.entries:
            lines.append("  nothing closes")
        for entry in day.entries:
            lines.append(f"  {entry_text(entry):<12} {entry.label} ({entry.closure_id})")
    return lines

"""The closures as an iCalendar (RFC 5545) file people can subscribe to: one event for each time
a closure applies, so staff see in their own calendar when a passage is closed to the robots.

Written by the ``icalendar`` package, not by hand. Each event's UID is the closure's id and the
start, so a calendar that reads the file again updates events instead of doubling them; times are
UTC instants (``...Z``), which every client shows in its own zone."""

from __future__ import annotations

from datetime import datetime, tzinfo

from .closure import Closure


def closures_calendar(
    closures: tuple[Closure, ...], t0: datetime, t1: datetime, tz: tzinfo, name: str, stamp: datetime
) -> bytes:
    """Every occurrence (whole, windows of a closure merged) that overlaps ``[t0, t1)``;
    ``stamp`` is the DTSTAMP each event carries (the time of the export, passed in)."""
    from icalendar import Calendar, Event

    calendar = Calendar()
    calendar.add("prodid", "-//tvo//Transient Virtual Obstacles//EN")
    calendar.add("version", "2.0")
    calendar.add("x-wr-calname", f"Closed to robots: {name}")
    for closure in closures:
        for start, end in closure.whole_occurrences(t0, t1, tz):
            event = Event()
            event.add("uid", f"{closure.id}-{start:%Y%m%dT%H%M%SZ}@tvo")
            event.add("dtstamp", stamp)
            event.add("dtstart", start)
            event.add("dtend", end)
            event.add("summary", f"Closed to robots: {closure.label or closure.id}")
            detail = ", ".join(w.describe(tz) for w in closure.windows)
            event.add(
                "description", f"tvo closure '{closure.id}' ({detail})" + (f"\n{closure.note}" if closure.note else "")
            )
            event.add("categories", ["tvo", "robots"])
            calendar.add_component(event)
    return bytes(calendar.to_ical())

"""Windows from an iCalendar (RFC 5545) calendar: each occurrence of a matching event is one
window occurrence, so a cleaning rota kept in Outlook, Google or Nextcloud closes its passage.

``icalendar`` parses the file and ``recurring-ical-events`` expands it (RRULE, RDATE, EXDATE,
RECURRENCE-ID overrides), never a hand-written expander. What this module adds is how an event
becomes an interval on the schedule's clock:

* an event with a time zone (``DTSTART;TZID=...`` or ``...Z``) keeps its own zone: its instants are
  what the calendar says, whatever the schedule's zone;
* a floating time (no zone) and an all-day event (``VALUE=DATE``: from the start day's midnight to
  the end day's) are read on the schedule's clock, DST-exact as every other window;
* a cancelled event (``STATUS:CANCELLED``) and one that lasts no time close nothing.

Expansion is remembered by week: the service asks "what holds now" often, and a calendar's
recurrences are the same each time it asks.
"""

from __future__ import annotations

import hashlib
import re
import threading
from dataclasses import dataclass, field
from datetime import date, datetime, time, timedelta, tzinfo
from typing import Any

from ..errors import CalendarError, HorizonError, brief
from ..kept import Kept
from .exceptions import Exceptions
from .intervals import Interval, skip_words, without_skipped
from .timeparse import UTC, localize

#: A calendar with more events than this (series and one-offs together) is refused: a shared
#: team calendar of many years holds a few thousand.
MAX_EVENTS = 20_000
#: No week of a calendar holds more occurrences than this: past it the calendar is not a rota,
#: and a question about it is too big to answer.
MAX_PER_WEEK = 50_000
#: A rule that repeats more often than this is refused (``FREQ=SECONDLY``, every minute): a
#: closure that opens and shuts every few minutes is no closure, and a year of it is millions.
MIN_REPEAT = timedelta(minutes=5)
#: The span expanded at a time, and remembered.
BLOCK = timedelta(days=7)
#: A floating or all-day event is placed on the schedule's clock after the library finds it; the
#: library is asked this much more on each side so no zone (at most 26 h from UTC) hides one.
SLACK = timedelta(days=2)
#: No query spans more blocks than this (ten years): past it the question is too big to answer.
MAX_BLOCKS = 530
_EPOCH = datetime(2000, 1, 3, tzinfo=UTC)  # a Monday: blocks run Monday to Monday, UTC


@dataclass(frozen=True)
class CalendarFeed:
    """A parsed calendar, named as the schedule names it; equal when its bytes are."""

    source: str  # as written in the schedule: a path beside it or a URL
    sha256: str
    location: str = field(compare=False)  # the file's path (resolved) or the URL
    calendar: Any = field(compare=False, repr=False)
    lock: threading.Lock = field(default_factory=threading.Lock, compare=False, repr=False)
    _query: list[Any] = field(default_factory=list, compare=False, repr=False)

    def query(self) -> Any:
        """recurring-ical-events' query of the calendar, made once (call with ``lock`` held)."""
        if not self._query:
            import recurring_ical_events

            self._query.append(recurring_ical_events.of(self.calendar, skip_bad_series=True))
        return self._query[0]

    @property
    def events(self) -> int:
        return len(self.calendar.walk("VEVENT"))


def _line_in(text: str, fragment: str) -> str:
    """``line N: `` of the first line of ``text`` that holds ``fragment``, or nothing."""
    if fragment:
        for number, line in enumerate(text.splitlines(), 1):
            if fragment in line:
                return f"line {number}: "
    return ""


def _parse_fault(text: str, exc: Exception) -> str:
    message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    quoted = re.search(r"'([^']{1,200})'", message)
    return _line_in(text, quoted.group(1) if quoted else "") + message


def _event_name(event: Any, index: int) -> str:
    summary, uid = event.get("SUMMARY"), event.get("UID")
    named = f" {brief(str(summary), 60)}" if summary is not None else ""
    return f"event {index + 1}{named}" + (f" (UID {brief(str(uid), 60)})" if uid is not None else "")


def read_calendar(source: str, data: bytes, location: str = "") -> CalendarFeed:
    """The calendar in ``data`` (the bytes of ``source``), checked so that every query of it
    can be answered; :class:`CalendarError` saying what is wrong (with the line where it can)."""
    from icalendar import Calendar

    where = f"calendar {source}"
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise CalendarError(f"{where}: not UTF-8 text (byte {exc.start})") from None
    if not text.strip():
        raise CalendarError(f"{where}: the file is empty (expected BEGIN:VCALENDAR)")
    try:
        calendar = Calendar.from_ical(text)
    except Exception as exc:  # noqa: BLE001 - icalendar raises ValueError, KeyError and its own on garbled input
        raise CalendarError(f"{where}: does not parse as iCalendar: {_parse_fault(text, exc)}") from None
    if getattr(calendar, "name", None) != "VCALENDAR":
        raise CalendarError(f"{where}: not a calendar (expected BEGIN:VCALENDAR, found {calendar.name})")
    events = calendar.walk("VEVENT")
    if len(events) > MAX_EVENTS:
        raise CalendarError(f"{where}: {len(events):,} events, more than the {MAX_EVENTS:,} tvo reads")
    for component in calendar.walk():
        for name, why in getattr(component, "errors", ()):  # icalendar keeps a broken value aside
            value = component.get(name) if name else None
            fragment = f"{name or ''}" + (f":{value}" if isinstance(value, str) else "")
            index = next((i for i, e in enumerate(events) if e is component), None)
            what = _event_name(component, index) if index is not None else component.name
            raise CalendarError(f"{where}: {_line_in(text, fragment)}{what}: {name or 'a line'} {why}")
    for index, event in enumerate(events):
        if "DTSTART" not in event:
            raise CalendarError(f"{where}: {_event_name(event, index)} has no DTSTART")
        for name in _ONCE:
            if isinstance(event.get(name), list):
                raise CalendarError(
                    f"{where}: {_event_name(event, index)} has {len(event.get(name))} {name} lines (it may have one)"
                )
        for name in ("DTSTART", "DTEND"):
            prop = event.get(name)
            zone_id = getattr(prop, "params", {}).get("TZID") if prop is not None else None
            value = event.decoded(name) if prop is not None else None
            if zone_id and isinstance(value, datetime) and value.tzinfo is None:
                raise CalendarError(
                    f"{where}: {_line_in(text, f'TZID={zone_id}')}{_event_name(event, index)}: {name} is in the "
                    f"time zone {brief(str(zone_id))}, which the calendar does not define (VTIMEZONE) and tvo "
                    "does not know; the event would be read in the wrong zone"
                )
        _check_rule(where, event, index)
    try:
        import recurring_ical_events

        recurring_ical_events.of(calendar)  # builds every series: a bad RRULE is said here
    except Exception as exc:  # noqa: BLE001 - the library's InvalidCalendar and ValueError
        raise CalendarError(f"{where}: {_parse_fault(text, exc)}") from None
    return CalendarFeed(source, hashlib.sha256(data).hexdigest(), location or source, calendar)


#: The properties an event may have once (RFC 5545, 3.6.1): a second one is not a calendar.
_ONCE = ("DTSTART", "DTEND", "DURATION", "RECURRENCE-ID", "UID", "STATUS", "SUMMARY")
_STEPS = {"SECONDLY": timedelta(seconds=1), "MINUTELY": timedelta(minutes=1)}


_DAYS_IN = {1: 31, 2: 29, 3: 31, 4: 30, 5: 31, 6: 30, 7: 31, 8: 31, 9: 30, 10: 31, 11: 30, 12: 31}


def _numbers(rule: Any, key: str) -> list[int]:
    found = rule.get(key) or []
    try:
        return [int(v) for v in (found if isinstance(found, list) else [found])]
    except (TypeError, ValueError):
        return []


def _never_matches(rule: Any) -> str | None:
    """Why ``rule`` can have no occurrence (its days name no day of its months), or None.

    dateutil, which expands rules, looks for a first match until the year 9999: such a rule
    would cost seconds on every question, so it is refused when it is read."""
    months = _numbers(rule, "BYMONTH") or list(_DAYS_IN)
    monthdays = _numbers(rule, "BYMONTHDAY")
    if monthdays and not any(0 < abs(d) <= _DAYS_IN.get(m, 0) for d in monthdays for m in months):
        return f"BYMONTHDAY {','.join(map(str, monthdays))} is a day none of its months has"
    yeardays = _numbers(rule, "BYYEARDAY")
    if yeardays and _numbers(rule, "BYMONTH"):
        hit = set()
        for length in (365, 366):
            for day in yeardays:
                number = day if day > 0 else length + 1 + day
                if 1 <= number <= length:
                    hit.add((date(2025 if length == 365 else 2024, 1, 1) + timedelta(days=number - 1)).month)
        if not hit & set(months):
            return f"BYYEARDAY {','.join(map(str, yeardays))} falls in none of its months"
    return None


def _check_rule(where: str, event: Any, index: int) -> None:
    """Refuse a rule that repeats more often than ``MIN_REPEAT``, steps by less than one, or can
    never match."""
    rules = event.get("RRULE")
    for rule in rules if isinstance(rules, list) else [rules] if rules is not None else []:
        freq = str((rule.get("FREQ") or [""])[0]).upper()
        steps = _numbers(rule, "INTERVAL") or [1]
        interval = steps[0]
        if interval < 1:
            raise CalendarError(
                f"{where}: {_event_name(event, index)}: its rule's INTERVAL={interval} must be 1 or more"
            )
        if freq in _STEPS and _STEPS[freq] * interval < MIN_REPEAT:
            raise CalendarError(
                f"{where}: {_event_name(event, index)} repeats FREQ={freq};INTERVAL={interval}, more often than "
                f"every {int(MIN_REPEAT.total_seconds() // 60)} minutes; a closure needs a rule of minutes or longer"
            )
        never = _never_matches(rule)
        if never is not None:
            raise CalendarError(f"{where}: {_event_name(event, index)}: its rule never occurs: {never}")


def _instant(value: date | datetime, tz: tzinfo) -> datetime:
    """An event's start or end as a UTC instant: its own zone if it has one, else the schedule's."""
    if not isinstance(value, datetime):
        value = datetime.combine(value, time())
    if value.tzinfo is None:
        value = localize(value, tz)
    return value.astimezone(UTC)


def matches(event: Any, match: str | None) -> bool:
    """Whether ``event`` is one the window takes: its summary contains ``match`` or one of its
    categories is ``match`` (either ignoring case); every event when ``match`` is None."""
    if match is None:
        return True
    wanted = match.casefold()
    if wanted in str(event.get("SUMMARY", "")).casefold():
        return True
    found = event.get("CATEGORIES")
    lists = found if isinstance(found, list) else [found] if found is not None else []
    return any(str(category).casefold() == wanted for entry in lists for category in getattr(entry, "cats", []))


def _interval(event: Any, tz: tzinfo) -> Interval | None:
    if str(event.get("STATUS", "")).upper() == "CANCELLED":
        return None
    start = event.decoded("DTSTART")
    end = event.decoded("DTEND") if "DTEND" in event else None
    if not isinstance(start, date) or not isinstance(end, (date, type(None))):
        return None  # read_calendar refused broken values: nothing else reaches here
    if end is None:
        end = start + timedelta(days=1) if not isinstance(start, datetime) else start
    begin, finish = _instant(start, tz), _instant(end, tz)
    return (begin, finish) if finish > begin else None


def _expand(feed: CalendarFeed, match: str | None, tz: tzinfo, first: int, last: int) -> dict[int, list[Interval]]:
    """The intervals of matching events that overlap each block from ``first`` to ``last``."""
    start, end = _EPOCH + first * BLOCK, _EPOCH + (last + 1) * BLOCK
    with feed.lock:
        events = feed.query().between(start - SLACK, end + SLACK)
    if len(events) > MAX_PER_WEEK * (last - first + 1):
        raise HorizonError(
            f"calendar {feed.source} has {len(events):,} occurrences in the {last - first + 1} weeks from "
            f"{start:%Y-%m-%d}, more than {MAX_PER_WEEK:,} a week; ask about a shorter span"
        )
    blocks: dict[int, list[Interval]] = {index: [] for index in range(first, last + 1)}
    for event in events:
        interval = _interval(event, tz)
        if interval is None or not matches(event, match):
            continue
        low = max(first, (interval[0] - _EPOCH) // BLOCK)
        high = min(last, (interval[1] - timedelta(microseconds=1) - _EPOCH) // BLOCK)
        for index in range(low, high + 1):
            blocks[index].append(interval)
    return blocks


class _Blocks:
    """Expanded weeks, remembered (the least recently used forgotten past ``KEPT``)."""

    KEPT = 4096
    RUN = 8  # weeks asked of the library at once: a year is seven calls, a minute's question one

    def __init__(self) -> None:
        self.kept: Kept[tuple[CalendarFeed, str | None, tzinfo, int], tuple[Interval, ...]] = Kept(self.KEPT)

    def get(self, feed: CalendarFeed, match: str | None, tz: tzinfo, first: int, last: int) -> set[Interval]:
        found: set[Interval] = set()
        index = first
        while index <= last:
            known = self.kept.find((feed, match, tz, index))
            if known is not None:
                found.update(known)
                index += 1
                continue
            run_end = min(last, index + self.RUN - 1)
            for number, intervals in _expand(feed, match, tz, index, run_end).items():
                found.update(intervals)
                self.kept.put((feed, match, tz, number), tuple(intervals))
            index = run_end + 1
        return found


_BLOCKS = _Blocks()


@dataclass(frozen=True)
class IcalWindow:
    """The occurrences of a calendar's events (those ``match`` picks), each one window."""

    source: str  # as the schedule writes it
    feed: CalendarFeed
    match: str | None = None
    skip: Exceptions | None = None  # the days it does not start on (``except:``)

    def occurrences(self, t0: datetime, t1: datetime, tz: tzinfo) -> list[Interval]:
        t0, t1 = t0.astimezone(UTC), t1.astimezone(UTC)
        if t1 <= t0:
            return []
        first = (t0 - _EPOCH) // BLOCK
        last = (t1 - timedelta(microseconds=1) - _EPOCH) // BLOCK
        if last - first >= MAX_BLOCKS:
            raise HorizonError(
                f"calendar {self.source} asked about {(t1 - t0).days:,} days; tvo expands a calendar "
                f"at most {MAX_BLOCKS * 7 // 365} years at a time"
            )
        found = _BLOCKS.get(self.feed, self.match, tz, first, last)
        out = sorted(iv for iv in found if iv[0] < t1 and iv[1] > t0)
        return without_skipped(out, self.skip, tz)

    def describe(self, tz: tzinfo) -> str:
        matching = f" matching {self.match!r}" if self.match is not None else ""
        return f"calendar {self.source}{matching}" + skip_words(self.skip)


def is_url(source: str) -> bool:
    return source.startswith(("http://", "https://"))

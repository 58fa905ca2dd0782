"""Windows from iCalendar files (``- ical: cleaning.ics``): a corpus of calendars (recurring with
EXDATE and overrides, RDATE, all-day, floating times, another zone, across DST) expanded against
``recurring-ical-events`` itself, broken files said with their line, and what ``tvo check``,
``tvo timeline`` and the .ics export make of them."""

from __future__ import annotations

import textwrap
from datetime import date, datetime, time, timedelta, timezone
from pathlib import Path
from zoneinfo import ZoneInfo

import icalendar
import pytest
import recurring_ical_events
from hypothesis import given, settings
from hypothesis import strategies as st

from tvo_core.errors import CalendarError
from tvo_core.schedules.calendar_in import IcalWindow, read_calendar
from tvo_core.schedules.checking import check_text
from tvo_core.schedules.writing import window_to_yaml

from .helpers import run_tvo

UTC = timezone.utc
BERLIN = """\
BEGIN:VTIMEZONE
TZID:Europe/Berlin
BEGIN:STANDARD
DTSTART:19701025T030000
RRULE:FREQ=YEARLY;BYMONTH=10;BYDAY=-1SU
TZOFFSETFROM:+0200
TZOFFSETTO:+0100
END:STANDARD
BEGIN:DAYLIGHT
DTSTART:19700329T020000
RRULE:FREQ=YEARLY;BYMONTH=3;BYDAY=-1SU
TZOFFSETFROM:+0100
TZOFFSETTO:+0200
END:DAYLIGHT
END:VTIMEZONE
"""


def ics(*events: str, zones: str = BERLIN) -> bytes:
    body = "".join(f"BEGIN:VEVENT\n{textwrap.dedent(e).strip()}\nEND:VEVENT\n" for e in events)
    text = f"BEGIN:VCALENDAR\nVERSION:2.0\nPRODID:-//tvo tests//EN\n{zones}{body}END:VCALENDAR\n"
    return text.replace("\n", "\r\n").encode()


ROTA = """\
    UID:rota@site
    SUMMARY:Floor cleaning
    CATEGORIES:Cleaning,Rota
    DTSTART;TZID=Europe/Berlin:20261221T060000
    DTEND;TZID=Europe/Berlin:20261221T070000
    RRULE:FREQ=DAILY;COUNT=8
    EXDATE;TZID=Europe/Berlin:20261223T060000
"""
MOVED = """\
    UID:rota@site
    RECURRENCE-ID;TZID=Europe/Berlin:20261224T060000
    SUMMARY:Floor cleaning (late)
    DTSTART;TZID=Europe/Berlin:20261224T080000
    DTEND;TZID=Europe/Berlin:20261224T093000
"""
SHUTDOWN = """\
    UID:shutdown@site
    SUMMARY:Christmas shutdown
    DTSTART;VALUE=DATE:20261225
    DTEND;VALUE=DATE:20261227
"""
FLOATING = """\
    UID:floating@site
    SUMMARY:Window cleaning
    DTSTART:20261222T120000
    DTEND:20261222T130000
"""
NEW_YORK = """\
    UID:ny@site
    SUMMARY:Audit call
    DTSTART;TZID=America/New_York:20261222T090000
    DTEND;TZID=America/New_York:20261222T100000
"""
CANCELLED = """\
    UID:gone@site
    SUMMARY:Floor cleaning, extra
    STATUS:CANCELLED
    DTSTART:20261226T100000Z
    DTEND:20261226T110000Z
"""


def window(data: bytes, match: str | None = None) -> IcalWindow:
    return IcalWindow("cal.ics", read_calendar("cal.ics", data, "cal.ics"), match)


def local(w: IcalWindow, tz: ZoneInfo, t0: datetime, t1: datetime) -> list[tuple[str, str]]:
    return [
        (f"{s.astimezone(tz):%m-%d %H:%M}", f"{e.astimezone(tz):%m-%d %H:%M}") for s, e in w.occurrences(t0, t1, tz)
    ]


def test_a_rota_with_an_exdate_and_a_moved_occurrence_gives_exactly_the_calendars_occurrences():
    tz = ZoneInfo("Europe/Berlin")
    rota = window(ics(ROTA, MOVED))
    got = local(rota, tz, datetime(2026, 12, 20, tzinfo=tz), datetime(2027, 1, 5, tzinfo=tz))
    assert got == [
        ("12-21 06:00", "12-21 07:00"),
        ("12-22 06:00", "12-22 07:00"),  # the 23rd is an EXDATE
        ("12-24 08:00", "12-24 09:30"),  # moved by its RECURRENCE-ID override
        ("12-25 06:00", "12-25 07:00"),
        ("12-26 06:00", "12-26 07:00"),
        ("12-27 06:00", "12-27 07:00"),
        ("12-28 06:00", "12-28 07:00"),  # COUNT=8 from the 21st: the 28th is the last
    ]


def test_a_google_calendars_x_wr_timezone_places_its_floating_times_in_that_zone():
    data = ics(FLOATING, zones="X-WR-TIMEZONE:Europe/Berlin\n")
    tz = ZoneInfo("Asia/Tokyo")
    berlin = ZoneInfo("Europe/Berlin")
    found = window(data).occurrences(datetime(2026, 12, 20, tzinfo=UTC), datetime(2026, 12, 25, tzinfo=UTC), tz)
    assert found == [(datetime(2026, 12, 22, 12, tzinfo=berlin), datetime(2026, 12, 22, 13, tzinfo=berlin))]


def test_rdates_add_occurrences_in_their_own_zone_and_the_rule_keeps_its_count():
    extra = ROTA + "    RDATE;TZID=Europe/Berlin:20261231T100000,20270102T100000\n"
    tz = ZoneInfo("Europe/Berlin")
    got = local(window(ics(extra)), tz, datetime(2026, 12, 27, tzinfo=tz), datetime(2027, 1, 5, tzinfo=tz))
    assert got == [
        ("12-27 06:00", "12-27 07:00"),
        ("12-28 06:00", "12-28 07:00"),
        ("12-31 10:00", "12-31 11:00"),  # an RDATE lasts as long as the series' first occurrence
        ("01-02 10:00", "01-02 11:00"),
    ]


def test_all_day_and_floating_events_are_read_on_the_schedules_clock_and_zoned_ones_keep_their_zone():
    data = ics(SHUTDOWN, FLOATING, NEW_YORK)
    t0, t1 = datetime(2026, 12, 20, tzinfo=UTC), datetime(2027, 1, 1, tzinfo=UTC)
    for zone in ("Asia/Tokyo", "Europe/Berlin", "America/Los_Angeles"):
        tz = ZoneInfo(zone)
        found = window(data).occurrences(t0, t1, tz)
        shutdown = window(data, "shutdown").occurrences(t0, t1, tz)
        assert shutdown == [(datetime(2026, 12, 25, tzinfo=tz), datetime(2026, 12, 27, tzinfo=tz))]
        assert window(data, "window").occurrences(t0, t1, tz) == [
            (datetime(2026, 12, 22, 12, tzinfo=tz), datetime(2026, 12, 22, 13, tzinfo=tz))
        ]
        ny = ZoneInfo("America/New_York")  # the same instant whatever the schedule's zone
        assert window(data, "audit").occurrences(t0, t1, tz) == [
            (datetime(2026, 12, 22, 9, tzinfo=ny), datetime(2026, 12, 22, 10, tzinfo=ny))
        ]
        assert len(found) == 3


def test_match_takes_words_of_the_summary_or_a_whole_category_ignoring_case_and_cancelled_events_close_nothing():
    data = ics(ROTA, MOVED, CANCELLED, FLOATING)
    t0, t1 = datetime(2026, 12, 20, tzinfo=UTC), datetime(2027, 1, 1, tzinfo=UTC)
    assert len(window(data, "FLOOR CLEANING").occurrences(t0, t1, UTC)) == 7  # the moved one too; not the cancelled
    assert len(window(data, "rota").occurrences(t0, t1, UTC)) == 6  # the override has no categories
    assert window(data, "ro").occurrences(t0, t1, UTC) == []  # a category is matched whole
    assert len(window(data).occurrences(t0, t1, UTC)) == 8


def test_a_floating_weekly_event_across_the_spring_forward_night_keeps_its_wall_clock_time():
    data = ics(
        """\
        UID:w@site
        SUMMARY:Night clean
        DTSTART:20270321T023000
        DTEND:20270321T033000
        RRULE:FREQ=WEEKLY;COUNT=3
        """
    )
    tz = ZoneInfo("Europe/Berlin")  # 2027-03-28 02:30 does not exist there: it moves to 03:00 as cron windows do
    got = local(window(data), tz, datetime(2027, 3, 20, tzinfo=tz), datetime(2027, 4, 10, tzinfo=tz))
    assert got == [("03-21 02:30", "03-21 03:30"), ("03-28 03:00", "03-28 03:30"), ("04-04 02:30", "04-04 03:30")]


def _reference(data: bytes, t0: datetime, t1: datetime) -> list[tuple[datetime, datetime]]:
    """recurring-ical-events' own answer for a calendar of zoned events: no reading of ours in it."""
    calendar = icalendar.Calendar.from_ical(data)
    out = []
    for event in recurring_ical_events.of(calendar).between(t0, t1):
        start, end = event["DTSTART"].dt.astimezone(UTC), event["DTEND"].dt.astimezone(UTC)
        if start < t1 and end > t0 and end > start:
            out.append((start, end))
    return sorted(set(out))


@settings(max_examples=25, deadline=None)
@given(
    freq=st.sampled_from(["DAILY", "WEEKLY", "MONTHLY", "HOURLY"]),
    interval=st.integers(1, 3),
    count=st.integers(1, 40),
    minutes=st.integers(5, 600),
    excluded=st.lists(st.integers(0, 39), max_size=4),
    moved=st.integers(0, 39),
    zone=st.sampled_from(["Europe/Berlin", "America/New_York", "Asia/Tokyo", "UTC"]),
    offset_days=st.integers(0, 300),
)
def test_zoned_series_match_recurring_ical_events_over_any_span(
    freq, interval, count, minutes, excluded, moved, zone, offset_days
):
    tz = ZoneInfo(zone)
    first = datetime(2026, 1, 5, 6, 30, tzinfo=tz) + timedelta(days=offset_days)
    rule = icalendar.vRecur({"FREQ": freq, "INTERVAL": interval, "COUNT": count})
    starts = list(
        recurring_ical_events.of(_one(first, minutes, rule, [], None)).between(first, first + timedelta(days=4000))
    )
    when = [e["DTSTART"].dt for e in starts]
    exdates = [when[i] for i in excluded if i < len(when)]
    override = when[moved] if moved < len(when) else None
    data = _one(first, minutes, rule, exdates, override).to_ical()
    ours = window(data)
    for span in (timedelta(hours=5), timedelta(days=3), timedelta(days=45), timedelta(days=800)):
        t0 = first - timedelta(days=1) + span / 3
        t1 = t0 + span
        assert ours.occurrences(t0, t1, ZoneInfo("Asia/Tokyo")) == _reference(data, t0, t1)


def _one(first: datetime, minutes: int, rule, exdates: list, override: datetime | None) -> icalendar.Calendar:
    calendar = icalendar.Calendar()
    calendar.add("prodid", "-//tvo tests//EN")
    calendar.add("version", "2.0")
    event = icalendar.Event()
    event.add("uid", "series@tvo")
    event.add("summary", "Cleaning")
    event.add("dtstart", first)
    event.add("dtend", first + timedelta(minutes=minutes))
    event.add("rrule", rule)
    for day in exdates:
        event.add("exdate", day)
    calendar.add_component(event)
    if override is not None:
        moved = icalendar.Event()
        moved.add("uid", "series@tvo")
        moved.add("recurrence-id", override)
        moved.add("summary", "Cleaning, moved")
        moved.add("dtstart", override + timedelta(hours=2))
        moved.add("dtend", override + timedelta(hours=2, minutes=minutes))
        calendar.add_component(moved)
    return calendar


@pytest.mark.parametrize(
    ("data", "said"),
    [
        (b"garbage\r\n", "line 1: Content line could not be parsed"),
        (b"", "the file is empty"),
        (b"\xff\xfeB\x00", "not UTF-8 text"),
        (b"BEGIN:VEVENT\r\nUID:x\r\nEND:VEVENT\r\n", "not a calendar (expected BEGIN:VCALENDAR, found VEVENT)"),
        (ics("UID:x\nSUMMARY:Mop\nDTSTART:2026xx"), "line 22: event 1 'Mop' (UID 'x'): DTSTART Expected time"),
        (
            ics("UID:x\nDTSTART:20261221T060000Z\nRRULE:FREQ=WEEKLYY"),
            "line 22: event 1 (UID 'x'): RRULE Expected frequency",
        ),
        (ics("UID:x\nSUMMARY:No start"), "event 1 'No start' (UID 'x') has no DTSTART"),
        (
            ics("UID:x\nDTSTART;TZID=Mars/Olympus:20261221T060000"),
            "time zone 'Mars/Olympus', which the calendar does not define",
        ),
        (
            ics("UID:x\nDTSTART:20261221T060000Z\nRRULE:FREQ=SECONDLY"),
            "repeats FREQ=SECONDLY;INTERVAL=1, more often than every 5 minutes",
        ),
    ],
)
def test_a_broken_calendar_is_one_clean_reason_with_its_line(data, said):
    with pytest.raises(CalendarError) as caught:
        read_calendar("cal.ics", data, "cal.ics")
    assert str(caught.value).startswith("calendar cal.ics: ") and said in str(caught.value), str(caught.value)


HEAD = "version: 1\ntimezone: {zone}\nclosures:\n  - id: mop\n    rect: [1, 1, 5, 5]\n    windows:\n"


def _site(tmp_path: Path, windows: str, data: bytes = ics(ROTA, MOVED), zone: str = "Europe/Berlin") -> Path:
    (tmp_path / "cleaning.ics").write_bytes(data)
    schedule = tmp_path / "site.yaml"
    schedule.write_text(HEAD.format(zone=zone) + textwrap.indent(textwrap.dedent(windows), "      "))
    return schedule


def test_check_reads_the_calendar_beside_the_schedule_and_says_each_problem_on_its_line(tmp_path):
    good = _site(tmp_path, "- ical: cleaning.ics\n  match: floor\n")
    assert run_tvo("check", str(good)).returncode == 0
    bad = _site(
        tmp_path,
        """\
        - ical: cleaning.ics
          match: flor
        - ical: missing.ics
        - ical: cleaning.ics
          mtach: floor
        - ical: ""
        - ical: broken.ics
        """,
    )
    (tmp_path / "broken.ics").write_bytes(b"BEGIN:VCALENDAR\r\ngarbage\r\nEND:VCALENDAR\r\n")
    result = run_tvo("check", str(bad))
    assert result.returncode == 2 and "Traceback" not in result.stderr
    lines = result.stdout.splitlines() + result.stderr.splitlines()
    said = "\n".join(lines)
    assert (
        f"{bad}:8: warning: match 'flor' is in the summary or categories of none of the 2 events in cleaning.ics"
        in said
    )
    assert f"{bad}:9: error: calendar missing.ics: file not found" in said
    assert f"{bad}:11: error: unknown key 'mtach' in a ical window: did you mean 'match'?" in said
    assert f"{bad}:12: error: ical '' must be an .ics file beside the schedule or a URL" in said
    assert f"{bad}:13: error: calendar broken.ics: does not parse as iCalendar: line 2: " in said


def test_except_skips_calendar_occurrences_on_the_days_it_names(tmp_path):
    schedule = _site(tmp_path, "- ical: cleaning.ics\n  except:\n    dates: [2026-12-22, 2026-12-26..2026-12-27]\n")
    closure = check_text(schedule, schedule.read_bytes())[0].closures[0]
    tz = ZoneInfo("Europe/Berlin")
    days = [
        s.astimezone(tz).day
        for s, _ in closure.occurrences(datetime(2026, 12, 20, tzinfo=tz), datetime(2027, 1, 1, tzinfo=tz), tz)
    ]
    assert days == [21, 24, 25, 28]
    assert "calendar cleaning.ics, except 2026-12-22, 2026-12-26..2026-12-27" in closure.windows[0].describe(tz)


def test_timeline_agenda_and_the_ics_export_give_the_calendars_instants(tmp_path):
    schedule = _site(tmp_path, "- ical: cleaning.ics\n  match: cleaning\n")
    shown = run_tvo("timeline", str(schedule), "--from", "2026-12-24T00:00", "--to", "2026-12-25T00:00")
    assert "2026-12-24T08:00:00+01:00  2026-12-24T09:30:00+01:00  mop" in shown.stdout, shown.stdout
    agenda = run_tvo("agenda", str(schedule), "--from", "2026-12-21", "--days", "4")
    assert "Wed 23 Dec 2026\n  nothing closes" in agenda.stdout and "08:00-09:30  mop" in agenda.stdout
    out = tmp_path / "closures.ics"
    made = run_tvo(
        "timeline",
        str(schedule),
        "--from",
        "2026-12-20T00:00",
        "--to",
        "2027-01-01T00:00",
        "--format",
        "ics",
        "-o",
        str(out),
    )
    assert made.returncode == 0, made.stderr
    back = icalendar.Calendar.from_ical(out.read_bytes())
    exported = sorted((e.decoded("DTSTART"), e.decoded("DTEND")) for e in back.walk("VEVENT"))
    tz = ZoneInfo("Europe/Berlin")
    closure = check_text(schedule, schedule.read_bytes())[0].closures[0]
    assert exported == closure.whole_occurrences(datetime(2026, 12, 20, tzinfo=tz), datetime(2027, 1, 1, tzinfo=tz), tz)
    assert len(exported) == 7


def test_a_calendar_window_is_written_back_as_it_was_read():
    w = window(ics(ROTA), "floor")
    assert dict(window_to_yaml(w, UTC)) == {"ical": "cal.ics", "match": "floor"}


def test_a_calendar_two_closures_read_is_read_once_and_a_year_of_it_is_expanded_in_weeks(tmp_path):
    schedule = _site(tmp_path, "- ical: cleaning.ics\n")
    text = schedule.read_text() + "  - id: hall\n    rect: [6, 6, 9, 9]\n    windows:\n      - ical: ./cleaning.ics\n"
    schedule.write_text(text)
    reads: list[str] = []

    def reader(where: str) -> bytes:
        reads.append(where)
        return Path(where).read_bytes()

    found = check_text(schedule, schedule.read_bytes(), calendars=reader)[0]
    assert len(reads) == 1  # "cleaning.ics" and "./cleaning.ics" are one file: read once
    one, two = (c.windows[0] for c in found.closures)
    tz = ZoneInfo("Europe/Berlin")
    year = (datetime(2026, 1, 1, tzinfo=tz), datetime(2027, 1, 1, tzinfo=tz))
    assert one.occurrences(*year, tz) == two.occurrences(*year, tz) and len(one.occurrences(*year, tz)) == 7
    assert date(2026, 12, 24) in {s.astimezone(tz).date() for s, _ in one.occurrences(*year, tz)}
    assert time(8, 0) in {s.astimezone(tz).time() for s, _ in one.occurrences(*year, tz)}


_LINES = st.sampled_from(
    [
        "BEGIN:VCALENDAR",
        "END:VCALENDAR",
        "BEGIN:VEVENT",
        "END:VEVENT",
        "VERSION:2.0",
        "UID:x",
        "SUMMARY:Mop",
        "DTSTART:20261221T060000Z",
        "DTSTART;VALUE=DATE:20261221",
        "DTSTART;TZID=Europe/Berlin:20261221T060000",
        "DTSTART:2026",
        "DTEND:20261221T070000Z",
        "DTEND:20261220T070000Z",
        "DURATION:PT1H",
        "DURATION:-P1D",
        "RRULE:FREQ=DAILY;COUNT=3",
        "RRULE:FREQ=HOURLY;INTERVAL=0",
        "RRULE:FREQ=YEARLY;BYMONTH=13",
        "RRULE:FREQ=WEEKLY;UNTIL=20261201T000000Z",
        "RRULE:FREQ=MINUTELY;INTERVAL=5",
        "RRULE:FREQ=DAILY;BYMONTH=2;BYMONTHDAY=31",
        "RRULE:FREQ=DAILY;BYMONTH=6;BYYEARDAY=1",
        "RRULE:FREQ=MONTHLY;BYMONTHDAY=-31",
        "EXDATE:20261222T060000Z",
        "RDATE:20261230T060000Z",
        "RDATE;VALUE=PERIOD:20261230T060000Z/PT2H",
        "RECURRENCE-ID:20261222T060000Z",
        "STATUS:CANCELLED",
        "CATEGORIES:Cleaning",
        ":::",
        "BEGIN:VTIMEZONE",
        "END:VTIMEZONE",
        "TZID:Europe/Berlin",
    ]
)


@settings(max_examples=150, deadline=None)
@given(lines=st.lists(_LINES, max_size=24), noise=st.binary(max_size=12), wrapped=st.booleans())
def test_any_calendar_text_is_read_or_refused_with_a_reason_and_every_read_one_answers_queries(lines, noise, wrapped):
    if wrapped:  # most of the time an event, so the reading goes past the envelope
        lines = ["BEGIN:VCALENDAR", "VERSION:2.0", "BEGIN:VEVENT", *lines, "END:VEVENT", "END:VCALENDAR"]
        noise = b""
    data = "\r\n".join(lines).encode() + noise
    try:
        feed = read_calendar("fuzz.ics", data, "fuzz.ics")
    except CalendarError as exc:
        assert str(exc).startswith("calendar fuzz.ics: ")
        return
    w = IcalWindow("fuzz.ics", feed)
    # Three weeks: every date the lines name and the new year, and a bounded cost for the
    # five-minutely rule (6,000 occurrences here, where a quarter's 26,000 took 2 s an example).
    found = w.occurrences(
        datetime(2026, 12, 15, tzinfo=UTC), datetime(2027, 1, 5, tzinfo=UTC), ZoneInfo("Europe/Berlin")
    )
    assert all(s < e for s, e in found)

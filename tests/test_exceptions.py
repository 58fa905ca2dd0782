"""Windows that skip days (``except:``): dates, ranges and public holidays from ``holidays``,
in the schedule's zone, across years and DST; checked with lines; written back as read."""

from __future__ import annotations

import re
from datetime import date, datetime, time, timedelta
from pathlib import Path
from zoneinfo import ZoneInfo

import holidays
import pytest

from tvo_core.schedules.checking import check_text
from tvo_core.schedules.exceptions import Exceptions
from tvo_core.schedules.windows import BetweenWindow, CronWindow
from tvo_core.schedules.writing import window_to_yaml

HEAD = "version: 1\ntimezone: {zone}\nclosures:\n  - id: c\n    rect: [1, 1, 5, 5]\n    windows:\n"


def _check(windows: str, zone: str = "UTC", now: datetime | None = None):
    text = HEAD.format(zone=zone) + windows
    return check_text(Path("s.yaml"), text.encode(), now=now)


@pytest.mark.parametrize(
    ("code", "zone"), [("JP", "Asia/Tokyo"), ("DE-BY", "Europe/Berlin"), ("US-CA", "America/Los_Angeles")]
)
def test_a_daily_window_skips_exactly_the_public_holidays_holidays_knows_over_three_years(code, zone):
    schedule, _, problems = _check(
        f'      - between: "06:00-07:00"\n        except:\n          holidays: {code}\n', zone
    )
    assert not [p for p in problems if p.severity == "error"], problems
    tz = ZoneInfo(zone)
    window = schedule.closures[0].windows[0]
    t0, t1 = datetime(2026, 1, 1, tzinfo=tz), datetime(2029, 1, 1, tzinfo=tz)
    started = {s.astimezone(tz).date() for s, _ in window.occurrences(t0, t1, tz)}
    country, _, region = code.partition("-")
    off = set(holidays.country_holidays(country, subdiv=region or None, years=[2026, 2027, 2028]))
    every_day = {date(2026, 1, 1) + timedelta(days=k) for k in range((date(2029, 1, 1) - date(2026, 1, 1)).days)}
    assert started == every_day - off
    assert len(off) > 20  # three years of them: the comparison means something
    for s, e in window.occurrences(t0, t1, tz):  # DST-exact: 06:00 to 07:00 local, summer and winter
        assert s.astimezone(tz).time() == time(6, 0) and e.astimezone(tz).time() == time(7, 0)


def test_dates_and_ranges_are_skipped_in_the_schedules_zone_by_the_day_an_occurrence_starts():
    skip = Exceptions(frozenset({date(2026, 12, 24)}), ((date(2026, 12, 28), date(2027, 1, 3)),))
    night = BetweenWindow(time(22, 0), time(2, 0), "*", skip)  # starts the evening before
    tz = ZoneInfo("Asia/Tokyo")
    starts = [
        s.astimezone(tz).date()
        for s, _ in night.occurrences(datetime(2026, 12, 20, tzinfo=tz), datetime(2027, 1, 6, tzinfo=tz), tz)
    ]
    assert date(2026, 12, 24) not in starts and date(2026, 12, 25) in starts  # from 22:00 on the 24th: skipped
    assert not any(date(2026, 12, 28) <= d <= date(2027, 1, 3) for d in starts)
    assert date(2027, 1, 4) in starts and date(2026, 12, 27) in starts
    cron = CronWindow("0 6 * * *", timedelta(hours=1), skip)
    assert "except" in cron.describe(tz) and "2026-12-28..2027-01-03" in cron.describe(tz)


@pytest.mark.parametrize(
    ("body", "line", "phrase"),
    [
        ("          holidays: XX\n", 9, "no public holidays are known for country XX"),
        ("          holidays: DE-QQ\n", 9, "DE has no region QQ"),
        ("          dates: [2026-12-30..2026-12-01]\n", 9, "ends before it starts"),
        ("          dates: [Christmas]\n", 9, "is not a date like"),
        ("          weekends: true\n", 9, "unknown key 'weekends' in except"),
        ("          dates: [2000-01-01..2030-12-31]\n", 9, "more than 3,660 (ten years)"),
    ],
)
def test_tvo_check_names_the_line_of_a_bad_exception(body, line, phrase):
    _, _, problems = _check('      - between: "06:00-07:00"\n        except:\n' + body)
    errors = [p for p in problems if p.severity == "error"]
    assert len(errors) == 1 and phrase in errors[0].message and errors[0].line == line, errors


def test_a_window_whose_every_occurrence_is_excepted_is_warned_about():
    _, _, problems = _check(
        '      - cron: "0 6 25 12 *"\n        duration: 1h\n        except:\n          dates: [2026-12-25, 2027-12-25]\n',
        now=datetime(2026, 12, 1, tzinfo=ZoneInfo("UTC")),
    )
    assert [p.line for p in problems if "never applies" in p.message] == [9]  # the except: line


def test_an_exception_is_written_back_as_it_reads():
    import io

    from ruamel.yaml import YAML

    skip = Exceptions(frozenset({date(2026, 12, 25)}), ((date(2026, 12, 28), date(2027, 1, 3)),), ("JP",))
    window = BetweenWindow(time(6, 0), time(7, 0), "1-5", skip)
    text = io.StringIO()
    YAML().dump([window_to_yaml(window, ZoneInfo("UTC"))], text)
    indented = "".join("      " + line + "\n" for line in text.getvalue().splitlines())
    schedule, _, problems = _check(indented)
    assert not [p for p in problems if p.severity == "error"], (indented, problems)
    assert schedule.closures[0].windows[0] == window


def test_the_ics_export_read_back_by_icalendar_gives_the_timelines_instants(tmp_path, capsys):
    """Each event is one time a closure applies: read back with icalendar, the events' instants
    are the closures' occurrences that ``tvo timeline --json`` reports, DST and exceptions included."""
    import json

    from icalendar import Calendar

    from tvo_core.cli.main import main

    (tmp_path / "s.yaml").write_text(
        "version: 1\ntimezone: Europe/Berlin\nclosures:\n"
        '  - id: cleaning\n    rect: [1, 1, 5, 5]\n    windows:\n      - between: "06:00-07:00"\n        days: weekdays\n'
        "        except:\n          dates: [2027-03-29]\n"
        '  - id: night\n    label: Night works\n    rect: [9, 9, 12, 12]\n    windows:\n      - cron: "0 22 * * 5"\n        duration: 5h\n'
    )
    span = ["--from", "2027-03-22T00:00", "--to", "2027-04-05T00:00"]  # across the spring change
    assert main(["timeline", str(tmp_path / "s.yaml"), *span, "--format", "ics", "-o", str(tmp_path / "c.ics")]) == 0
    capsys.readouterr()
    assert main(["timeline", str(tmp_path / "s.yaml"), *span, "--json"]) == 0
    intervals = json.loads(capsys.readouterr().out)["intervals"]
    expected = set()
    for closure in ("cleaning", "night"):  # each closure's runs of intervals, from the timeline
        run = None
        for iv in intervals:
            if closure in iv["active"]:
                run = (run[0] if run else iv["start"], iv["end"])
            elif run:
                expected.add((closure, datetime.fromisoformat(run[0]), datetime.fromisoformat(run[1])))
                run = None
        if run:
            expected.add((closure, datetime.fromisoformat(run[0]), datetime.fromisoformat(run[1])))
    calendar = Calendar.from_ical((tmp_path / "c.ics").read_bytes())
    got = {(str(e["uid"]).split("-2027")[0], e.decoded("dtstart"), e.decoded("dtend")) for e in calendar.walk("VEVENT")}
    assert got == expected and len(got) == 9 + 2  # 10 weekdays less the excepted Monday, two Friday nights
    assert all(str(e["summary"]).startswith("Closed to robots") for e in calendar.walk("VEVENT"))


def test_a_minutely_cron_with_an_exception_checks_without_walking_a_year_of_starts():
    """The all-excepted warning asks for the next occurrence, not the year's: a minutely cron
    (525,600 starts a year, past the limit a question may walk) with a day off is fine."""
    schedule, _, problems = _check(
        '      - cron: "* * * * *"\n        duration: 1m\n        except:\n          dates: [2026-12-25]\n',
        now=datetime(2026, 12, 1, tzinfo=ZoneInfo("UTC")),
    )
    assert [p.message for p in problems] == [] and schedule is not None


@pytest.mark.parametrize(
    "text",
    ["JP", "DE-BY, US-CA", "2026-12-25", "JP, 2026-12-25, 2026-12-28..2027-01-03", "2027-01-01..2027-01-02"],
)
def test_the_dialogs_line_of_exceptions_reads_back_as_written(text):
    from tvo_core.schedules.exceptions import exceptions_text, parse_exceptions

    parsed = parse_exceptions(text)
    assert parsed is not None and exceptions_text(parsed) == text
    assert parse_exceptions(exceptions_text(parsed)) == parsed


@pytest.mark.parametrize(
    ("text", "said"),
    [
        ("XX", "no public holidays are known for country XX"),
        ("JP, 2026-13-01", "'2026-13-01' is not a date"),
        ("2027-01-03..2026-12-28", "ends before it starts"),
        ("DE-ZZ", "DE has no region ZZ"),
        ("2000-01-01..2020-01-01", "cover 7,306 days, more than 3,660 (ten years)"),
    ],
)
def test_the_dialogs_line_of_exceptions_names_what_is_wrong(text, said):
    from tvo_core.errors import TimeFormatError
    from tvo_core.schedules.exceptions import parse_exceptions

    with pytest.raises(TimeFormatError, match=re.escape(said)):
        parse_exceptions(text)
    assert parse_exceptions(" , ") is None

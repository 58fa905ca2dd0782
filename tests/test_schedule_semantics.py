"""When windows apply: [start, end), DST days, midnight, leap days, overlaps and boundaries."""

from __future__ import annotations

from datetime import datetime, timedelta

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tvo_core.maps.geometry import Rect
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.timeparse import UTC, parse_clock, parse_duration, parse_instant, zone
from tvo_core.schedules.windows import AlwaysWindow, BetweenWindow, CronWindow, OneOffWindow

from .helpers import fuzz_examples

NY = zone("America/New_York")
BERLIN = zone("Europe/Berlin")
TOKYO = zone("Asia/Tokyo")
R = Rect(0, 0, 1, 1)


def closure(*windows, enabled=True):
    return Closure("c", R, windows=tuple(windows), enabled=enabled)


def at(tz, *fields, fold=0):
    return datetime(*fields, tzinfo=tz, fold=fold)


def between(text, days="*"):
    a, b = text.split("-")
    return BetweenWindow(parse_clock(a), parse_clock(b), days)


def test_occurrence_is_half_open():
    c = closure(between("11:30-13:30"))
    assert not c.active_at(at(TOKYO, 2026, 12, 14, 11, 29, 59), TOKYO)
    assert c.active_at(at(TOKYO, 2026, 12, 14, 11, 30), TOKYO)
    assert c.active_at(at(TOKYO, 2026, 12, 14, 13, 29, 59), TOKYO)
    assert not c.active_at(at(TOKYO, 2026, 12, 14, 13, 30), TOKYO)


def test_cron_with_duration_and_weekdays():
    c = closure(CronWindow("30 11 * * 1-5", parse_duration("2h")))
    assert c.active_at(at(BERLIN, 2026, 12, 14, 12, 0), BERLIN)  # Monday
    assert not c.active_at(at(BERLIN, 2026, 12, 13, 12, 0), BERLIN)  # Sunday
    occ = c.occurrences(at(BERLIN, 2026, 12, 14), at(BERLIN, 2026, 12, 21), BERLIN)
    assert len(occ) == 5
    assert all(e - s == timedelta(hours=2) for s, e in occ)


def test_midnight_crossing():
    c = closure(between("22:00-02:00"))
    assert c.active_at(at(TOKYO, 2026, 12, 14, 23, 0), TOKYO)
    assert c.active_at(at(TOKYO, 2026, 12, 15, 1, 59), TOKYO)
    assert not c.active_at(at(TOKYO, 2026, 12, 15, 2, 0), TOKYO)
    assert not c.active_at(at(TOKYO, 2026, 12, 15, 21, 59), TOKYO)


def test_days_apply_to_the_start_of_a_midnight_window():
    c = closure(between("22:00-02:00", "fri"))
    assert c.active_at(at(TOKYO, 2026, 12, 19, 1, 0), TOKYO)  # Saturday 01:00, from Friday night
    assert not c.active_at(at(TOKYO, 2026, 12, 20, 1, 0), TOKYO)


@pytest.mark.parametrize("tz, day", [(NY, (2026, 3, 8)), (BERLIN, (2026, 3, 29))])
def test_spring_forward_cron_start_moves_to_first_valid_minute(tz, day):
    window = CronWindow("30 2 * * *", parse_duration("1h"))
    ((start, end),) = window.occurrences(at(tz, *day), at(tz, *day) + timedelta(hours=20), tz)
    assert start.astimezone(tz).replace(tzinfo=None) == datetime(*day, 3, 0)
    assert end - start == timedelta(hours=1)  # a duration is elapsed time


@pytest.mark.parametrize("tz, day", [(NY, (2026, 11, 1)), (BERLIN, (2026, 10, 25))])
def test_fall_back_between_ends_at_wall_clock(tz, day):
    # 00:30-03:30 on a fall-back day lasts four hours of elapsed time.
    ((start, end),) = closure(between("00:30-03:30")).occurrences(at(tz, *day), at(tz, *day) + timedelta(hours=23), tz)
    assert end - start == timedelta(hours=4)
    assert end.astimezone(tz).replace(tzinfo=None) == datetime(*day, 3, 30)


@pytest.mark.parametrize("tz, day", [(NY, (2026, 3, 8)), (BERLIN, (2026, 3, 29))])
def test_spring_forward_between_is_an_hour_shorter(tz, day):
    ((start, end),) = closure(between("00:30-03:30")).occurrences(at(tz, *day), at(tz, *day) + timedelta(hours=20), tz)
    assert end - start == timedelta(hours=2)


def test_fall_back_repeated_hour_cron_fires_twice_as_croniter_yields():
    window = CronWindow("30 1 * * *", parse_duration("10m"))
    occ = window.occurrences(at(NY, 2026, 11, 1), at(NY, 2026, 11, 1, 12), NY)
    assert [s.astimezone(UTC).hour for s, _ in occ] == [5, 6]  # 01:30 EDT, then 01:30 EST
    c = closure(window)
    assert c.active_at(at(NY, 2026, 11, 1, 1, 35, fold=1), NY)


def test_leap_day_cron():
    c = closure(CronWindow("0 0 29 2 *", parse_duration("1d")))
    occ = c.occurrences(at(BERLIN, 2026, 1, 1), at(BERLIN, 2033, 1, 1), BERLIN)
    assert [s.astimezone(BERLIN).year for s, _ in occ] == [2028, 2032]
    assert c.active_at(at(BERLIN, 2028, 2, 29, 23, 59), BERLIN)
    assert not c.active_at(at(BERLIN, 2028, 3, 1, 0, 0), BERLIN)


def test_duration_longer_than_period_merges_into_one_occurrence():
    c = closure(CronWindow("0 * * * *", parse_duration("90m")))
    occ = c.occurrences(at(TOKYO, 2026, 12, 14, 0, 0), at(TOKYO, 2026, 12, 14, 6, 0), TOKYO)
    assert len(occ) == 1  # every instant is covered by one start or another
    assert c.active_at(at(TOKYO, 2026, 12, 14, 3, 59), TOKYO)


def test_overlapping_windows_union():
    c = closure(between("09:00-11:00"), between("10:00-12:00"))
    ((start, end),) = c.occurrences(at(TOKYO, 2026, 12, 14), at(TOKYO, 2026, 12, 15), TOKYO)
    assert (start.astimezone(TOKYO).hour, end.astimezone(TOKYO).hour) == (9, 12)


def test_one_off_and_always_and_disabled():
    start = parse_instant("2026-12-14T09:00", TOKYO)
    one = closure(OneOffWindow(start, start + timedelta(minutes=20)))
    assert one.active_at(start, TOKYO)
    assert not one.active_at(start + timedelta(minutes=20), TOKYO)
    assert closure(AlwaysWindow()).active_at(start, TOKYO)
    assert not closure(AlwaysWindow(), enabled=False).active_at(start, TOKYO)
    assert not closure().active_at(start, TOKYO)  # no windows: never


def test_naive_instants_are_in_the_schedule_zone_offsets_are_kept():
    assert parse_instant("2026-12-14T09:00", TOKYO).utcoffset() == timedelta(hours=9)
    given = parse_instant("2026-12-14T09:00+01:00", TOKYO)
    assert given.utcoffset() == timedelta(hours=1)
    assert parse_instant("2026-12-14T00:00Z", TOKYO).utcoffset() == timedelta(0)
    # A naive time in the skipped hour moves to the first valid minute after it.
    assert parse_instant("2026-03-08T02:30", NY).replace(tzinfo=None) == datetime(2026, 3, 8, 3, 0)


def test_a_one_off_duration_is_elapsed_time_across_dst(tmp_path):
    """90 minutes from 01:30 on a spring-forward night are 90 real minutes (ending at 04:00 local),
    and 30 minutes from the first 01:30 of a fall-back night are 30 (ending at the first 02:00)."""
    from tvo_core.schedules.checking import load_schedule

    for start, duration, minutes in (("2026-03-08T01:30", "90m", 90), ("2026-11-01T01:30", "30m", 30)):
        path = tmp_path / "dst.yaml"
        path.write_text(
            "version: 1\ntimezone: America/New_York\nclosures:\n  - id: a\n    rect: [0, 0, 1, 1]\n"
            f"    windows:\n      - start: {start}\n        duration: {duration}\n"
        )
        window = load_schedule(path).closure("a").windows[0]
        assert (window.end - window.start).total_seconds() == minutes * 60
        assert (window.end.astimezone(UTC) - window.start.astimezone(UTC)).total_seconds() == minutes * 60


def test_lord_howe_half_hour_shifts_the_answer_at_an_instant_agrees_with_the_timeline():
    """Australia/Lord_Howe moves its clocks by 30 minutes: ``active_at`` (what ``--at`` asks) and
    the timeline agree at every minute of both transition nights (local midnight to 05:00, where
    the clocks move and every window opens and closes) and every ten minutes of the rest of the
    day."""
    from tvo_core.schedules.timeline import timeline

    tz = zone("Australia/Lord_Howe")
    windows = (
        BetweenWindow(parse_clock("01:00"), parse_clock("03:00")),
        BetweenWindow(parse_clock("02:10"), parse_clock("02:40")),
        CronWindow("15 1 * * *", timedelta(hours=1)),
        CronWindow("45 2 * * *", timedelta(minutes=30)),
    )
    for day in ("2026-04-04", "2026-10-03"):
        t0 = parse_instant(day + "T12:00", tz).astimezone(UTC)
        for window in windows:
            closure = Closure("a", Rect(0, 0, 1, 1), windows=(window,))
            segments = timeline([closure], t0, t0 + timedelta(days=1), tz)
            for minute in range(24 * 60):
                at = t0 + timedelta(minutes=minute)
                if minute % 10 and at.astimezone(tz).hour >= 5:
                    continue
                segment = next(s for s in segments if s.start <= at < s.end)
                assert ("a" in segment.active) == closure.active_at(at, tz), (day, window.describe(tz), at)


CRON_ZONES = ["UTC", "Asia/Tokyo", "Europe/Berlin", "America/New_York", "Australia/Lord_Howe", "America/Santiago"]


@settings(max_examples=fuzz_examples(60), deadline=None)
@given(
    minutes=st.lists(st.integers(0, 59), min_size=1, max_size=3, unique=True),
    hours=st.one_of(st.just("*"), st.lists(st.integers(0, 23), min_size=1, max_size=4, unique=True)),
    days=st.one_of(st.just("*"), st.lists(st.integers(0, 6), min_size=1, max_size=5, unique=True)),
    extra=st.sampled_from(["", "1", "1-15"]),
    zone_name=st.sampled_from(CRON_ZONES),
    start_day=st.integers(0, 364),
    span_days=st.integers(1, 60),
    offset_s=st.integers(0, 1439).map(lambda m: 60 * m),  # whole minutes: starts fall on the seams
)
def test_cron_starts_copied_by_period_are_the_ones_croniter_walks(
    minutes, hours, days, extra, zone_name, start_day, span_days, offset_s
):
    """Weekly and daily expressions are asked of croniter for one period and copied while the
    zone keeps its offset; over spans across DST changes (30-minute ones too) and with calendar
    fields (which are never copied) the starts are exactly croniter's own walk."""
    from tvo_core.schedules.windows import _cron_starts, _croniter_starts

    text = lambda v: "*" if v == "*" else ",".join(map(str, v))  # noqa: E731
    expr = f"{text(minutes)} {text(hours)} {extra or '*'} * {text(days)}"
    tz = zone(zone_name)
    after = datetime(2026, 1, 1, tzinfo=UTC) + timedelta(days=start_day, seconds=offset_s)
    before = after + timedelta(days=span_days)
    assert list(_cron_starts(expr, after, before, tz)) == list(_croniter_starts(expr, after, before, tz))


@pytest.mark.parametrize("zone_name", ["Europe/Berlin", "America/New_York", "Australia/Lord_Howe"])
def test_hourly_starts_across_both_dst_changes_of_a_year_match_croniter(zone_name):
    """Starts on the hour, from an hour: every seam between copied and walked stretches is a start."""
    from tvo_core.schedules.windows import _cron_starts, _croniter_starts

    tz = zone(zone_name)
    after, before = datetime(2026, 1, 1, tzinfo=UTC), datetime(2027, 1, 1, tzinfo=UTC)
    for expr in ("0 * * * *", "0 */6 * * 1-5", "30 2 * * *"):
        assert list(_cron_starts(expr, after, before, tz)) == list(_croniter_starts(expr, after, before, tz))


def test_24_00_is_the_midnight_that_ends_the_day():
    from datetime import datetime, timedelta

    from tvo_core.cli.options import span
    from tvo_core.schedules.timeparse import parse_when, zone

    tz = zone("Asia/Tokyo")
    now = datetime(2026, 12, 14, 10, 0, tzinfo=tz)
    assert parse_when("24:00", tz, now) == datetime(2026, 12, 15, 0, 0, tzinfo=tz)
    assert parse_when("00:00", tz, now) == datetime(2026, 12, 14, 0, 0, tzinfo=tz)
    t0, t1 = span("22:00", "24:00", tz, now)
    assert t1 - t0 == timedelta(hours=2)

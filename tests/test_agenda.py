"""The agenda, day by day: days are the zone's midnights (25 hours when the clocks go back), a
closure across midnight is on both days, exceptions and disabled closures are honoured, and the
days put together are the timeline."""

from __future__ import annotations

import json
from datetime import date, datetime, time

import numpy as np
import pytest

from tvo_core.maps.geometry import Rect
from tvo_core.schedules.agenda import agenda, agenda_lines
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.exceptions import parse_exceptions
from tvo_core.schedules.timeline import timeline
from tvo_core.schedules.timeparse import zone
from tvo_core.schedules.windows import AlwaysWindow, BetweenWindow, merge_intervals

from .helpers import run_tvo
from .references import T0, TZ, random_closures

BERLIN = zone("Europe/Berlin")
BOX = Rect(0, 0, 4, 4)


def test_a_night_window_is_on_both_days_and_the_night_the_clocks_go_back_is_25_hours():
    night = Closure("night", BOX, "Night cleaning", (BetweenWindow(time(22), time(6), "*"),))
    days = agenda([night], date(2026, 10, 24), 2, BERLIN)  # clocks go back at 03:00 on the 25th
    assert [d.end.timestamp() - d.start.timestamp() for d in days] == [24 * 3600, 25 * 3600]
    saturday, sunday = days
    assert [(e.start.hour, e.end.hour, e.from_day_before, e.into_next_day) for e in saturday.entries] == [
        (0, 6, True, False),
        (22, 0, False, True),
    ]
    assert [(e.start.hour, e.end.hour, e.from_day_before, e.into_next_day) for e in sunday.entries] == [
        (0, 6, True, False),
        (22, 0, False, True),
    ]
    first = sunday.entries[0]
    assert first.end.timestamp() - first.start.timestamp() == 7 * 3600, "06:00 is 7 hours after midnight"
    lines = agenda_lines(days)
    assert lines[:3] == [
        "Sat 24 Oct 2026",
        "  until 06:00, from the day before Night cleaning (night)",
        "  from 22:00 on into the next day Night cleaning (night)",
    ]


def test_exceptions_disabled_closures_and_always_windows():
    lunch = Closure("lunch", BOX, "", (BetweenWindow(time(11, 30), time(13, 30), "mon-fri", parse_exceptions("US")),))
    off = Closure("off", BOX, "Switched off", (AlwaysWindow(),), enabled=False)
    works = Closure("works", BOX, "Lift works", (AlwaysWindow(),))
    days = agenda([lunch, off, works], date(2026, 12, 24), 3, TZ)
    assert [[e.closure_id for e in d.entries] for d in days] == [["works", "lunch"], ["works"], ["works"]]
    assert agenda_lines(days)[1:3] == ["  all day      Lift works (works)", "  11:30-13:30  lunch (lunch)"]
    assert agenda_lines(agenda([lunch], date(2026, 12, 26), 1, TZ))[1] == "  nothing closes"
    with pytest.raises(ValueError, match="1 to 366 days"):
        agenda([lunch], date(2026, 12, 26), 0, TZ)


def test_the_days_put_together_are_the_timeline():
    closures = random_closures(16, np.random.default_rng(3))
    days = agenda(closures, T0.date(), 7, TZ)
    t1 = days[-1].end
    for closure in closures:
        joined = merge_intervals([(e.start, e.end) for d in days for e in d.entries if e.closure_id == closure.id])
        segments = [(s.start, s.end) for s in timeline(closures, T0, t1, TZ) if closure.id in s.active]
        assert joined == merge_intervals(segments), closure.id


def test_tvo_agenda_prints_a_week_and_json(tmp_path):
    from tvo_core.data import SCHEDULES

    out = run_tvo("agenda", str(SCHEDULES / "lunch.yaml"), "--from", "2026-12-14T09:00")
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[1] == "Mon 14 Dec 2026" and lines[2].startswith("  11:30-13:30  Cafeteria passage")
    assert sum(1 for line in lines if line.startswith("  11:30-13:30")) == 7
    data = json.loads(run_tvo("agenda", str(SCHEDULES / "lunch.yaml"), "--from", "2026-12-14", "--json").stdout)
    first = data["days"][0]
    assert data["timezone"] == "Asia/Tokyo" and len(data["days"]) == 7 and first["date"] == "2026-12-14"
    assert first["closures"][0]["start"] == datetime(2026, 12, 14, 11, 30, tzinfo=TZ).isoformat()
    bad = run_tvo("agenda", str(SCHEDULES / "lunch.yaml"), "--days", "a week")
    assert bad.returncode == 2 and "--days a week: give a whole number of days from 1 to 366" in bad.stderr

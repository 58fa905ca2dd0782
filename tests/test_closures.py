"""The engine: merging closures onto the map without touching it, the timeline, blame."""

from __future__ import annotations

from datetime import datetime

import numpy as np
import pytest

from tvo_core.errors import NoPathError
from tvo_core.maps.geometry import Rect
from tvo_core.planning.with_closures import closed, plan_at
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.timeline import active, next_change, timeline
from tvo_core.schedules.timeparse import parse_clock, zone
from tvo_core.schedules.windows import AlwaysWindow, BetweenWindow, OneOffWindow

from .helpers import blocked_from

TZ = zone("Asia/Tokyo")


def t(h, m=0, day=14):
    return datetime(2026, 12, day, h, m, tzinfo=TZ)


def daily(cid, rect, span):
    a, b = span.split("-")
    return Closure(cid, rect, windows=(BetweenWindow(parse_clock(a), parse_clock(b)),))


def test_lifting_a_closure_never_erases_a_wall_under_it():
    base = blocked_from("""
    ......
    ..##..
    ......
    """)
    before = base.copy()
    wall_closure = Closure("over-wall", Rect(1, 0, 5, 3), windows=(AlwaysWindow(),))
    merged = closed(base, [wall_closure])
    assert merged[0:3, 1:5].all()
    lifted = closed(base, [])
    assert np.array_equal(lifted, before), "the wall is still there once the closure is lifted"
    assert np.array_equal(base, before), "the base map is never written to"


def test_lifting_one_of_two_overlapping_closures_keeps_the_other():
    base = np.zeros((4, 8), bool)
    a = Closure("a", Rect(0, 0, 5, 4), windows=(AlwaysWindow(),))
    b = Closure("b", Rect(3, 0, 8, 4), windows=(AlwaysWindow(),))
    both = closed(base, [a, b])
    assert both.all()
    only_b = closed(base, [b])  # lift a: the overlap [3, 5) stays closed because b covers it
    assert not only_b[:, 0:3].any() and only_b[:, 3:8].all()
    only_a = closed(base, [a])
    assert only_a[:, 0:5].all() and not only_a[:, 5:8].any()
    assert not base.any()  # the base map is never written to


def test_rect_is_top_left_inclusive_bottom_right_exclusive():
    base = np.zeros((400, 100), bool)
    paper = Closure("paper", Rect(15, 328, 75, 345), windows=(AlwaysWindow(),))
    merged = closed(base, [paper])
    assert merged.sum() == 60 * 17
    assert merged[328, 15] and merged[344, 74] and not merged[345, 74] and not merged[344, 75]


def test_timeline_is_contiguous_and_merges_equal_sets():
    closures = [daily("lunch", Rect(0, 0, 1, 1), "11:30-13:30"), daily("noon", Rect(0, 0, 1, 1), "12:00-12:30")]
    segments = timeline(closures, t(0), t(0, day=15), TZ)
    assert segments[0].start == t(0) and segments[-1].end == t(0, day=15)
    for left, right in zip(segments, segments[1:]):
        assert left.end == right.start and left.active != right.active
    assert [(s.start.astimezone(TZ).strftime("%H:%M"), s.active) for s in segments] == [
        ("00:00", ()),
        ("11:30", ("lunch",)),
        ("12:00", ("lunch", "noon")),
        ("12:30", ("lunch",)),
        ("13:30", ()),
    ]


def test_next_change_and_active_on_boundaries():
    lunch = [daily("lunch", Rect(0, 0, 1, 1), "11:30-13:30")]
    assert next_change(lunch, t(9), TZ) == t(11, 30)
    assert next_change(lunch, t(11, 30), TZ) == t(13, 30)
    assert next_change(lunch, t(13, 30), TZ) == t(11, 30, day=15)
    assert [c.id for c in active(lunch, t(11, 30), TZ)] == ["lunch"]
    assert active(lunch, t(13, 30), TZ) == ()
    assert next_change([Closure("x", Rect(0, 0, 1, 1), windows=(AlwaysWindow(),))], t(9), TZ) is None


def test_plan_at_routes_around_active_closures_only():
    rows = """
    ..........
    .########.
    ..........
    """
    base = blocked_from(rows)
    left = Closure("left", Rect(0, 0, 1, 3), windows=(OneOffWindow(t(9), t(9, 20)),))
    at_905 = plan_at(base, [left], t(9, 5), (1, 2), (1, 0), TZ)
    at_925 = plan_at(base, [left], t(9, 25), (1, 2), (1, 0), TZ)
    assert at_905.active == ("left",) and at_925.active == ()
    assert at_925.path.length == 4
    assert at_905.path.length > 10  # round by the right-hand side


def test_plan_at_names_the_closure_covering_an_end_and_the_one_to_lift():
    rows = """
    ..........
    .########.
    ..........
    """
    base = blocked_from(rows)
    left = Closure("left", Rect(0, 0, 1, 3), label="Left passage", windows=(AlwaysWindow(),))
    right = Closure("right", Rect(9, 0, 10, 3), windows=(AlwaysWindow(),))
    with pytest.raises(NoPathError, match=r"start \(0, 2\) is inside active closure 'left' \(Left passage\)"):
        plan_at(base, [left], t(9), (0, 2), (4, 0), TZ)
    with pytest.raises(NoPathError) as info:
        plan_at(base, [left, right], t(9), (3, 2), (3, 0), TZ)
    assert "any one of closures 'left', 'right' would restore one" in str(info.value)
    assert info.value.blocking == ("left", "right")

"""The console's editing model, driven directly: no Textual, no pilot.

Also the keymap's own rules: every key has an id, and the help screen files each one in a group.
"""

from __future__ import annotations

import subprocess
import sys
from datetime import UTC, datetime

from tvo_core.data import SCHEDULES
from tvo_core.maps.geometry import Rect
from tvo_core.schedules.checking import load_schedule
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.document import ScheduleDocument
from tvo_core.schedules.timeparse import parse_clock, zone
from tvo_core.schedules.windows import AlwaysWindow, BetweenWindow, OneOffWindow
from tvo_tui.clock import SimClock
from tvo_tui.editing import EditSession

from .console_helpers import site_copy

TOKYO = zone("Asia/Tokyo")


def session_at(tmp_path, hour: int) -> EditSession:
    doc = ScheduleDocument.open(site_copy(tmp_path))
    return EditSession(doc, SimClock(datetime(2026, 12, 14, hour, tzinfo=TOKYO)))


def test_the_model_imports_no_textual():
    code = "import sys, tvo_tui.editing, tvo_tui.formatting; print(any(m.startswith('textual') for m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_route_ends_come_from_the_places_and_the_active_set_from_the_clock(tmp_path):
    session = session_at(tmp_path, 12)
    assert session.start == (499, 82) and session.goal == (760, 1255)
    assert session.active_ids == ("cafeteria",)
    assert [c.id for c in session.active_closures()] == ["cafeteria"]


def test_edits_are_dirty_and_undo_walks_back_to_clean(tmp_path):
    session = session_at(tmp_path, 12)
    assert not session.dirty
    added = Closure("spill", Rect(10, 10, 20, 20), "Spill", (AlwaysWindow(),))
    session.put(added)
    assert session.dirty and session.selected == "spill" and "spill" in session.active_ids
    session.toggle_enabled("spill")
    assert session.closure("spill").enabled is False and "spill" not in session.active_ids
    session.reshape("spill", Rect(0, 0, 5, 5))
    assert session.closure("spill").shape == Rect(0, 0, 5, 5)
    generation = session.generation
    assert session.undo() and session.closure("spill").shape == Rect(10, 10, 20, 20)
    assert session.generation > generation, "an undo invalidates cached plans too"
    assert session.undo() and session.closure("spill").enabled
    assert session.undo() and session.closure("spill") is None
    assert not session.dirty and not session.undo()


def test_a_deleted_closure_comes_back_selected(tmp_path):
    session = session_at(tmp_path, 12)
    session.remove("cafeteria")
    assert session.selected is None and session.active_ids == ()
    session.undo()
    assert session.selected == "cafeteria" and session.active_ids == ("cafeteria",)


def test_saving_marks_clean_and_round_trips_the_edit(tmp_path):
    session = session_at(tmp_path, 9)
    window = BetweenWindow(parse_clock("08:00"), parse_clock("10:00"), "sat,sun")
    session.put(Closure("weekend", Rect(100, 100, 120, 130), "Weekend works", (window,)))
    path = session.doc.save()
    session.mark_saved()
    assert not session.dirty
    again = load_schedule(path)
    assert again.closure("weekend").windows == (window,)
    assert again.closure("cafeteria") == session.closure("cafeteria")


def test_moving_the_clock_says_what_opened_and_closed(tmp_path):
    session = session_at(tmp_path, 11)
    assert not session.time_moved()
    session.clock.now = datetime(2026, 12, 14, 12, tzinfo=TOKYO)
    change = session.time_moved()
    assert change.opened == ("cafeteria",) and change.closed == ()
    session.clock.now = datetime(2026, 12, 14, 14, tzinfo=TOKYO)
    assert session.time_moved().closed == ("cafeteria",)


def test_selection_follows_the_cursor_and_cycles(tmp_path):
    session = session_at(tmp_path, 12)
    assert session.select_under((586, 1187)) and session.selected == "cafeteria"
    assert not session.select_under((586, 1187)), "already selected: no change"
    assert not session.select_under((5, 5)) and session.selected == "cafeteria"
    session.put(Closure("b", Rect(0, 0, 3, 3)))
    assert session.select_next().id == "cafeteria" and session.select_next().id == "b"


def test_snapping_to_a_named_place(tmp_path):
    session = session_at(tmp_path, 12)
    assert session.snap((502, 80), reach=5) == ((499, 82), "S")
    assert session.snap((530, 80), reach=5) == ((530, 80), None)


def test_every_key_has_an_id_and_a_help_group():
    from tvo_tui import keys

    bindings = [*keys.MAP, *keys.CONSOLE]
    assert all(b.id for b in bindings)
    assert len({b.id for b in bindings}) == len(bindings), "ids are unique"
    names = [n for _, group in keys.GROUPS for n in group]
    ungrouped = [b.id for b in bindings if not any(b.id == n or b.id.startswith(n + "_") for n in names)]
    assert ungrouped == []


def test_the_shipped_demo_is_never_the_file_a_session_saves_to():
    doc = ScheduleDocument.open(SCHEDULES / "lunch.yaml")
    session = EditSession(doc, SimClock(datetime(2026, 12, 14, 12, tzinfo=TOKYO)), demo=True)
    assert session.demo  # the console asks where to save a copy; mark_saved clears it
    session.mark_saved()
    assert not session.demo


def test_the_presenter_says_what_the_widgets_show(tmp_path):
    """Rows, lanes, status and news from the session alone: no Textual."""
    from datetime import timedelta

    from tvo_tui.editing import Change
    from tvo_tui.presenting import LIST_ROWS, change_news, closure_rows, day_lanes, mode_text, status_line

    session = session_at(tmp_path, 12)
    rows, hidden, title = closure_rows(session, session.clock.now)
    assert [(r.id, r.state, r.when) for r in rows] == [("cafeteria", "active", "closed until 13:30")]
    assert hidden == (0, 0) and title == "Closures · lunch.yaml"
    for i in range(60):
        session.put(Closure(f"x{i}", Rect(i, 0, i + 1, 1), windows=(AlwaysWindow(),)))
    session.select("x30")
    rows, hidden, _ = closure_rows(session, session.clock.now)
    assert len(rows) == LIST_ROWS and "x30" in [r.id for r in rows] and sum(hidden) == 61 - LIST_ROWS
    # A one-off is said in the schedule's zone, as the file wrote it and as "closes ..." says it.
    night = datetime(2026, 12, 20, 22, tzinfo=TOKYO).astimezone(UTC)  # as a file is read
    session.put(Closure("wax", Rect(0, 5, 2, 7), windows=(OneOffWindow(night, night + timedelta(hours=6)),)))
    wax = next(r for r in closure_rows(session, session.clock.now)[0] if r.id == "wax")
    assert wax.window == "once 2026-12-20 22:00 for 6h" and "22:00" in wax.when
    start = session.day_start(session.clock.now)
    lane = day_lanes(session, start, start + timedelta(hours=24))[0]
    assert lane.name == "cafeteria" and lane.spans == ((1.5 / 24, 3.5 / 24),)  # 11:30-13:30 from 10:00
    assert (
        mode_text(session, Rect(0, 0, 3, 2), None, False, 0.5)
        == "DRAW rect [0, 0, 3, 2] (3 x 2 px, 1.50 x 1.00 m, 1.50 m²)"
    )
    assert mode_text(session, None, None, False, 0.5, preparing=True).startswith("ROBOT setting off: preparing")
    import numpy as np

    from tvo_core.robot.simulate import Frame

    frame = Frame(3.0, session.clock.now, 1.0, 1.0, 0.0, 0.7, "driving", (), np.zeros((0, 2)), 2.0)
    session.clock.running = True
    assert mode_text(session, None, frame, True, 0.5) == "ROBOT driving 0.70 m/s"
    session.clock.running = False
    assert mode_text(session, None, frame, True, 0.5) == "ROBOT paused (driving at 0.70 m/s when the clock stopped)"
    status = status_line(session, (1, 2), (0.1, 0.2), "", "2478 px", "TurtleBot")
    assert status.active[0] == "cafeteria" and status.robot == "TurtleBot"
    news = change_news(Change(session.clock.now, ("a",), ("b",)), TOKYO)
    assert [n[:2] for n in news] == [
        ("'a' is closed from 12:00", "Window opened"),
        ("'b' is open again from 12:00", "Window closed"),
    ]


def test_the_robots_events_the_console_announces_are_ones_the_core_emits():
    """A kind the mission never emits ('stuck') once stood where 'timeout' was meant: the robot
    gave up and the console said nothing. Kinds are a Literal now; each announced one is real."""
    import typing

    from tvo_core.robot.simulate import Event, EventKind
    from tvo_tui.presenting import ROBOT_NEWS, ROBOT_WARNINGS, robot_news

    kinds = set(typing.get_args(EventKind))
    assert set(ROBOT_NEWS) <= kinds and set(ROBOT_WARNINGS) <= set(ROBOT_NEWS)

    class Frame:
        events = (Event(10.0, "timeout", "not arrived after 30 min"), Event(11.0, "depart", "from S"))

    assert robot_news([Frame()]) == [("not arrived after 30 min", "Robot: timeout", "warning")]  # type: ignore[list-item]


def test_delete_then_undo_brings_the_closure_back_with_its_comments_byte_for_byte(tmp_path):
    session = session_at(tmp_path, 12)
    before = session.doc.dumps()
    assert b"# the paper's virtual obstacle" in before
    session.remove("cafeteria")
    assert session.undo() == "delete closure 'cafeteria'"
    assert session.doc.dumps() == before
    assert session.redo() == "delete closure 'cafeteria'" and session.closure("cafeteria") is None
    assert session.undo() and session.doc.dumps() == before


def test_naming_a_place_is_undone_and_redone(tmp_path):
    session = session_at(tmp_path, 12)
    before = session.doc.dumps()
    session.put_place("Dock", (300, 300))
    assert session.places["Dock"] == (300, 300) and session.dirty
    assert session.undo() == "name place Dock"
    assert "Dock" not in session.places and not session.dirty and session.doc.dumps() == before
    assert session.redo() == "name place Dock" and session.places["Dock"] == (300, 300)
    session.rename_place("Dock", "Bay")
    session.remove_place("Bay")
    assert [session.undo(), session.undo(), session.undo()] == [
        "remove place Bay",
        "rename place Dock to Bay",
        "name place Dock",
    ]
    assert session.undo() is None and session.doc.dumps() == before


def test_a_new_edit_after_undo_forgets_what_was_undone(tmp_path):
    session = session_at(tmp_path, 12)
    session.toggle_enabled("cafeteria")
    session.undo()
    session.put_place("Dock", (300, 300))
    assert session.redo() is None and session.closure("cafeteria").enabled


def test_unsaved_changes_count_from_the_last_save(tmp_path):
    session = session_at(tmp_path, 12)
    for _ in range(3):
        session.toggle_enabled("cafeteria")
    session.doc.save()
    session.mark_saved()
    assert session.unsaved_changes == 0
    session.toggle_enabled("cafeteria")
    assert session.unsaved_changes == 1, "c x x x ctrl+s x: one change since the save, not four"
    session.toggle_enabled("cafeteria")
    assert not session.dirty and session.unsaved_changes == 0, "back as saved"
    session.put_place("Dock", (300, 300))
    assert session.unsaved_changes == 3
    for _ in range(4):
        session.undo()
    assert session.unsaved_changes == 1, "undone past the save: the edit before it"


def test_an_always_closure_is_closed_until_removed_and_counts_are_spelled_right():
    from tvo_core.maps.polygon import Polygon
    from tvo_tui.formatting import shape_text, when_text

    now = datetime(2026, 12, 21, 15, 56, tzinfo=TOKYO)
    always = Closure("works", Rect(0, 0, 4, 4), "", (AlwaysWindow(),))
    assert when_text(always, now, TOKYO) == "closed until removed"
    assert shape_text(Polygon(((0, 0), (4, 0), (0, 4))), 0.05).startswith("polygon of 3 vertices")


def test_the_status_bar_gives_way_least_important_first():
    from tvo_tui.status_words import status_pieces
    from tvo_tui.views import Status

    def said(status: Status, width: int) -> str:
        return "".join(text for text, _ in status_pieces(status, width))

    noon = datetime(2026, 12, 14, 12, 0, tzinfo=TOKYO)
    selected = Status(
        (576, 1161), (23.8, 4.3), noon, "paused 1x", ("cafeteria",),
        "SELECTED cafeteria: rect [576, 1161, 596, 1214] (20 x 53 px, 1.00 x 2.65 m, 2.65 m²)",
        "2451 px (122.6 m), +20.3 %", "TurtleBot r 0.187 m",
    )  # fmt: skip
    at_120 = said(selected, 120)
    assert len(at_120) <= 120 and "2451 px (122.6 m), +20.3 %" in at_120 and "576,1161" in at_120
    assert at_120.startswith(" SELECTED cafeteria ") and "closed: cafeteria" in at_120
    wide = said(selected, 250)
    assert "TurtleBot r 0.187 m" in wide and "x 576 y 1161 px · 23.80 m, 4.30 m" in wide and "(20 x 53 px" in wide
    narrow = said(selected, 60)
    assert len(narrow) <= 60 and "SELECTED cafeteria" in narrow and "2451 px" in narrow and "576,1161" in narrow
    blocked = Status(
        (3, 4), (0.1, 0.2), noon, "paused 1x", ("cafeteria",), "",
        "no route: the goal (760, 1255) is inside active closure 'cafeteria'", "TurtleBot r 0.187 m",
    )  # fmt: skip
    assert "no route: the goal (760, 1255) is inside active closure 'cafeteria'" in said(blocked, 120)


def test_the_routes_ends_are_kept_with_the_schedule_as_places_s_and_g(tmp_path):
    session = session_at(tmp_path, 12)
    assert session.start == (499, 82)
    session.set_end("start", (152, 1187))
    assert session.start == (152, 1187) and session.places["S"] == (152, 1187) and session.dirty
    session.set_end("goal", (300, 300))
    path = session.doc.save()
    assert load_schedule(path).places["G"] == (300, 300)
    assert session.undo() == "put the route's goal (G) at 300, 300" and session.goal == (760, 1255)

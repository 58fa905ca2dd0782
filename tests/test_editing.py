"""The console's editing model, driven directly: no Textual, no pilot.

Also the keymap's own rules: every key has an id, and the help screen files each one in a group.
"""

from __future__ import annotations

import subprocess
import sys
from datetime import datetime

from tvo_core.data import SCHEDULES
from tvo_core.maps.geometry import Rect
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.schedule_file import ScheduleDocument, load_schedule
from tvo_core.schedules.timeparse import parse_clock, zone
from tvo_core.schedules.windows import AlwaysWindow, BetweenWindow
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
    assert session.closure("spill").rect == Rect(0, 0, 5, 5)
    generation = session.generation
    assert session.undo() and session.closure("spill").rect == Rect(10, 10, 20, 20)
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

"""Calendar windows in the console: the dialog shows a closure's ``ical:`` window as it is, reads
another file or match as typed (a feed in a worker), and saving keeps the window; a schedule
saved in another folder still finds its calendar."""

from __future__ import annotations

import shutil
from pathlib import Path

from textual.widgets import Input, Select, Static

from tvo_core.data import MAPS, SCHEDULES
from tvo_core.schedules.checking import load_schedule
from tvo_core.schedules.document import ScheduleDocument
from tvo_tui.screens.closure_dialog import ClosureDialog

from .console_helpers import demo_app, edit_closure, settle

SIZE = (120, 50)


def cleaning_site(tmp: Path) -> Path:
    """The cleaning-rota schedule, its calendar and its map, copied where a test may write."""
    (tmp / "maps").mkdir(exist_ok=True)
    (tmp / "schedules").mkdir(exist_ok=True)
    for name in ("building.yaml", "building.pgm"):
        shutil.copy(MAPS / name, tmp / "maps" / name)
    for name in ("cleaning.yaml", "cleaning.ics"):
        shutil.copy(SCHEDULES / name, tmp / "schedules" / name)
    return tmp / "schedules" / "cleaning.yaml"


def _preview(dialog: ClosureDialog) -> str:
    return str(dialog.query_one("#preview", Static).render())


async def test_a_calendar_window_is_shown_read_as_typed_and_kept_when_saved(tmp_path):
    schedule = cleaning_site(tmp_path)
    app = demo_app(7, schedule=schedule)  # Monday 14 December, 07:00
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        dialog = await edit_closure(pilot, "east-corridor")
        assert isinstance(dialog, ClosureDialog)
        assert dialog.query_one("#kind", Select).value == "ical"
        assert dialog.query_one("#ical", Input).value == "cleaning.ics"
        assert dialog.query_one("#match", Input).value == "floor"
        assert "Mon 14 Dec 06:30 → Mon 14 Dec 07:30" in _preview(dialog)  # the rota, from the file
        dialog.query_one("#match", Input).value = "waxing"
        await settle(pilot)
        assert "Sat 26 Dec 00:00 → Sun 27 Dec 00:00" in _preview(dialog)  # the last Saturday, all day
        dialog.query_one("#ical", Input).value = "missing.ics"
        await settle(pilot)
        assert "calendar missing.ics: file not found" in _preview(dialog)
        assert dialog.query_one("#ok").disabled
        dialog.query_one("#ical", Input).value = "http://127.0.0.1:9/rota.ics"  # read in a worker
        await settle(pilot)
        assert "cannot fetch it" in _preview(dialog)
        dialog.query_one("#ical", Input).value = "cleaning.ics"
        await settle(pilot)
        await pilot.press("ctrl+s")
        await settle(pilot)
        assert not isinstance(app.screen, ClosureDialog)
        await pilot.press("ctrl+s")
        await settle(pilot)
    text = schedule.read_text()
    assert "- ical: cleaning.ics\n        match: waxing" in text, text
    assert "holidays: JP" in text and "# The cleaning rota kept by the facilities team" in text
    window = load_schedule(schedule).closure("east-corridor").windows[0]
    assert window.match == "waxing" and window.skip is not None


def test_a_schedule_saved_in_another_folder_still_finds_its_calendar(tmp_path):
    schedule = cleaning_site(tmp_path)
    doc = ScheduleDocument.open(schedule)
    elsewhere = tmp_path / "copies" / "deep"
    elsewhere.mkdir(parents=True)
    doc.save(elsewhere / "cleaning.yaml")
    text = (elsewhere / "cleaning.yaml").read_text()
    assert "ical: ../../schedules/cleaning.ics" in text and "map: ../../maps/building.yaml" in text
    saved = load_schedule(elsewhere / "cleaning.yaml")
    assert saved.closure("east-corridor").windows[0].feed.sha256 == doc.schedule.closures[0].windows[0].feed.sha256
    assert doc.schedule.closures[0].windows[0].source == "../../schedules/cleaning.ics"

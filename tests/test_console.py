"""The console driven as an operator drives it, through Textual's pilot."""

from __future__ import annotations

from datetime import date

import numpy as np
import pytest

from tvo_core.data import SCHEDULES
from tvo_core.schedules.checking import load_schedule
from tvo_tui.app import make_app
from tvo_tui.screens.closure_dialog import ClosureDialog
from tvo_tui.screens.help import HelpScreen
from tvo_tui.screens.prompts import AskText, Choose
from tvo_tui.widgets.map_view import MapView
from tvo_tui.widgets.timeline import Timeline

from .console_helpers import FakeWall, at, click, demo_app, drive, edit_closure, set_off, settle, site_copy, until
from .helpers import MAPS_REAL, needs_real_maps

SIZE = (120, 40)


async def test_demo_at_noon_shows_the_detour():
    app = demo_app(12)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        assert screen.session.active_ids == ("cafeteria",)
        assert screen.path is not None and screen.path.length == pytest.approx(
            2478.2, abs=0.1
        )  # the TurtleBot's body, not a point
        assert "+20.7 %" in screen.route_text()


async def test_clock_steps_open_and_close_the_window():
    app = demo_app(11, 0)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        assert screen.session.active_ids == ()
        await pilot.press("right_square_bracket", "right_square_bracket")  # 11:30
        await settle(pilot)
        assert screen.session.active_ids == ("cafeteria",)
        assert screen.path.length > 2400
        await pilot.press(*["right_square_bracket"] * 8)  # 13:30
        await settle(pilot)
        assert screen.session.active_ids == ()
        assert screen.path.length == pytest.approx(2053.9, abs=0.1)


async def test_box_a_closure_attach_a_window_save_and_find_it_in_the_file(tmp_path):
    schedule = site_copy(tmp_path)
    app = demo_app(9, schedule=schedule)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        screen.map_view.move_to((140, 600))  # in the west corridor
        await pilot.press("n")
        await pilot.press("right", "right", "right", "right", "right", "right", "right", "right")
        await pilot.press("down", "down")
        await pilot.press("enter")
        await pilot.pause()
        assert isinstance(app.screen, ClosureDialog)
        await pilot.press(*"Wet floor")
        # Weekdays between 09:00 and 10:00.
        dialog = app.screen
        dialog.query_one("#kind").value = "weekdays"
        await pilot.pause()
        between = dialog.query_one("#between")
        between.value = "09:00-10:00"
        await pilot.pause()
        await pilot.press("ctrl+s")
        await settle(pilot)
        assert not isinstance(app.screen, ClosureDialog)
        assert "wet-floor" in [c.id for c in screen.session.closures]
        assert screen.session.dirty
        assert screen.session.active_ids == ("wet-floor",)  # Monday 09:00
        await pilot.press("ctrl+s")
        await settle(pilot)
        assert not screen.session.dirty
    saved = load_schedule(schedule)
    wet = saved.closure("wet-floor")
    assert wet.label == "Wet floor" and wet.windows[0].days == "mon-fri"
    assert wet.shape.x1 == 140 and wet.shape.y1 == 600 and wet.shape.width > 1
    text = schedule.read_text()
    assert "# Students crowd the cafeteria passage" in text, "the operator's comments survive"
    assert 'between: "09:00-10:00"' in text and "days: weekdays" in text


async def test_the_dialog_excepts_holidays_and_dates_and_the_preview_says_what_it_skips(tmp_path):
    """The window's exceptions in one field: the preview lists the occurrences they skip, with
    why; a region tvo does not know is refused with its name; saved, the file says ``except:``,
    and the dialog opened again shows the field as saved."""
    schedule = site_copy(tmp_path)
    app = demo_app(9, schedule=schedule)  # Mon 14 Dec 2026 09:00, Tokyo
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        dialog = await edit_closure(pilot, "cafeteria")
        assert isinstance(dialog, ClosureDialog) and dialog.query_one("#skip").display
        dialog.query_one("#skip").value = "XX"
        await pilot.pause()
        assert "no public holidays are known for country XX" in str(dialog.query_one("#preview").render())
        assert dialog.query_one("#ok").disabled
        dialog.query_one("#skip").value = "JP, 2026-12-15"
        await pilot.pause()
        preview = str(dialog.query_one("#preview").render())
        assert "Mon 14 Dec 11:30" in preview and "Wed 16 Dec 11:30" in preview
        assert "skipped Tue 15 Dec 11:30: excepted" in preview
        await pilot.press("ctrl+s")
        await settle(pilot)
        assert not isinstance(app.screen, ClosureDialog)
        await pilot.press("ctrl+s")
        await settle(pilot)
        await pilot.press("e")
        await settle(pilot)
        assert app.screen.query_one("#skip").value == "JP, 2026-12-15"
    window = load_schedule(schedule).closure("cafeteria").windows[0]
    assert window.skip.holidays == ("JP",) and window.skip.why(date(2026, 12, 23)) == ""
    assert window.skip.why(date(2027, 1, 1)) == "New Year's Day (JP)"
    assert "except:" in schedule.read_text() and "holidays: JP" in schedule.read_text()


async def test_capital_a_shows_the_weeks_agenda_of_the_closures_as_edited():
    from tvo_tui.screens.agenda import AgendaScreen

    app = demo_app(9)  # Mon 14 Dec 2026
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("A")
        await pilot.pause()
        assert isinstance(app.screen, AgendaScreen)
        shown = str(app.screen.query_one("#agenda-days").render())
        assert shown.count("11:30-13:30  Cafeteria passage, lunch crowd (cafeteria)") == 7
        assert "Mon 14 Dec 2026" in shown and "Sun 20 Dec 2026" in shown
        await pilot.press("escape")
        await pilot.press("c", "x")  # the closure switched off: it closes nothing any day
        await pilot.press("A")
        await pilot.pause()
        assert str(app.screen.query_one("#agenda-days").render()).count("nothing closes") == 7


async def test_undo_restores_a_deleted_closure():
    app = demo_app(12)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        await pilot.press("c")  # select the first closure
        assert screen.session.selected == "cafeteria"
        await pilot.press("d")
        await settle(pilot)
        assert screen.session.closures == () and screen.session.active_ids == ()
        assert screen.path.length == pytest.approx(2053.9, abs=0.1)
        await pilot.press("u")
        await settle(pilot)
        assert [c.id for c in screen.session.closures] == ["cafeteria"]
        assert screen.session.active_ids == ("cafeteria",) and not screen.session.dirty
        await pilot.press("x")  # disable
        await settle(pilot)
        assert screen.session.active_ids == () and screen.session.dirty
        await pilot.press("ctrl+z")
        await settle(pilot)
        assert screen.session.active_ids == ("cafeteria",)


async def test_an_undone_edit_and_a_second_console_on_the_site_search_no_route_again():
    from tvo_tui.widgets import day_forecaster

    def searches() -> int:
        return sum(f.searches for f, _ in day_forecaster._FORECASTERS.values())

    app = demo_app(12)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        detour = screen.path.length
        await pilot.press("c", "d")  # the closure deleted: another schedule, another forecast
        await settle(pilot)
        assert screen.session.closures == ()
        before = searches()
        await pilot.press("u")
        await settle(pilot)
        assert [c.id for c in screen.session.closures] == ["cafeteria"]
        assert searches() == before, "the day as it was before the edit is remembered"
        body = screen.body
    again = demo_app(12)
    async with again.run_test(size=SIZE) as pilot:
        await settle(pilot)
        assert again.main_screen.body is body and again.main_screen.path.length == detour
        assert searches() == before


async def test_a_bad_cron_is_refused_with_a_message():
    app = demo_app(12)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        await pilot.press("n", "right", "right", "enter")
        await pilot.pause()
        dialog = app.screen
        dialog.query_one("#kind").value = "cron"
        await pilot.pause()
        dialog.query_one("#cron").value = "61 * * * *"
        await pilot.pause()
        preview = str(dialog.query_one("#preview").render())
        assert "cron '61 * * * *' is not valid" in preview
        assert dialog.query_one("#ok").disabled
        await pilot.press("ctrl+s")
        await pilot.pause()
        assert app.screen is dialog, "the dialog stays open"
        await pilot.press("escape")
        await pilot.pause()
        assert [c.id for c in screen.session.closures] == ["cafeteria"]


async def test_quitting_with_unsaved_work_asks():
    app = demo_app(12)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("c", "x")
        await settle(pilot)
        await pilot.press("q")
        await pilot.pause()
        assert isinstance(app.screen, Choose)
        await pilot.press("escape")
        await pilot.pause()
        assert app.is_running and not isinstance(app.screen, Choose)
        await pilot.press("q")
        await pilot.pause()
        await click(pilot, "#discard")
        await pilot.pause()
    assert app.return_code == 0


async def test_saving_the_demo_asks_where(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    app = demo_app(12)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("c", "x", "ctrl+s")
        await pilot.pause()
        assert isinstance(app.screen, AskText)
        assert app.screen.query_one("#ask-input").value == str(tmp_path / "lunch.yaml")
        await pilot.press("enter")
        await settle(pilot)
    copy = load_schedule(tmp_path / "lunch.yaml")
    assert copy.closure("cafeteria").enabled is False
    assert copy.map_path.resolve().name == "building.yaml" and copy.map_path.exists()


async def test_a_file_changed_on_disk_is_not_overwritten(tmp_path):
    schedule = site_copy(tmp_path)
    app = demo_app(12, schedule=schedule)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        schedule.write_text(schedule.read_text().replace("Cafeteria passage", "Edited elsewhere"))
        await pilot.press("c", "x", "ctrl+s")
        await pilot.pause()
        assert isinstance(app.screen, Choose)
        await pilot.press("enter")  # the default is Save as…, never Overwrite
        await pilot.pause()
        assert isinstance(app.screen, AskText) and app.screen.query_one("#ask-input").value.endswith("lunch-mine.yaml")
        await pilot.press("escape")
        await pilot.pause()
    assert "Edited elsewhere" in schedule.read_text()


async def test_start_goal_zoom_and_help():
    app = demo_app(11)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        view = app.screen.query_one(MapView)
        fit = view.scale
        levels = screen.map_view.zoom_levels()
        assert levels[0] == 1 and levels[-1] == fit
        await pilot.press("z", "z")
        assert view.scale == levels[-3]
        await pilot.press(*["z"] * 10)
        assert view.scale == 1, "zoom goes down to 1:1"
        await pilot.press(*["Z"] * 12)
        assert view.scale == fit
        await pilot.press("z", "f")
        assert view.scale == fit
        screen.map_view.move_to((152, 1187))
        await pilot.press("s")  # near n1: snaps to the place
        await settle(pilot)
        assert screen.session.start == (152, 1187)
        assert screen.path is not None and screen.path.start == (152, 1187)
        await pilot.press("question_mark")
        await pilot.pause()
        assert isinstance(app.screen, HelpScreen)
        await pilot.press("escape")
        await pilot.pause()
        assert not isinstance(app.screen, HelpScreen)


async def test_keys_pressed_faster_than_the_screen_redraws_zoom_to_the_same_view():
    """Each zoom centres the cursor; the scrollbars a zoom brings are laid out only at the next
    frame. Four zooms before any frame and four with frames between end on one view (a busy
    machine once drew a snapshot a row off)."""
    views = []
    for frames_between in (False, True):
        app = demo_app(12)
        async with app.run_test(size=SIZE) as pilot:
            await settle(pilot)
            view = app.screen.query_one(MapView)
            for _ in range(4):
                view.action_zoom(1)
                if frames_between:
                    await settle(pilot)
            await settle(pilot)
            views.append((view.scale, view.scroll_offset))
    assert views[0] == views[1]


async def test_running_the_robot_moves_it_along_the_route(monkeypatch):
    from tvo_tui.screens import clock_keys

    wall = FakeWall()
    monkeypatch.setattr(clock_keys, "time", wall)  # elapsed time is the test's: a busy machine changes nothing
    app = demo_app(11)
    async with app.run_test(size=SIZE) as pilot:
        screen = await set_off(pilot)
        assert screen.clock.running
        start = (screen.robot_frame.x, screen.robot_frame.y)
        await drive(pilot, wall, 1.0)  # a tenth of a second a tick: 2 s of the robot's time
        assert (screen.robot_frame.x, screen.robot_frame.y) != start
        assert screen.clock.now > screen.robot_frame.at - __import__("datetime").timedelta(seconds=1)
        assert screen.driver.driving, "on its way: space pauses (once arrived, it would set off again)"
        await pilot.press("space")
        assert not screen.clock.running


def _wall_eighths(codes):
    """The wall share (in eighths) each drawn square shows, read back from its code."""
    from tvo_tui import palette as P

    back = np.zeros(256, np.int64)
    for wall in range(P.LEVELS + 1):
        for unknown in range(P.LEVELS + 1 - wall):
            back[P.MIXED[wall, unknown]] = wall
    return back[codes]


def test_zoomed_out_a_square_is_as_dark_as_the_wall_it_holds():
    from tvo_core.maps.grid import OccupancyGrid
    from tvo_tui import palette as P
    from tvo_tui.raster import downsample

    data = np.zeros((64, 64), np.int8)
    data[:, 30] = 100  # a one-pixel wall down the middle
    data[20:26, 30] = 0  # with a six-pixel door in it
    data[5, 5] = 100  # a lone speckle
    grid = OccupancyGrid(data, 0.05)
    for scale in (2, 4, 8):
        codes = downsample(grid, scale)
        column = _wall_eighths(codes[:, 30 // scale])
        solid = [i for i in range(len(column)) if not (20 // scale <= i <= 25 // scale)]
        assert (column[solid] == round(8 * (1 / scale) ** 0.5)).all(), f"the wall shows, by its share, at scale {scale}"
        if scale <= 4:
            assert column[22 // scale] == 0 and codes[22 // scale, 30 // scale] == P.FREE, f"the door at {scale}"
    assert _wall_eighths(downsample(grid, 8)[0, 0]) == 1, "a speckle (1 of 64 cells) is the faintest grey"
    assert downsample(grid, 8)[0, 2] == P.FREE
    assert P.WALLISH[downsample(grid, 2)[0, 30 // 2]], "half a square of wall: a closure over it is over a wall"


@needs_real_maps
@pytest.mark.parametrize("name", ["tum_kitchen/tum_kitchen.yaml", "uos_cic/cic.yaml"])
def test_zoomed_out_real_maps_look_like_their_image_shrunk(name):
    """Every square's wall is the map's wall image averaged over that square (PIL's box
    reduction), on the square-root scale, to the nearest eighth: rooms stay rooms, no thin wall
    fills a square."""
    from PIL import Image

    from tvo_core.maps.mapio import load_map
    from tvo_tui.raster import downsample

    grid = load_map(MAPS_REAL / name)
    walls = Image.fromarray(((grid.data >= 100) * 255).astype(np.uint8))
    for scale in (4, 8, 16):
        h, w = grid.height // scale, grid.width // scale  # whole squares: PIL shrinks the edge ones otherwise
        share = np.asarray(walls.reduce(scale), np.float64)[:h, :w] / 255
        drawn = _wall_eighths(downsample(grid, scale))[:h, :w]
        assert np.abs(drawn - 8 * np.sqrt(share)).max() <= 0.5 + 0.1, f"{name} at scale {scale}"
        assert (drawn == 8).mean() <= (share > 0.99).mean() + 0.01, "a full wall square is one the image shows full"


async def test_the_laser_layer_shows_the_current_scan():
    app = demo_app(11)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        view = app.screen.query_one(MapView)
        assert view.overlay.scan is None
        await pilot.press("v")
        await pilot.pause()
        hits = view.overlay.scan
        assert hits is not None and len(hits) > 300
        start = app.main_screen.session.start
        assert float(np.hypot(hits[:, 0] - start[0], hits[:, 1] - start[1]).max()) <= 8.0 / 0.05 + 1
        await pilot.press("v")
        await pilot.pause()
        assert view.overlay.scan is None


def test_console_command_line_refuses_bad_files_clearly(tmp_path):
    from .helpers import run_tvo

    out = run_tvo(str(tmp_path / "nowhere.yaml"))
    assert out.returncode == 2 and "nowhere.yaml: file not found" in out.stderr and "Traceback" not in out.stderr
    broken = tmp_path / "broken.yaml"
    broken.write_text("version: 1\ntimezone: Mars/Olympus\nclosures: []\n")
    out = run_tvo(str(broken))
    assert out.returncode == 2 and "broken.yaml:2" in out.stderr and "unknown timezone" in out.stderr
    nomap = tmp_path / "nomap.yaml"
    nomap.write_text("version: 1\ntimezone: UTC\nclosures: []\n")
    out = run_tvo(str(nomap))
    assert out.returncode == 2 and "names no map" in out.stderr
    assert "Traceback" not in out.stderr


async def test_a_map_with_a_new_schedule_saves_it_where_asked(tmp_path):
    from tvo_core.data import MAPS
    from tvo_core.schedules.checking import load_schedule
    from tvo_tui.app import make_app

    target = tmp_path / "site.yaml"
    app = make_app(map_path=MAPS / "lab.yaml", new_schedule=target, now=at(9))
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        screen.map_view.move_to((20, 330))
        await pilot.press("n", "right", "right", "enter")
        await pilot.pause()
        await pilot.press(*"Spill", "enter")
        await settle(pilot)
        await pilot.press("ctrl+s")
        await settle(pilot)
    saved = load_schedule(target)
    assert [c.label for c in saved.closures] == ["Spill"]
    assert saved.map_path.resolve() == (MAPS / "lab.yaml").resolve()


def test_map_colours_stay_distinct_in_256_colours():
    """On a 256-colour terminal Rich reduces the palette; classes an operator must tell apart
    must not merge."""
    from rich.color import ColorSystem

    from tvo_tui import palette as P

    groups = [
        (P.FREE, P.WALL, P.UNKNOWN),
        (P.ACTIVE, P.LATER, P.OFF, P.FREE, P.WALL, P.UNKNOWN),
        (P.PATH, P.START, P.GOAL, P.ROBOT, P.CURSOR, P.FREE, P.WALL, P.UNKNOWN, P.ACTIVE),
        (P.PERSON, P.ROBOT, P.PATH, P.FREE, P.WALL, P.UNKNOWN, P.ACTIVE, P.LATER, P.START, P.GOAL),
    ]
    for group in groups:
        reduced = [P.COLORS[code].downgrade(ColorSystem.EIGHT_BIT).number for code in group]
        assert len(set(reduced)) == len(reduced), [P.HEX[c] for c in group]


async def test_the_console_opens_real_maps(tmp_path):
    from .helpers import MAPS_REAL

    if not MAPS_REAL.is_dir():
        pytest.skip("../shared/maps-real is not present")
    from tvo_tui.app import make_app

    for name in ("uos_cic/cic.yaml", "robotnik_rbk_warehouse/rbk_warehouse.yaml"):
        app = make_app(map_path=MAPS_REAL / name, now=at(9))
        async with app.run_test(size=(100, 30)) as pilot:
            await settle(pilot)
            view = app.screen.query_one(MapView)
            assert view.scale >= 1 and app.main_screen.route_text().startswith("route: set start")
            await pilot.press("z", "f")
            assert view.scale == app.main_screen.map_view.fitted_scale


async def test_resizing_refits_the_map():
    app = demo_app(12)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        view = app.screen.query_one(MapView)
        big = view.scale
        await pilot.resize_terminal(80, 24)
        await settle(pilot)
        assert view.scale > big, "a smaller terminal shows the whole map at a coarser scale"
        assert view.scale == app.main_screen.map_view.fitted_scale
        await pilot.resize_terminal(*SIZE)
        await settle(pilot)
        assert view.scale == big


async def test_redrawing_a_closures_box_keeps_its_windows_and_undoes():
    app = demo_app(12)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        await pilot.press("c")  # the cafeteria closure
        before = screen.session.closures[0]
        await pilot.press("r")
        assert screen.map_view.box_anchor == (before.shape.x1, before.shape.y1)
        await pilot.press("right", "right", "enter")
        await settle(pilot)
        after = screen.session.closures[0]
        assert after.id == "cafeteria" and after.windows == before.windows and after.label == before.label
        assert after.shape.x1 == before.shape.x1 and after.shape.x2 > before.shape.x2
        assert screen.session.dirty and screen.session.active_ids == ("cafeteria",)
        await pilot.press("u")
        await settle(pilot)
        assert screen.session.closures[0].shape == before.shape and not screen.session.dirty


async def test_the_route_error_names_the_closure_like_the_cli():
    app = demo_app(12)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        screen.map_view.move_to((586, 1187))  # inside the active cafeteria closure
        await pilot.press("s")
        await settle(pilot)
        assert screen.path is None
        assert "start (586, 1187) is inside active closure 'cafeteria' (Cafeteria passage" in screen.route_text()


async def test_console_plan_and_simulate_agree_on_the_route_for_the_robots_body():
    """One footprint everywhere: the console's route, `tvo plan --robot` and `tvo simulate --robot`."""
    import json

    from tvo_core.data import MAPS, SCHEDULES

    from .helpers import run_tvo

    common = [
        str(MAPS / "building.yaml"),
        "--schedule",
        str(SCHEDULES / "lunch.yaml"),
        "--at",
        "2026-12-14T12:00",
        "--start",
        "S",
        "--goal",
        "G",
        "--robot",
        "p3dx",
        "--json",
    ]
    planned = json.loads(run_tvo("plan", *common).stdout)
    simulated = json.loads(run_tvo("simulate", *common).stdout)
    assert planned["radius_m"] == pytest.approx(0.277)
    assert simulated["planned_length"] == pytest.approx(planned["length"], abs=1e-9)
    app = make_app(schedule=SCHEDULES / "lunch.yaml", now=at(12), robot="p3dx")
    app.animation_level = "none"
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        assert app.main_screen.path.length == pytest.approx(planned["length"], abs=1e-9)
        assert "Pioneer P3-DX r 0.267 m" in str(app.screen.query_one("#status").render())


async def test_user_text_with_markup_brackets_never_crashes_the_console(tmp_path):
    """`[/` in a place name, a file name and a typed field is shown as typed (issue: it crashed)."""
    import shutil

    schedule = site_copy(tmp_path)
    odd = tmp_path / "a[" / "b].yaml"  # the path reads a[/b].yaml; its map is ../maps/ as before
    odd.parent.mkdir()
    shutil.move(schedule, odd)
    assert str(odd).endswith("a[/b].yaml")
    odd.write_text(odd.read_text().replace("  S: [499, 82]", "  S: [499, 82]\n  '[/b]': [502, 85]"))
    app = demo_app(12, schedule=odd)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        app.main_screen.map_view.move_to((503, 86))
        await pilot.press("s")  # snaps to the place named [/b] and says so
        await settle(pilot)
        assert app.main_screen.session.start == (502, 85)
        await pilot.press("n", "right", "down", "enter")
        await pilot.pause()
        dialog = app.screen
        assert isinstance(dialog, ClosureDialog)
        dialog.query_one("#between").value = "[/b]11:30-[/"
        await pilot.pause()
        assert "time '[/b]11:30' is not HH:MM" in str(dialog.query_one("#preview").render())
        await pilot.press("escape")
        await pilot.pause()
        await pilot.press("ctrl+s")  # saved; the toast names a[/b].yaml
        await settle(pilot)
        assert app.is_running and not app.main_screen.session.dirty


async def test_the_console_warns_of_a_leaking_closure_and_w_seals_it(tmp_path):
    """A closure 0.6 m short of the wall: the TurtleBot's route slips through, the console says so,
    and w stretches the box to the wall (then there is no route)."""
    from datetime import datetime

    from tvo_core.maps.grid import OccupancyGrid
    from tvo_core.maps.mapio import save_map
    from tvo_core.schedules.timeparse import UTC

    walls = np.ones((60, 80), np.int8) * 100
    walls[10:50, :] = 0  # a corridor 2 m wide
    save_map(OccupancyGrid(walls, 0.05), tmp_path / "corridor")
    schedule = tmp_path / "s.yaml"
    schedule.write_text(
        "version: 1\ntimezone: UTC\nmap: corridor.yaml\nplaces: {S: [5, 30], G: [75, 30]}\n"
        "closures:\n  - id: works\n    rect: [40, 22, 44, 50]\n    windows:\n      - always: true\n"
    )
    app = make_app(schedule=schedule, now=datetime(2026, 12, 14, 9, tzinfo=UTC), robot="turtlebot")
    app.animation_level = "none"
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        assert [g.closure for g in screen.planner.gaps] == ["works"]
        assert screen.path is not None
        await pilot.press("w")
        await settle(pilot)
        assert screen.session.closure("works").shape.as_list() == [40, 10, 44, 50]
        assert screen.path is None and "no route" in screen.route_text()
        assert screen.session.dirty


async def test_ctrl_q_asks_about_unsaved_changes_as_q_does():
    app = demo_app(11)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        app.main_screen.session.remove("cafeteria")
        await pilot.press("ctrl+q")
        await pilot.pause()
        assert isinstance(app.screen, Choose) and app.is_running
        await pilot.press("escape")
        await pilot.pause()
        assert app.is_running


async def test_draw_a_polygon_by_keyboard_save_it_and_find_it_in_the_file(tmp_path):
    from tvo_core.maps.polygon import Polygon

    schedule = site_copy(tmp_path)
    app = demo_app(12, schedule=schedule)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen, view = app.main_screen, app.main_screen.map_view
        view.move_to((570, 1158))
        await pilot.press("o")
        view.move_to((590, 1158))
        await pilot.press("enter")
        await pilot.press("o")  # two vertices: not yet a polygon
        await pilot.pause()
        assert view.vertices is not None and not isinstance(app.screen, ClosureDialog)
        view.move_to((604, 1214))
        await pilot.press("enter")
        view.move_to((500, 1300))
        await pilot.press("enter", "backspace")  # a slip, taken back
        view.move_to((584, 1214))
        await pilot.press("enter")
        assert "DRAW polygon of 4 vertices" in screen.query_one("StatusBar").status.mode
        await pilot.press("o")
        await pilot.pause()
        assert isinstance(app.screen, ClosureDialog)
        assert "polygon of 4 vertices" in str(app.screen.query(".hint").first().render())
        app.screen.query_one("#kind").value = "always"
        app.screen.query_one("#label").value = "Slanted spill"
        await pilot.pause()
        await pilot.press("ctrl+s")
        await settle(pilot)
        spill = screen.session.closure("slanted-spill")
        assert spill.shape == Polygon(((570.5, 1158.5), (590.5, 1158.5), (604.5, 1214.5), (584.5, 1214.5)))
        assert screen.session.active_ids == ("cafeteria", "slanted-spill")
        # Moved by the cursor keys: two squares right, dropped with enter.
        screen.session.select("slanted-spill")
        await pilot.press("m", "right", "right", "enter")
        await settle(pilot)
        step = 2 * view.scale
        assert screen.session.closure("slanted-spill").shape == spill.shape.translated(step, 0)
        # Escape drops a polygon half drawn.
        await pilot.press("o", "escape")
        assert view.vertices is None
        # Closed with o where the cursor stands: that corner is the last vertex, as drawn.
        view.move_to((140, 600))
        await pilot.press("o")
        view.move_to((160, 600))
        await pilot.press("enter")
        view.move_to((160, 630))
        await pilot.press("o")
        await pilot.pause()
        assert isinstance(app.screen, ClosureDialog)
        assert "polygon of 3 vertices" in str(app.screen.query(".hint").first().render())
        await pilot.press("escape")
        await pilot.pause()
        await pilot.press("ctrl+s")
        await settle(pilot)
    saved = load_schedule(schedule).closure("slanted-spill")
    assert saved.shape == spill.shape.translated(step, 0)
    assert "polygon: [[" in schedule.read_text()


async def test_space_says_what_it_will_do_and_the_operator_words_hold(tmp_path):
    """Second-round defects: the footer's word for space, an empty label, an overnight window,
    why an end is blocked, a jump back in time, and where a new schedule is saved."""
    import shutil

    from tvo_core.data import MAPS
    from tvo_tui.screens.saving import new_schedule_path

    app = demo_app(13, 24)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        shown = {b.binding.action for b in screen.active_bindings.values() if b.enabled}
        assert "run_pause" in shown and "pause" not in shown  # paused: space runs
        await pilot.press("space")
        await pilot.pause()
        shown = {b.binding.action for b in screen.active_bindings.values() if b.enabled}
        assert "pause" in shown and "run_pause" not in shown and screen.clock.running
        await pilot.press("space")
        assert not screen.clock.running
        # Back from 13:24 to 11:27: no toast about a window that closes at 13:30.
        app.clear_notifications()
        app.notified.clear()
        await pilot.press("t")
        await pilot.pause()
        app.screen.query_one("Input").value = "11:27"
        await pilot.press("enter")
        await settle(pilot)
        assert not [n for n in app.notified if "open again" in n]
        assert screen.session.active_ids == ()
        # An empty label is refused; 13:30-11:30 is said to cross midnight.
        screen.map_view.move_to((140, 600))
        await pilot.press("n", "right", "enter")
        await pilot.pause()
        dialog = app.screen
        dialog.query_one("#between").value = "13:30-11:30"
        await pilot.pause()
        assert "Crosses midnight: 13:30 to 11:30 the next day, 22 h" in str(dialog.query_one("#preview").render())
        await pilot.press("ctrl+s")
        await pilot.pause()
        assert isinstance(app.screen, ClosureDialog) and len(screen.session.closures) == 1
        await pilot.press("escape")
        # A start on unknown space is called unknown, as the command line calls it.
        grey = np.argwhere(screen.grid.data < 0)[0]
        screen.set_end("start", (int(grey[1]), int(grey[0])))
        await settle(pilot)
        assert "is on an unknown cell" in screen.route_text()
    # A new schedule for a map goes beside the map by default, named after it.
    copy = tmp_path / "lab.yaml"
    shutil.copy(MAPS / "lab.yaml", copy)
    shutil.copy(MAPS / "lab.pgm", tmp_path / "lab.pgm")
    assert new_schedule_path(copy) == tmp_path / "lab.schedule.yaml"
    from tvo_tui.app import make_app

    app = make_app(map_path=copy, now=at(9))
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("ctrl+s")
        await pilot.pause()
        assert isinstance(app.screen, AskText)
        assert app.screen.query_one("Input").value == str(tmp_path / "lab.schedule.yaml")
        assert "demo" not in str(app.screen.query(".hint").first().render())


async def test_a_live_clock_with_an_idle_robot_says_run_and_space_sets_the_robot_off():
    """Launched as `tvo` launches (the clock live at now), the robot is idle: the footer says
    Run, the first space sets it off without pausing the clock, and only then is it Pause."""

    def footer_words() -> set[str]:
        return {str(k.description) for k in app.screen.query("FooterKey") if k.display}

    app = make_app(schedule=SCHEDULES / "lunch.yaml", now=at(11), running=True, demo=True)
    app.animation_level = "none"
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        assert screen.clock.running and not screen.driver.driving
        assert "Run" in footer_words() and "Pause" not in footer_words()
        await pilot.press("space")
        await until(pilot, lambda: "Pause" in footer_words() and "Run" not in footer_words())
        assert screen.clock.running and (screen.driver.driving or screen.driver.preparing)
        await pilot.press("space")
        await until(pilot, lambda: "Run" in footer_words() and "Pause" not in footer_words())
        assert not screen.clock.running


async def test_the_footer_is_rebuilt_only_when_the_keys_it_shows_change(monkeypatch):
    """The console says its bindings may have changed on every frame of a drive; rebuilding the
    footer's keys each time made a drive at 20x among the lunch crowd spend over a second on each
    tick. The footer is rebuilt when the keys it shows change, and only then."""
    from tvo_tui.screens import clock_keys
    from tvo_tui.widgets.footer import FittingFooter

    wall = FakeWall()
    monkeypatch.setattr(clock_keys, "time", wall)
    composed = []
    compose = FittingFooter.compose

    def counted(self):
        composed.append(1)
        return compose(self)

    monkeypatch.setattr(FittingFooter, "compose", counted)
    app = demo_app(12)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        del composed[:]
        await pilot.press("right", "right", "down", "left")  # the cursor moves: the same keys
        await settle(pilot)
        assert composed == []

        def words() -> set[str]:
            return {str(k.description) for k in app.screen.query("FooterKey") if k.display}

        await set_off(pilot)
        await drive(pilot, wall, 0.5)  # under way (not settled: the drive's worker is replaced as it goes)
        await until(pilot, lambda: "Pause" in words() and "Run" not in words())
        assert composed, "Run became Pause: the footer was rebuilt"
        for _ in range(3):
            await pilot.pause()
        del composed[:]
        await drive(pilot, wall, 3.5)  # dozens of frames, the same keys
        for _ in range(5):  # as each of its frames does
            app.main_screen.refresh_bindings()
            await pilot.pause()
        await until(pilot, lambda: not any(screen._callbacks for screen in app.screen_stack))  # rebuilds asked
        assert composed == [] and "Pause" in words()


@pytest.mark.parametrize("size", [(80, 24), (120, 40)])
async def test_toasts_sit_at_the_top_right_never_over_the_status_bar_or_timeline(size):
    app = demo_app(9)
    async with app.run_test(size=size, notifications=True) as pilot:
        await settle(pilot)
        screen = app.main_screen
        screen.map_view.move_to((140, 600))
        await pilot.press("n", "right", "enter")
        await pilot.pause()
        await pilot.press(*"Mop")
        await settle(pilot)  # the impact panel has answered: saving needs no "One moment"
        await pilot.press("ctrl+s")
        await settle(pilot)
        toasts = list(app.screen.query("Toast"))
        assert toasts and "Closure added (not saved yet)" in str(toasts[0].render())
        status, timeline = screen.query_one("StatusBar").region, screen.query_one(Timeline).region
        for toast in toasts:
            assert not toast.region.overlaps(status) and not toast.region.overlaps(timeline)
            assert toast.region.y < size[1] // 2


async def test_at_80x24_the_dialog_in_cron_mode_still_reaches_save_by_tab():
    app = demo_app(9)
    async with app.run_test(size=(80, 24)) as pilot:
        await settle(pilot)
        await pilot.press("n", "right", "enter")
        await pilot.pause()
        dialog = app.screen
        dialog.query_one("#kind").value = "cron"
        dialog.query_one("#label").value = "Night cleaning"
        await settle(pilot)
        ok = dialog.query_one("#ok")
        assert ok.region.bottom <= 24 and ok.region.height > 0, "Save is on screen"
        for _ in range(12):
            if app.focused is ok:
                break
            await pilot.press("tab")
        assert app.focused is ok, "tab reaches Save"


async def test_fit_shows_the_mapped_island_and_a_zoomed_view_follows_the_robot(tmp_path):
    from PIL import Image

    from tvo_tui.app import make_app
    from tvo_tui.views import Overlay

    pixels = np.full((1200, 1200), 205, np.uint8)  # a big unknown canvas
    pixels[900:1100, 850:1100] = 254  # the mapped island, bottom right
    pixels[900, 850:1100] = 0
    Image.fromarray(pixels).save(tmp_path / "canvas.pgm")
    (tmp_path / "canvas.yaml").write_text(
        "image: canvas.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    app = make_app(map_path=tmp_path / "canvas.yaml", now=at(9))
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        view = app.main_screen.map_view
        m = view.mapped
        assert (m.x1, m.y1) == (846, 896) and view.scale <= 4  # the island fills the view, not the canvas
        sx, sy = view.scroll_offset
        assert sx * view.scale <= m.x1 + view.scale and 2 * sy * view.scale <= m.y1 + 2 * view.scale
        await pilot.press("z")
        await pilot.pause()
        view.overlay = Overlay(robot=(1090.0, 1090.0, 0.0))
        await pilot.pause()
        qx, qy = view.square_of(1090, 1090)
        x0, y0 = view.scroll_offset
        w, h = view.scrollable_content_region.size
        assert x0 <= qx < x0 + w and y0 <= qy // 2 < y0 + h, "the robot is in view"


async def test_the_help_screen_has_a_colour_legend():
    from tvo_tui import palette as P

    app = demo_app(11)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("question_mark")
        await pilot.pause()
        assert isinstance(app.screen, HelpScreen)
        from rich.console import Console

        console = Console(width=120, record=True)
        for static in app.screen.query("Static"):
            console.print(static.content)
        text = console.export_text()
        assert "the map's colours" in text and all(meaning in text for _, meaning in P.LEGEND)


async def test_p_names_a_place_that_is_labelled_saved_and_found_by_the_palette(tmp_path):
    from tvo_tui.commands import ConsoleCommands

    schedule = site_copy(tmp_path)
    app = demo_app(9, schedule=schedule)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        screen.map_view.move_to((300, 402))
        await pilot.press("p")
        await pilot.pause()
        assert isinstance(app.screen, AskText)
        await pilot.press(*"a,b", "enter")  # not a name: refused, the prompt stays
        await pilot.pause()
        assert isinstance(app.screen, AskText)
        app.screen.query_one("Input").value = "dock"
        await pilot.press("enter")
        await settle(pilot)
        assert screen.session.places["dock"] == (300, 402) and screen.session.dirty
        view = screen.map_view
        qx, qy = view.square_of(300, 402)
        assert view._glyphs.get((qx + 1, qy // 2), ("",))[0] == "d", "the name is drawn beside the place"
        titles = [text for text, _ in ConsoleCommands(app.screen)._entries()]
        assert "Go to place dock" in titles and any(
            "caf" in t.lower() and t.startswith("Go to closure") for t in titles
        )
        await pilot.press("ctrl+s")
        await settle(pilot)
        assert not screen.session.dirty
        listed = str(screen.query_one("PlaceList").render())
        assert "dock" in listed and "(300, 402)" in listed
        # The selected closure's size in metres, in the status bar.
        screen.go_to_closure("cafeteria")
        await pilot.pause()
        assert "SELECTED cafeteria: rect [576, 1161, 596, 1214] (20 x 53 px, 1.00 x 2.65 m" in (
            screen.query_one("StatusBar").status.mode
        )
    saved = load_schedule(schedule)
    assert saved.places["dock"] == (300, 402) and saved.places["S"] == (499, 82)
    assert "dock: [300, 402]" in schedule.read_text() and "# the robot's start" in schedule.read_text()
    # An empty name at a place removes it.
    app = demo_app(9, schedule=schedule)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        app.main_screen.map_view.move_to((300, 402))
        await pilot.press("p")
        await pilot.pause()
        app.screen.query_one("Input").value = ""
        await pilot.press("enter")
        await settle(pilot)
        assert "dock" not in app.main_screen.session.places and app.main_screen.session.dirty
        # A new name at a place renames it, where it stands in the list, its comment kept.
        app.main_screen.map_view.move_to((500, 83))  # near S: snapped to it
        await pilot.press("p")
        await pilot.pause()
        assert app.screen.query_one("Input").value == "S"
        app.screen.query_one("Input").value = "Dock"
        await pilot.press("enter")
        await settle(pilot)
        places = app.main_screen.session.places
        assert "S" not in places and places["Dock"] == (499, 82) and list(places)[0] == "Dock"
        await pilot.press("ctrl+s")
        await settle(pilot)
    line = next(line for line in schedule.read_text().splitlines() if "Dock" in line)
    assert line.startswith("  Dock: [499, 82]") and "# the robot's start" in line


async def test_a_closure_with_several_windows_added_reordered_and_removed_in_the_dialog(tmp_path):
    schedule = site_copy(tmp_path)
    before = schedule.read_text()
    app = demo_app(9, schedule=schedule)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        dialog = await edit_closure(pilot, "cafeteria")
        assert "window 1 of 1" in str(dialog.query_one("#window-title").render())
        await click(pilot, "#add-window")
        await until(pilot, lambda: "window 2 of 2" in str(dialog.query_one("#window-title").render()))
        dialog.query_one("#kind").value = "weekdays"
        dialog.query_one("#between").value = "07:00-08:00"
        await settle(pilot)  # the form laid out again for the new kind before the click lands on it
        await click(pilot, "#up-window")  # the morning window first
        await until(pilot, lambda: dialog.index == 0)
        assert dialog.query_one("#between").value == "07:00-08:00"
        await pilot.press("ctrl+s")
        await settle(pilot)
        cafeteria = screen.session.closure("cafeteria")
        assert [w.describe(screen.session.tz) for w in cafeteria.windows][0].startswith("07:00-08:00")
        assert len(cafeteria.windows) == 2
        await pilot.press("ctrl+s")
        await settle(pilot)
        text = schedule.read_text()
        assert 'between: "11:30-13:30"' in text and "07:00-08:00" in text
        saved = load_schedule(schedule).closure("cafeteria")
        (tmp_path / "schedules" / "before.yaml").write_text(before)
        lunch = load_schedule(tmp_path / "schedules" / "before.yaml").closure("cafeteria").windows[0]
        assert len(saved.windows) == 2 and saved.windows[1] == lunch
        # Removed again: the lunch window is what is left.
        await pilot.press("e")
        await settle(pilot)
        await click(pilot, "#remove-window")
        await until(pilot, lambda: "window 1 of 1" in str(app.screen.query_one("#window-title").render()))
        await pilot.press("ctrl+s")
        await settle(pilot)
        assert screen.session.closure("cafeteria").windows == (lunch,)


async def test_a_arrives_then_again_drives_the_same_trip_with_one_key():
    app = demo_app(9)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen

        def arrived(after=None):
            frame = screen.robot_frame
            return frame is not None and frame.status == "arrived" and (after is None or frame.at > after)

        async def arrival(after=None):
            await until(pilot, lambda: arrived(after))
            return screen.robot_frame.at

        await pilot.press("plus", "plus", "plus", "space")  # 600x, run: the robot sets off
        first = await arrival()
        await pilot.pause()
        assert "again" in {b.binding.action for b in screen.active_bindings.values() if b.enabled}
        await pilot.press("a")
        second = await arrival(after=first)  # the same trip, driven again from the start
        await until(pilot, lambda: len([n for n in app.notified if "driven" in n]) == 2)
        assert second > first


@pytest.mark.parametrize("size", [(80, 24), (120, 40)])
async def test_no_footer_key_runs_under_the_palette_hint(size):
    from textual.widgets._footer import FooterKey

    app = demo_app(12)
    async with app.run_test(size=size) as pilot:
        await settle(pilot)
        keys = list(app.screen.query(FooterKey))
        palette = next(k for k in keys if k.has_class("-command-palette"))
        shown = [k for k in keys if k.display and k is not palette]
        assert shown and all(k.region.right <= palette.region.x for k in shown)
        assert palette.region.right == size[0], "the hint reaches the last column"
        if size[0] >= 120:
            assert "Run" in [k.description for k in shown]


async def test_a_site_with_many_closures_keeps_the_route_and_cut_off_lanes_on_the_timeline(tmp_path):
    """Twenty closures do not fit the timeline: the active ones show, one lane stands for the
    rest, and the route and cut-off lanes stay in view."""
    schedule = site_copy(tmp_path)
    extra = "".join(
        f'  - id: spare-{i}\n    rect: [{20 + 12 * i}, 20, {28 + 12 * i}, 28]\n    windows:\n      - between: "0{i % 9}:00-0{i % 9}:30"\n'
        for i in range(19)
    )
    schedule.write_text(schedule.read_text().rstrip() + "\n" + extra)
    app = demo_app(12, schedule=schedule)
    async with app.run_test(size=(120, 40)) as pilot:
        await settle(pilot)
        lines = str(app.main_screen.query_one(Timeline).render()).splitlines()
        names = [line[:12].strip() for line in lines[1:]]
        assert names[0] == "cafeteria", "the active closure first"
        assert names[-3:] == ["+ 17 more", "cut off", "route"]
        assert len(lines) <= app.main_screen.query_one(Timeline).size.height


async def test_a_place_named_like_markup_is_found_by_the_palette_without_a_crash(tmp_path):
    """The operator's words are data: a place named "[/b]" is listed, matched and used."""
    from textual.command import CommandPalette

    schedule = site_copy(tmp_path)
    text = schedule.read_text().replace("  S: [499, 82]", '  "[/b]": [760, 1187]\n  S: [499, 82]', 1)
    assert text != schedule.read_text(), "the shipped schedule has places"
    schedule.write_text(text)
    app = demo_app(9, schedule=schedule)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("ctrl+p")
        await until(pilot, lambda: isinstance(app.screen, CommandPalette))
        await pilot.press(*"start at place [/b]")

        def offered() -> list[str]:
            options = app.screen.query_one("CommandList")
            return [str(options.get_option_at_index(i).prompt) for i in range(options.option_count)]

        await until(pilot, lambda: "Start at place [/b]" in offered())
        await pilot.press("enter")
        await settle(pilot)
        assert app.main_screen.session.start == (760, 1187)


async def test_delete_undo_save_keeps_the_closures_comments_and_redo_and_the_quit_count_are_right(tmp_path):
    path = site_copy(tmp_path)
    app = demo_app(12, schedule=path)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        await pilot.press("c", "d", "u", "ctrl+s")
        await settle(pilot)
        assert "# the paper's virtual obstacle" in path.read_text(), "the rect: line's comment survives"
        assert "Undone: delete closure 'cafeteria' (U redoes)" in app.notified
        await pilot.press("p")
        await pilot.pause()
        assert isinstance(app.screen, AskText)
        app.screen.query_one("#ask-input").value = "Dock"
        await pilot.press("enter")
        await settle(pilot)
        assert "Dock" in screen.session.places
        await pilot.press("u")
        await settle(pilot)
        assert "Dock" not in screen.session.places and not screen.session.dirty
        await pilot.press("U")
        await settle(pilot)
        assert "Dock" in screen.session.places and "Redone: name place Dock" in app.notified
        await pilot.press("ctrl+s")
        await settle(pilot)
        await pilot.press("c", "x", "x", "x", "ctrl+s", "x", "q")
        await pilot.pause()
        assert isinstance(app.screen, Choose)
        detail = " ".join(str(label.render()) for label in app.screen.query("Label"))
        assert "1 unsaved change to the closures and places since the last save" in detail
        await click(pilot, "#discard")
        await pilot.pause()
    saved = load_schedule(path)
    assert "Dock" in saved.places and saved.closure("cafeteria").enabled is False


def test_a_place_may_be_named_with_spaces_and_is_found_by_that_name(tmp_path):
    from tvo_tui.screens.console import check_place_name

    assert check_place_name("Mail room") is None and check_place_name("Küche 2") is None
    assert check_place_name("3,4") and check_place_name("a  b") and check_place_name("")
    from tvo_core.schedules.document import ScheduleDocument

    doc = ScheduleDocument.open(site_copy(tmp_path))
    doc.set_place("Mail room", (499, 90))
    path = doc.save()
    from .helpers import run_tvo

    out = run_tvo("plan", str(path), "--start", "Mail room", "--goal", "G", "--at", "2026-12-14T09:00")
    assert out.returncode == 0 and "path from (499, 90)" in out.stdout, out.stderr


async def test_a_boxs_corners_can_be_typed_in_pixels_metres_or_as_places():
    app = demo_app(12)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen

        async def go_to(text: str) -> None:
            await pilot.press("colon")
            await pilot.pause()
            assert isinstance(app.screen, AskText)
            app.screen.query_one("#ask-input").value = text
            await pilot.press("enter")
            await pilot.pause()

        await go_to("n1")
        assert screen.map_view.cursor == (152, 1187)
        await go_to("576,1161")
        await pilot.press("n")
        x, y = app.grid.cell_centre_world(596, 1213)
        await go_to(f"{x}m,{y}m")  # the far corner in metres
        assert screen.map_view.cursor == (596, 1213)
        assert screen.map_view.box is not None and screen.map_view.box.as_list() == [576, 1161, 597, 1214]
        await pilot.press("colon")
        await pilot.pause()
        app.screen.query_one("#ask-input").value = "99999,3"
        await pilot.pause()
        assert "off the map" in str(app.screen.query_one("#ask-error").render())
        await pilot.press("escape")
        await pilot.pause()
        assert screen.map_view.cursor == (596, 1213), "a refused point moves nothing"


async def test_keys_typed_after_tab_on_a_busy_machine_go_to_the_next_field():
    """Keys that arrive faster than the console handles them (a busy machine): each is given to
    the widget focused when it is read, so a Tab handled late sent what followed into the field
    it left ("0 9 * * 1-53h"). The dialog moves the focus as Tab is read."""
    from textual import events

    app = demo_app(12)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("n", "right", "right", "enter")
        await pilot.pause()
        dialog = app.screen
        dialog.query_one("#kind").value = "cron"
        await pilot.pause()
        cron = dialog.query_one("#cron")
        cron.focus()
        cron.value = ""
        await pilot.pause()
        for key in [*"0 9 * * 1", "tab", "3", "h"]:
            name = {" ": "space", "*": "asterisk", "tab": "tab"}.get(key, key)
            app.post_message(events.Key(name, None if key == "tab" else key))  # all at once, unpaced
        await until(pilot, lambda: dialog.query_one("#duration").value.endswith("3h") or cron.value.endswith("3h"))
        assert cron.value == "0 9 * * 1"
        assert dialog.query_one("#duration").value.endswith("3h")


@pytest.mark.parametrize("size", [(80, 24), (120, 40), (200, 60)])
async def test_at_every_size_the_status_bar_keeps_the_route_and_the_cursor(size):
    app = demo_app(12)
    async with app.run_test(size=size) as pilot:
        await settle(pilot)
        await pilot.press("c")
        await settle(pilot)
        bar = app.main_screen.query_one("#status")
        said = str(bar.render())
        assert len(said) <= size[0], said
        assert (
            "SELECTED cafeteria" in said
            and "2478 px" in said
            and "586,1187" in said.replace("x 586 y 1187", "586,1187")
        )

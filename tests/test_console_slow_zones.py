"""Slow zones in the console: drawn in their own colour, listed with their limit, the route's
time in the status bar, a limit typed in the dialog saved to the file, and the robot within it."""

from __future__ import annotations

import shutil

import numpy as np

from tvo_core.data import MAPS, SCHEDULES
from tvo_core.schedules.checking import load_schedule
from tvo_core.schedules.speed_limit import SpeedLimit
from tvo_tui import palette as P
from tvo_tui.screens.closure_dialog import ClosureDialog
from tvo_tui.widgets.status_bar import StatusBar

from .console_helpers import FakeWall, demo_app, drive, set_off, settle, until

SIZE = (120, 40)


def slow_site(tmp_path):
    (tmp_path / "maps").mkdir()
    (tmp_path / "schedules").mkdir()
    for name in ("building.yaml", "building.pgm"):
        shutil.copy(MAPS / name, tmp_path / "maps" / name)
    shutil.copy(SCHEDULES / "slow-zones.yaml", tmp_path / "schedules" / "slow-zones.yaml")
    return tmp_path / "schedules" / "slow-zones.yaml"


async def test_a_slow_zone_is_drawn_listed_and_timed_in_its_own_words(tmp_path):
    app = demo_app(12, schedule=slow_site(tmp_path))
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        screen.set_end("start", (499, 82))
        screen.set_end("goal", (760, 1255))
        await until(pilot, lambda: screen.planner.path is not None and screen.planner.path.goal == (760, 1255))
        rows = {r.id: r for r in screen.query_one("#closures").rows}
        assert rows["cafeteria-slow"].state == "slow" and rows["cafeteria-slow"].when == "0.3 m/s until 13:30"
        assert rows["deliveries"].state == "slow-later" and rows["deliveries"].when.startswith("slows to 0.2 m/s 08:00")
        codes, _ = screen.map_view.raster.compose(1, screen.map_view.overlay, (0, 0))
        assert (codes[1161:1214, 576:596] == P.SLOW).any() and not (codes == P.ACTIVE).any()
        assert (codes[60:110, 430:560] == P.SLOW_LATER).any()
        status = screen.query_one(StatusBar).status
        assert status.active == () and status.slowed == ("cafeteria-slow",)
        assert "through slow zones" in status.route and "2054 px" in status.route  # through, not round
        path = screen.planner.path
        assert path.time_s > path.length * 0.05 / 0.7  # slower than the length at the top speed says


async def test_a_limit_typed_in_the_dialog_makes_a_slow_zone_in_the_file(tmp_path):
    schedule = slow_site(tmp_path)
    app = demo_app(9, schedule=schedule)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        screen.map_view.move_to((140, 600))
        await pilot.press("n", *["right"] * 8, "down", "down", "enter")
        await pilot.pause()
        assert isinstance(app.screen, ClosureDialog)
        await pilot.press(*"Wet floor")
        dialog = app.screen
        dialog.query_one("#kind").value = "weekdays"
        dialog.query_one("#between").value = "09:00-10:00"
        limit = dialog.query_one("#limit")
        limit.value = "50%"  # the schedule's limits are in m/s: refused, and said why
        await pilot.pause()
        assert dialog.error and "limits are in m/s" in dialog.error and dialog.query_one("#ok").disabled
        limit.value = "0.25"
        await pilot.pause()
        assert dialog.error is None
        await pilot.press("ctrl+s")
        await settle(pilot)
        assert not isinstance(app.screen, ClosureDialog)
        assert screen.session.state_of(screen.session.closure("wet-floor")) == "slow"
        await pilot.press("ctrl+s")
        await settle(pilot)
    wet = load_schedule(schedule).closure("wet-floor")
    assert wet.limit == SpeedLimit(0.25) and "limit: 0.25" in schedule.read_text()


async def test_the_consoles_robot_keeps_to_the_limit_in_the_zone(tmp_path, monkeypatch):
    from tvo_tui.screens import clock_keys
    from tvo_tui.widgets.robot_driver import RobotDriver

    wall = FakeWall()
    monkeypatch.setattr(clock_keys, "time", wall)  # elapsed time is the test's alone
    seen = []
    moved = RobotDriver.on_robot_driver_moved

    def record(self, message):
        seen.extend(message.frames)
        moved(self, message)

    monkeypatch.setattr(RobotDriver, "on_robot_driver_moved", record)
    app = demo_app(12, schedule=slow_site(tmp_path))
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        screen.set_end("start", (400, 1187))  # along the cafeteria passage
        screen.set_end("goal", (700, 1187))
        await until(pilot, lambda: screen.planner.path is not None and screen.planner.path.goal == (700, 1187))
        screen = await set_off(pilot)
        await drive(pilot, wall, 14.0)  # the 15 m of the passage, the zone in the middle
    radius = 0.177 / 0.05
    inside = [
        f.speed for f in seen if np.hypot(f.x - min(max(f.x, 576), 596), f.y - min(max(f.y, 1161), 1214)) < radius
    ]
    assert inside and max(inside) <= 0.3 + 1e-9 and max(f.speed for f in seen) > 0.6

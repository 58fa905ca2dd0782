"""The console among the schedule's crowds: while a crowd is walking, the robot drives among
its people (the trip ``tvo crowd`` measures), the map draws them, the status bar counts them."""

from __future__ import annotations

import numpy as np

from tvo_tui import palette as P

from .console_helpers import demo_app, settle, until

SIZE = (120, 40)


class _Wall:
    def __init__(self) -> None:
        self.t = 0.0

    def monotonic(self) -> float:
        return self.t


async def test_at_lunch_the_robot_drives_among_the_crowd_and_the_map_draws_its_people(monkeypatch):
    from tvo_tui.screens import clock_keys

    wall = _Wall()
    monkeypatch.setattr(clock_keys, "time", wall)  # elapsed time is the test's
    app = demo_app(12)  # the lunch crowd walks 11:30-13:30
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        screen.clock.speed = 20
        await pilot.press("space")
        await until(pilot, lambda: screen.robot_frame is not None)
        first = screen.robot_frame
        assert first.people is not None and len(first.people) > 0, "the passage is full when it sets off"
        while screen.robot_frame.distance_m <= 2.0:
            wall.t += 0.1
            screen._tick()
            await pilot.pause()
        frame = screen.robot_frame
        screen.update_status()
        assert frame.people is not None
        assert f"among {len(frame.people)} people" in screen.query_one("StatusBar").status.mode
        view = screen.map_view
        overlay = view.overlay  # the frame the map was last given (the robot may be a frame on)
        assert overlay.people is not None and len(overlay.people) > 0
        codes, _ = view.raster.compose(1, overlay, view.cursor)  # at full scale, every person a square
        drawn = {(int(x), int(y)) for x, y in overlay.people}
        persons = np.argwhere(codes == P.PERSON)
        assert len(persons) > 0 and {(int(c), int(r)) for r, c in persons} <= drawn
        await pilot.press("space")
        assert not screen.clock.running


async def test_before_lunch_the_robot_drives_the_route_alone_and_no_person_is_drawn():
    app = demo_app(10)
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        await pilot.press("space")
        await until(pilot, lambda: screen.robot_frame is not None)
        assert screen.robot_frame.people is None
        assert "people" not in screen.query_one("StatusBar").status.mode

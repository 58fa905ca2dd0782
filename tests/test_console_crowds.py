"""The console among the schedule's crowds: while a crowd is walking, the robot drives among
its people (the trip ``tvo crowd`` measures), the map draws them, the status bar counts them."""

from __future__ import annotations

import numpy as np

from tvo_tui import palette as P

from .console_helpers import FakeWall, demo_app, drive, set_off, settle, until

SIZE = (120, 40)


async def test_at_lunch_the_robot_drives_among_the_crowd_and_the_map_draws_its_people(monkeypatch):
    from tvo_tui.screens import clock_keys

    wall = FakeWall()
    monkeypatch.setattr(clock_keys, "time", wall)  # elapsed time is the test's
    app = demo_app(12)  # the lunch crowd walks 11:30-13:30
    async with app.run_test(size=SIZE) as pilot:
        screen = await set_off(pilot)
        first = screen.robot_frame
        assert first.people is not None and len(first.people) > 0, "the passage is full when it sets off"
        await drive(pilot, wall, 2.0)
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


def _result(closed: dict, open_: dict) -> dict:
    keys = ("trip_s_mean", "stops", "hard_brakes", "people_within_1_2m", "contacts")
    return {
        "variants": {"with": closed, "without": open_},
        "differences": {
            k: {"mean": closed[k] - open_[k], "ci95": [closed[k] - open_[k] - 1, closed[k] - open_[k] + 1]}
            for k in keys
        },
    }


CLOSED = {
    "trip_s_mean": 202.0,
    "stops": 0.0,
    "hard_brakes": 0.5,
    "people_within_1_2m": 12.0,
    "contacts": 0.0,
    "min_gap_m": 0.31,
}
OPEN = {
    "trip_s_mean": 261.0,
    "stops": 23.0,
    "hard_brakes": 32.0,
    "people_within_1_2m": 120.0,
    "contacts": 5.0,
    "min_gap_m": -0.01,
}


def test_the_chart_draws_each_measure_as_two_bars_the_longer_full_width_and_the_difference_with_its_interval():
    from tvo_tui.screens.crowd_test import BAR, bars, chart

    assert bars(202.0, 261.0) == (round(BAR * 202 / 261), BAR)
    assert bars(0.0, 5.0) == (0, BAR) and bars(0.0, 0.0) == (0, 0) and bars(0.01, 100.0) == (1, BAR)
    text = chart(_result(CLOSED, OPEN), "Cafeteria passage", 6).plain
    assert "Cafeteria passage closed against open, 6 pairs of trips among the crowd" in text
    assert f"  open   {'█' * BAR} 261 s" in text and f"  closed {'█' * bars(202, 261)[0]} 202 s" in text
    assert "closed minus open: -59 s (95 % interval -60 to -58)" in text
    assert "smallest gap to a person: closed 0.31 m, open -0.01 m" in text
    one = chart(_result(CLOSED, OPEN), "Cafeteria passage", 1).plain
    assert "a pair of trips" in one and "interval" not in one  # one pair has no spread


async def test_c_runs_the_crowd_test_for_the_selected_closure_in_a_worker_and_shows_the_chart(monkeypatch):
    import tvo_core.crowds.experiment as experiment
    import tvo_tui.screens.console as console
    from tvo_tui.screens.crowd_test import CrowdTestScreen

    asked = {}

    def run_pairs(setup, departures, seeds, *, workers, progress):
        asked.update(closures=[c.id for c in setup.closures], departures=departures, seeds=list(seeds), workers=workers)
        progress(1, 1)
        return ["a pair"]

    monkeypatch.setattr(experiment, "run_pairs", run_pairs)
    monkeypatch.setattr(experiment, "summary", lambda pairs: _result(CLOSED, OPEN))
    monkeypatch.setattr(console, "CROWD_TEST_DEPARTURES", 2)
    app = demo_app(11)  # the lunch crowd next walks at 11:30
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("C")
        assert "Select the closure to test first" in app.notified[-1]
        app.main_screen.go_to_closure("cafeteria")
        await pilot.press("C")
        await until(pilot, lambda: isinstance(app.screen, CrowdTestScreen) and app.screen.result is not None)
        body = str(app.screen.query_one("#crowd-test-body").render())
        assert "Cafeteria passage, lunch crowd closed against open, 4 pairs of trips" in body
        assert asked["closures"] == ["cafeteria"] and asked["workers"] == 1 and asked["seeds"] == [1, 2]
        tz = app.main_screen.session.tz
        assert [f"{d.astimezone(tz):%H:%M}" for d in asked["departures"]] == ["11:30", "11:50"]
        await pilot.press("escape")
        assert not isinstance(app.screen, CrowdTestScreen)


async def test_c_on_a_schedule_without_crowds_says_how_to_add_them(tmp_path):
    from tvo_core.data import SCHEDULES

    app = demo_app(9, schedule=SCHEDULES / "experiment1.yaml")
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        await pilot.press("C")
        assert "no crowds: add 'crowds:'" in app.notified[-1]


async def test_people_walk_on_the_map_whenever_a_crowds_window_is_open_and_only_then():
    app = demo_app(11, 20)  # the lunch crowd walks from 11:30
    async with app.run_test(size=SIZE) as pilot:
        await settle(pilot)
        screen = app.main_screen
        assert screen.walker.people is None and screen.map_view.overlay.people is None
        await pilot.press("right_square_bracket")  # 11:35: the crowd walks, the clock paused
        await until(pilot, lambda: screen.map_view.overlay.people is not None)
        await settle(pilot)
        people = screen.map_view.overlay.people
        assert len(people) > 5
        codes, _ = screen.map_view.raster.compose(1, screen.map_view.overlay, screen.map_view.cursor)
        assert (codes == P.PERSON).any()
        for _ in range(8):  # 13:35: past the window, nobody walks
            await pilot.press("right_square_bracket")
        await until(pilot, lambda: screen.map_view.overlay.people is None)

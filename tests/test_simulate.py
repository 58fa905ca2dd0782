"""Simulated missions: replanning on schedule changes, escaping closures, waiting, safety."""

from __future__ import annotations

import json
import math
from datetime import datetime, timedelta

import numpy as np
import pytest

from tvo_core.maps.geometry import Rect
from tvo_core.maps.grid import OccupancyGrid
from tvo_core.robot.model import PRESETS
from tvo_core.robot.simulate import simulate
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.timeparse import zone
from tvo_core.schedules.windows import AlwaysWindow, OneOffWindow

from .helpers import run_tvo

TZ = zone("Europe/Berlin")
T0 = datetime(2026, 12, 14, 9, 0, tzinfo=TZ)
BOT = PRESETS["turtlebot"]


def ring_map():
    """A 120 x 80 floor (0.05 m/px) with a block in the middle: a short way above, a long one below."""
    data = np.zeros((80, 120), np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    data[20:70, 30:90] = 100
    return OccupancyGrid(data, 0.05)


def run(grid, closures, start, goal, depart=T0, **kw):
    frames = list(simulate(grid, closures, TZ, depart, start, goal, BOT, **kw))
    events = [e for f in frames for e in f.events]
    return frames, events


def assert_never_in_blocked(grid, frames, closures):
    for f in frames:
        cx, cy = int(f.x), int(f.y)
        assert grid.data[cy, cx] != 100, f"at t={f.t_s:.2f} the robot is in a wall at ({cx}, {cy})"
        inside = [c for c in closures if c.shape.contains(cx, cy) and c.active_at(f.at, TZ)]
        assert not inside or any(e.kind == "escape" for g in frames if g.t_s <= f.t_s for e in g.events)


def test_arrives_along_the_short_way():
    grid = ring_map()
    frames, events = run(grid, [], (10, 40), (110, 40))
    assert frames[-1].status == "arrived"
    assert [e.kind for e in events] == ["depart", "arrived"]
    end = frames[-1]
    assert math.hypot(end.x - 110.5, end.y - 40.5) * 0.05 <= 0.1
    assert min(f.y for f in frames) < 20  # over the top of the block
    assert_never_in_blocked(grid, frames, [])


def test_speed_and_acceleration_limits():
    frames, _ = run(ring_map(), [], (10, 40), (110, 40))
    speeds = [f.speed for f in frames]
    assert max(speeds) <= BOT.max_speed + 1e-9
    dt = frames[1].t_s - frames[0].t_s
    assert all(abs(b - a) <= BOT.max_accel * dt + 1e-9 for a, b in zip(speeds, speeds[1:]))


def test_replans_when_a_closure_starts_on_the_way():
    grid = ring_map()
    top = Closure(
        "top", Rect(55, 1, 65, 20), windows=(OneOffWindow(T0 + timedelta(seconds=3), T0 + timedelta(hours=1)),)
    )
    frames, events = run(grid, [top], (10, 40), (110, 40))
    kinds = [e.kind for e in events]
    assert "closures" in kinds and "replan" in kinds and frames[-1].status == "arrived"
    change = next(e for e in events if e.kind == "closures")
    assert change.t_s == pytest.approx(3.0, abs=0.051)
    assert max(f.y for f in frames) > 70  # it went round underneath
    assert_never_in_blocked(grid, frames, [top])


def test_escapes_a_closure_that_starts_over_it():
    grid = ring_map()
    around_start = Closure(
        "spill", Rect(5, 30, 20, 50), windows=(OneOffWindow(T0 + timedelta(seconds=1), T0 + timedelta(hours=1)),)
    )
    # Leave towards the goal on the right, the closure drops over the robot after one second.
    frames, events = run(grid, [around_start], (12, 40), (110, 40))
    escape = [e for e in events if e.kind == "escape"]
    # Driving towards the goal as it opens: it drives on out of the closure, and stops beyond it.
    assert escape and "'spill'" in escape[0].detail and "driving on out of it" in escape[0].detail
    assert frames[-1].status == "arrived"


def test_a_closure_over_a_standing_robot_is_left_by_the_shortest_way_out():
    """Standing (no speed to keep: here it is closed as the robot departs), the robot leaves by
    the way out that leads towards the goal."""
    grid = ring_map()
    around_start = Closure("spill", Rect(5, 30, 20, 50), windows=(OneOffWindow(T0, T0 + timedelta(hours=1)),))
    frames, events = run(grid, [around_start], (12, 40), (110, 40))
    escape = [e for e in events if e.kind == "escape"]
    assert escape and "'spill'" in escape[0].detail and "shortest way out" in escape[0].detail
    assert frames[-1].status == "arrived"


def test_waits_while_cut_off_and_resumes_when_the_window_ends():
    grid = ring_map()
    ends = T0 + timedelta(minutes=10)
    both = [
        Closure("top", Rect(55, 1, 65, 20), windows=(OneOffWindow(T0, ends),)),
        Closure("bottom", Rect(55, 70, 65, 79), windows=(OneOffWindow(T0, ends),)),
    ]
    frames, events = run(grid, both, (10, 40), (110, 40))
    blocked = next(e for e in events if e.kind == "blocked")
    assert "'top'" in blocked.detail and "waiting for the next change at 09:10:00" in blocked.detail
    resume = next(e for e in events if e.kind == "resume")
    assert resume.t_s == pytest.approx(600, abs=0.06)
    assert frames[-1].status == "arrived"
    waiting = [f for f in frames if f.status == "waiting"]
    assert all(abs(f.x - waiting[0].x) < 1e-9 for f in waiting), "it stays put while waiting"


def test_stops_when_the_goal_can_never_be_reached():
    grid = ring_map()
    wall = [Closure("forever", Rect(55, 1, 65, 79), windows=(AlwaysWindow(),))]
    frames, events = run(grid, wall, (10, 40), (110, 40))
    assert frames[-1].status == "stopped"
    assert [e.kind for e in events][-1] == "stopped"


def test_simulate_cli_on_the_lunch_schedule(tmp_path):
    from tvo_core.data import MAPS, SCHEDULES

    out = run_tvo(
        "simulate",
        str(MAPS / "building.yaml"),
        "--schedule",
        str(SCHEDULES / "lunch.yaml"),
        "--at",
        "2026-12-14T11:29:00",
        "--start",
        "S",
        "--goal",
        "G",
        "--json",
        "--trace",
    )
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["arrived"] is True and data["replans"] >= 1
    assert set(data) >= {"arrived", "duration_s", "distance_m", "replans", "events", "trace"}
    kinds = [e["kind"] for e in data["events"]]
    assert kinds[0] == "depart" and "closures" in kinds and kinds[-1] == "arrived"
    t, x, y, theta, escaping = data["trace"][0]
    assert (t, x, y, escaping) == (0.0, 499.5, 82.5, False)  # the start cell's centre
    assert len(data["trace"]) == pytest.approx(data["duration_s"] * 20, abs=2)


def _corridor_map():
    """A straight corridor 20 m x 2 m (0.05 m/px), walls round it."""
    data = np.full((60, 420), 100, np.int8)
    data[10:50, 5:415] = 0
    return OccupancyGrid(data, 0.05)


def _body_seconds(frames, box, radius_px, after_s, until_s=math.inf):
    """How long after ``after_s`` (and before ``until_s``) the robot's disc overlaps ``box``
    ([x1, y1, x2, y2) pixels)."""
    x1, y1, x2, y2 = box
    inside = [
        f.t_s
        for f in frames
        if after_s <= f.t_s < until_s
        and math.hypot(f.x - min(max(f.x, x1), x2), f.y - min(max(f.y, y1), y2)) < radius_px
    ]
    return (max(inside) - after_s) if inside else 0.0


@pytest.mark.parametrize("ahead_m", [0.1, 0.2, 0.3])
def test_a_closure_opening_too_close_ahead_to_stop_short_of_is_driven_through_not_stopped_in(ahead_m):
    """Not even an emergency stop ends with the body clear of it: the robot keeps its speed and
    drives through (the time inside is that of driving on), with no hard brake, then goes on."""
    grid, robot = _corridor_map(), PRESETS["p3dx"]
    free = list(simulate(grid, [], TZ, T0, (20, 30), (400, 30), robot))
    radius = robot.radius / grid.resolution
    cruising = next(f for f in free if f.speed >= robot.max_speed - 0.01 and f.x > 150)
    front = cruising.x + radius + ahead_m / grid.resolution
    box = (math.floor(front) + 1, 10, math.floor(front) + 41, 50)  # 2 m deep, wall to wall
    opens = T0 + timedelta(seconds=cruising.t_s)
    closure = Closure("spill", Rect(*box), windows=(OneOffWindow(opens, opens + timedelta(minutes=1)),))
    frames = list(simulate(grid, [closure], TZ, T0, (20, 30), (400, 30), robot))
    inside = _body_seconds(frames, box, radius, cruising.t_s)
    keep = _body_seconds(free, box, radius, cruising.t_s)
    assert 0 < inside <= 1.2 * keep, (inside, keep)
    speeds = np.array([f.speed for f in frames])
    assert np.all(np.diff(speeds) >= -robot.max_accel * 0.05 - 1e-9), "no braking harder than the normal rate"
    assert any(f.escaping for f in frames) and frames[-1].status == "arrived"


def test_a_closure_opening_far_enough_ahead_to_stop_short_of_is_never_entered():
    grid, robot = _corridor_map(), PRESETS["p3dx"]
    free = list(simulate(grid, [], TZ, T0, (20, 30), (400, 30), robot))
    radius = robot.radius / grid.resolution
    cruising = next(f for f in free if f.speed >= robot.max_speed - 0.01 and f.x > 150)
    stop = sum(max(0.0, cruising.speed - robot.max_decel * 0.05 * k) * 0.05 for k in range(1, 200))
    box_x = math.floor(cruising.x + radius + (stop + 0.15) / grid.resolution)
    box = (box_x, 10, box_x + 40, 50)
    opens = T0 + timedelta(seconds=cruising.t_s)
    closure = Closure("spill", Rect(*box), windows=(OneOffWindow(opens, opens + timedelta(minutes=1)),))
    frames = list(simulate(grid, [closure], TZ, T0, (20, 30), (400, 30), robot))
    assert _body_seconds(frames, box, radius, cruising.t_s, cruising.t_s + 60) == 0.0  # while it is closed


def test_the_p3dx_on_nav2_depot_leaves_a_closure_opening_over_it_as_fast_as_driving_on():
    """The case of issue #29: box [285, 105, 325, 145] opening at 11.5 s and 12 s on the P3-DX's
    trip from (50, 150) to (560, 100); inside at most 1.2 times as long as keeping its speed."""
    from .helpers import MAPS_REAL

    if not MAPS_REAL.is_dir():
        pytest.skip("../shared/maps-real is not present")
    from tvo_core.maps.mapio import load_map

    grid, robot = load_map(MAPS_REAL / "nav2_depot/depot.yaml"), PRESETS["p3dx"]
    free = list(simulate(grid, [], TZ, T0, (50, 150), (560, 100), robot))
    radius = robot.radius / grid.resolution
    box = (285, 105, 325, 145)
    for opens_s in (11.5, 12.0):
        opens = T0 + timedelta(seconds=opens_s)
        closure = Closure("box", Rect(*box), windows=(OneOffWindow(opens, opens + timedelta(hours=1)),))
        frames = list(simulate(grid, [closure], TZ, T0, (50, 150), (560, 100), robot))
        inside, keep = _body_seconds(frames, box, radius, opens_s), _body_seconds(free, box, radius, opens_s)
        assert 0 < inside <= 1.2 * keep, (opens_s, inside, keep)
        assert frames[-1].status == "arrived"

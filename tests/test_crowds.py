"""Crowds: the schedule's ``crowds:``, the pedestrian model against the fundamental diagram, the
robot among people on traces, and the paired experiment (``tvo crowd``)."""

from __future__ import annotations

import json
import math
from datetime import UTC, datetime, timedelta
from pathlib import Path

import numpy as np
import pytest

from tvo_core.cli.main import main
from tvo_core.crowds import walkers as walking
from tvo_core.crowds.experiment import Setup, confidence_interval, run_pairs, summary
from tvo_core.crowds.trip import CLOSE_M, NEAR_M, drive_among
from tvo_core.crowds.walkers import Arrival, Walkers, WalkingSite, arrivals
from tvo_core.maps.grid import OccupancyGrid
from tvo_core.maps.mapio import save_map
from tvo_core.robot.model import PRESETS
from tvo_core.robot.simulate import Mission
from tvo_core.schedules.checking import check_text
from tvo_core.schedules.crowd import Crowd
from tvo_core.schedules.windows import AlwaysWindow

RES = 0.05
T0 = datetime(2026, 12, 14, 12, 0, tzinfo=UTC)


def weidmann(rho: float) -> float:
    """Weidmann (1993): walking speed against density, m/s."""
    return 1.34 * (1 - math.exp(-1.913 * (1 / rho - 1 / 5.4)))


# -- the schedule ------------------------------------------------------------------------------

HEAD = "version: 1\ntimezone: UTC\nplaces:\n  a: [10, 10]\n  b: [90, 10]\nclosures: []\n"


def _check(text: str):
    return check_text(Path("s.yaml"), text.encode(), map_size=(100, 40))


def test_a_crowd_is_read_with_its_ends_rate_speed_and_windows():
    schedule, _, problems = _check(
        HEAD + "crowds:\n  - id: lunch\n    between: [a, [80, 5, 95, 20]]\n    rate: 12\n    one_way: true\n"
        '    speed: [1.2, 0.2]\n    windows:\n      - between: "11:30-13:30"\n'
    )
    assert [p.message for p in problems if p.severity == "error"] == []
    (crowd,) = schedule.crowds
    assert crowd.ends == ((10, 10), (80, 5, 95, 20)) and crowd.rate_per_min == 12 and crowd.one_way
    assert crowd.speed_mps == (1.2, 0.2) and crowd.directions() == (((10, 10), (80, 5, 95, 20)),)
    assert crowd.active_at(datetime(2026, 12, 14, 12, 0, tzinfo=UTC), UTC)
    assert not crowd.active_at(datetime(2026, 12, 14, 14, 0, tzinfo=UTC), UTC)


@pytest.mark.parametrize(
    ("body", "line", "phrase"),
    [
        ("    between: [a, nowhere]\n    rate: 5\n", 9, "'nowhere' is not a place"),
        ("    between: [a, b]\n    rate: 0\n", 10, "rate 0 must be people per minute"),
        ("    between: [a, b]\n    rate: 5\n    speed: [9, 1]\n", 11, "a walking speed is 0.1 to 3 m/s"),
        ("    between: [a, b]\n    rate: 5\n    colour: red\n", 11, "unknown key 'colour' in a crowd"),
        ("    between: [a, [50, 10, 40, 20]]\n    rate: 5\n", 9, "empty or inverted"),
        ("    between: [a, [500, 10]]\n    rate: 5\n", 9, "outside the map"),
    ],
)
def test_tvo_check_names_the_line_of_a_bad_crowd(body, line, phrase):
    _, _, problems = _check(HEAD + "crowds:\n  - id: c\n" + body)
    errors = [p for p in problems if p.severity == "error"]
    assert len(errors) == 1 and phrase in errors[0].message and errors[0].line == line, errors


# -- the pedestrian model ----------------------------------------------------------------------


def _ring(rho: float, seed: int = 0) -> tuple[Walkers, float]:
    """People at density ``rho`` in a ring corridor 2.25 m wide, walking round it."""
    r1, r2 = 8.0, 10.25
    n = int(2 * r2 / RES) + 10
    c = n / 2
    ys, xs = np.mgrid[0:n, 0:n]
    r = np.hypot(xs + 0.5 - c, ys + 0.5 - c) * RES
    site = WalkingSite(OccupancyGrid(np.where((r >= r1) & (r <= r2), 0, 100).astype(np.int8), RES), [(0, 0)])
    theta = np.arctan2(ys + 0.5 - c, xs + 0.5 - c)
    site.gx[0], site.gy[0] = -np.sin(theta), np.cos(theta)
    rng = np.random.default_rng(seed)
    count = int(rho * math.pi * (r2**2 - r1**2))
    radius = np.sqrt(rng.uniform((r1 + 0.25) ** 2, (r2 - 0.25) ** 2, count))
    angle = rng.uniform(0, 2 * math.pi, count)
    v0 = np.clip(rng.normal(1.34, 0.26, count), 0.82, 1.86)
    plan = [
        Arrival(
            k,
            0.0,
            c * RES + radius[k] * math.cos(angle[k]),
            c * RES + radius[k] * math.sin(angle[k]),
            (0, 0),
            float(v0[k]),
            0.23,
        )
        for k in range(count)
    ]
    people = Walkers(site, plan)
    people._leave = lambda t_s: None  # round and round: nobody arrives  # type: ignore[method-assign]
    return people, c * RES


@pytest.mark.parametrize("rho", [0.5, 1.0, 2.0])
def test_walking_speed_against_density_is_weidmanns_within_0_2_m_per_s(rho):
    people, centre = _ring(rho)
    dt, speeds = 0.05, []
    for k in range(int(50 / dt)):
        people.step(k * dt, dt)
        if k * dt >= 25:  # past the start-up
            dx, dy = people.pos[:, 0] - centre, people.pos[:, 1] - centre
            speeds.append(np.mean((-dy * people.vel[:, 0] + dx * people.vel[:, 1]) / np.hypot(dx, dy)))
    assert abs(np.mean(speeds) - weidmann(rho)) <= 0.2, (np.mean(speeds), weidmann(rho))


def test_nobody_overlaps_another_by_more_than_5_cm_and_a_seed_gives_the_same_walk():
    runs = []
    for _ in range(2):
        people, _ = _ring(1.5, seed=3)
        worst = 0.0
        for k in range(400):
            people.step(k * 0.05, 0.05)
            if k < 100:  # set down at random, some overlapping: they part in the first seconds
                continue
            d = np.hypot(*(people.pos[:, None, :] - people.pos[None, :, :]).transpose(2, 0, 1))
            np.fill_diagonal(d, np.inf)
            worst = max(worst, float((people.rad[:, None] + people.rad[None, :] - d).max()))
        runs.append(people.pos.copy())
        assert worst <= 0.05, worst
    assert np.array_equal(runs[0], runs[1])


# -- the robot among people --------------------------------------------------------------------


def _corridor() -> OccupancyGrid:
    """A corridor 30 m x 3 m with a side loop (so a closure in the middle has a way round)."""
    h, w = 200, 600
    data = np.full((h, w), 100, np.int8)
    data[20:80, 10:590] = 0  # the main corridor, 3 m wide
    data[140:180, 10:590] = 0  # the way round, 2 m wide
    data[20:180, 10:50] = 0
    data[20:180, 550:590] = 0
    return OccupancyGrid(data, RES)


CROWD = Crowd("c", ((60, 50), (540, 50)), 40.0, (AlwaysWindow(),))


def _trip(closures=(), seed=1, trace=True):
    grid, robot = _corridor(), PRESETS["turtlebot"]
    site = WalkingSite(grid, list(CROWD.ends))
    mission = Mission(grid, closures, (520, 60), robot)
    plan = arrivals(site, (CROWD,), seed, T0 - timedelta(seconds=30), 400, UTC)
    people = Walkers(site, plan)
    record = drive_among(grid, mission, tuple(closures), UTC, T0, (30, 40), people, 30.0, limit_s=300, trace=trace)
    return grid, robot, mission, record


def test_the_robots_disc_keeps_off_walls_and_its_limits_hold_on_the_trace_and_every_contact_is_counted():
    grid, robot, mission, record = _trip()
    assert record.arrived and record.people_within_1_2m > 0  # it met people
    frames = np.array(record.frames)
    walls = grid.blocked()
    from scipy import ndimage

    clearance = ndimage.distance_transform_edt(~walls) * RES
    for _, x, y, _ in frames:
        assert clearance[int(y), int(x)] >= robot.radius  # the whole disc in free space
    t, x, y, theta = frames.T
    step = np.hypot(np.diff(x), np.diff(y)) * RES / np.diff(t)
    assert step.max() <= robot.max_speed + 1e-6
    assert np.abs(np.diff(step) / np.diff(t)[1:]).max() <= robot.max_decel + 1e-6
    turn = np.abs((np.diff(theta) + math.pi) % (2 * math.pi) - math.pi) / np.diff(t)
    assert turn.max() <= robot.max_turn_rate + 1e-6
    # The metrics, worked out again from the trace.
    gaps = []
    for (_, rx, ry, _), people in zip(record.frames, record.people):
        gaps.append({i: math.hypot(px - rx, py - ry) * RES - 0.23 - robot.radius for i, px, py in people})
    smallest = min(min(g.values()) for g in gaps if g)
    assert record.min_gap_m == pytest.approx(smallest, abs=1e-9)
    assert record.people_within_1_2m == len({i for g in gaps for i, v in g.items() if v < NEAR_M})
    assert record.people_within_0_5m == len({i for g in gaps for i, v in g.items() if v < CLOSE_M})
    assert record.contacts == len({i for g in gaps for i, v in g.items() if v < 0})
    assert record.person_seconds_within_1_2m == pytest.approx(sum(v < NEAR_M for g in gaps for v in g.values()) * 0.05)


def test_the_same_seed_sets_off_the_same_people_whatever_the_robot_does():
    grid = _corridor()
    site = WalkingSite(grid, list(CROWD.ends))
    first = arrivals(site, (CROWD,), 7, T0, 120, UTC)
    again = arrivals(site, (CROWD,), 7, T0, 120, UTC)
    other = arrivals(site, (CROWD,), 8, T0, 120, UTC)
    assert first == again and first != other
    assert len(first) == pytest.approx(2 * 40 * 2, rel=0.35)  # both ways, 2 minutes at 40 a minute


# -- the experiment ----------------------------------------------------------------------------


def test_the_confidence_interval_agrees_with_a_plain_percentile_bootstrap():
    values = np.random.default_rng(5).normal(3.0, 2.0, 40)
    lo, hi = confidence_interval(values, seed=1)
    rng = np.random.default_rng(2)
    means = values[rng.integers(0, len(values), (20000, len(values)))].mean(axis=1)
    ref_lo, ref_hi = np.percentile(means, [2.5, 97.5])
    assert lo == pytest.approx(ref_lo, abs=0.1) and hi == pytest.approx(ref_hi, abs=0.1)
    assert confidence_interval(np.array([2.0, 2.0, 2.0])) == (2.0, 2.0)


def test_closing_the_crowded_corridor_keeps_the_robot_away_from_people(tmp_path):
    from tvo_core.maps.geometry import Rect
    from tvo_core.schedules.closure import Closure

    grid, robot = _corridor(), PRESETS["turtlebot"]
    closure = Closure("corridor", Rect(280, 20, 320, 80), "", (AlwaysWindow(),))
    setup = Setup(grid, (CROWD,), (closure,), UTC, (30, 40), (520, 60), robot)
    pairs = run_pairs(setup, [T0], [1, 2], workers=1)
    report = summary(pairs)
    with_, without = report["variants"]["with"], report["variants"]["without"]
    assert with_["person_seconds_within_1_2m"] < without["person_seconds_within_1_2m"]
    assert with_["stops"] <= without["stops"] and with_["min_gap_m"] >= without["min_gap_m"]
    d = report["differences"]["person_seconds_within_1_2m"]
    assert d["ci95"][0] <= d["mean"] <= d["ci95"][1] < 0
    for pair in pairs:  # paired: the same people set off in both variants
        assert pair.runs["with"]["arrived"] == pair.runs["without"]["arrived"] == 1.0


def test_tvo_crowd_reports_both_variants_and_the_differences_as_json(tmp_path, capsys):
    save_map(_corridor(), tmp_path / "corridor")
    (tmp_path / "s.yaml").write_text(
        "version: 1\ntimezone: UTC\nmap: corridor.yaml\nplaces:\n  S: [30, 40]\n  G: [520, 60]\n"
        "  west: [60, 50]\n  east: [540, 50]\n"
        'closures:\n  - id: middle\n    rect: [280, 20, 320, 80]\n    windows:\n      - between: "11:00-14:00"\n'
        'crowds:\n  - id: people\n    between: [west, east]\n    rate: 30\n    windows:\n      - between: "11:00-14:00"\n'
    )
    code = main(
        [
            "crowd",
            str(tmp_path / "s.yaml"),
            "--start",
            "S",
            "--goal",
            "G",
            "--from",
            "2026-12-14T12:00",
            "--to",
            "2026-12-14T12:05",
            "--seeds",
            "1",
            "--workers",
            "1",
            "--sweep",
            "0.5",
            "--json",
        ]
    )
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["runs"] == 1 and out["seeds"] == [1]
    names = {
        "trip_s_mean",
        "trip_s_p95",
        "stops",
        "hard_brakes",
        "min_gap_m",
        "people_within_0_5m",
        "people_within_1_2m",
        "person_seconds_within_1_2m",
        "contacts",
        "pedestrian_delay_s",
    }
    assert names <= set(out["variants"]["with"]) and names <= set(out["variants"]["without"])
    assert names - {"trip_s_p95"} <= set(out["differences"])
    assert all(set(v) == {"mean", "ci95"} for v in out["differences"].values())
    assert [row["factor"] for row in out["sweep"]] == [0.5] and out["sweep"][0]["rates_per_min"] == [15.0]
    assert "detour_quicker_from_factor" in out


def test_tvo_crowd_on_a_schedule_without_crowds_says_so(tmp_path, capsys):
    save_map(_corridor(), tmp_path / "corridor")
    (tmp_path / "s.yaml").write_text("version: 1\ntimezone: UTC\nmap: corridor.yaml\nclosures: []\n")
    code = main(["crowd", str(tmp_path / "s.yaml"), "--start", "30,40", "--goal", "520,60"])
    assert code == 2 and "no crowds" in capsys.readouterr().err


def test_the_model_parameters_are_named_in_one_place():
    assert set(walking.PARAMETERS) >= {"tau_s", "a_mps2", "b_m", "lambda", "lookahead_s"}


def test_nobody_sets_off_inside_the_robot_they_wait_until_it_has_moved_on():
    grid = _corridor()
    site = WalkingSite(grid, list(CROWD.ends))
    person = Arrival(0, 0.0, 3.0, 2.5, CROWD.ends[1], 1.3, 0.23)
    people = Walkers(site, [person])
    robot_there = np.array([3.1, 2.5, 0.0, 0.0, 0.177])
    people.step(0.0, 0.05, robot_there)
    assert len(people.ids) == 0 and people.waiting == [person]
    assert 0 in people.finish_estimates(0.05)  # held back, and counted as delayed
    people.step(0.05, 0.05, np.array([6.0, 2.5, 0.0, 0.0, 0.177]))  # the robot has moved on
    assert list(people.ids) == [0] and people.waiting == []


@pytest.mark.parametrize("seed", range(6))
def test_the_robot_keeps_to_its_legs_and_arrives_whatever_stops_it_on_the_way(seed):
    """Stopped and slowed at random by the zones, the controller never leaves the polyline of its
    waypoints (a bug once let it run past a waypoint it had come within a micrometre of, on through
    the walls) and ends on the last one."""
    from tvo_core.crowds.trip import _Robot
    from tvo_core.robot.simulate import Route

    rng = np.random.default_rng(seed)
    points = np.cumsum(rng.uniform(-40, 40, (6, 2)), axis=0) + 500
    grid = OccupancyGrid(np.zeros((10, 10), np.int8), RES)
    robot = _Robot(grid, PRESETS["turtlebot"], (int(points[0, 0]), int(points[0, 1])), 0.05)
    robot.x, robot.y = points[0] * RES
    robot.follow(Route(points.astype(np.int64), points, 0, 0.0))
    legs = points * RES
    for _ in range(20000):
        cap = rng.choice([0.0, math.inf, 0.21], p=[0.05, 0.85, 0.1])
        robot.step(cap, emergency=cap == 0.0)
        on_a_leg = min(_to_segment(robot.x, robot.y, legs[k], legs[k + 1]) for k in range(len(legs) - 1))
        assert on_a_leg < 1e-6
        if robot.done:
            break
    assert robot.done and math.hypot(robot.x - legs[-1, 0], robot.y - legs[-1, 1]) < 1e-9


def _to_segment(x, y, a, b) -> float:
    d = b - a
    t = min(max(((x - a[0]) * d[0] + (y - a[1]) * d[1]) / max(float(d @ d), 1e-12), 0.0), 1.0)
    return math.hypot(x - a[0] - t * d[0], y - a[1] - t * d[1])


def test_a_robot_a_hair_short_of_a_corner_stops_and_turns_there():
    """The case the lunch run met: still moving, within a micrometre of a waypoint where the
    route turns. It must stop and turn at the corner, not drive on along its old heading."""
    from tvo_core.crowds.trip import _Robot
    from tvo_core.robot.simulate import Route

    points = np.array([[100.0, 100.0], [120.0, 100.0], [120.0, 130.0]])
    grid = OccupancyGrid(np.zeros((10, 10), np.int8), RES)
    robot = _Robot(grid, PRESETS["turtlebot"], (100, 100), 0.05)
    robot.follow(Route(points.astype(np.int64), points, 0, 0.0))
    robot.waypoints.pop(0)
    robot.x, robot.y, robot.theta, robot.v, robot.turning = 120 * RES - 5e-7, 100 * RES, 0.0, 0.025, False
    legs = points * RES
    for _ in range(2000):
        robot.step(math.inf, emergency=False)
        assert min(_to_segment(robot.x, robot.y, legs[k], legs[k + 1]) for k in range(2)) < 1e-6
        if robot.done:
            break
    assert robot.done


def test_the_consoles_trip_among_a_crowd_is_the_experiments_trip_frame_for_frame():
    """What the console draws (:func:`among_people`) is the trip ``tvo crowd`` measures: the same
    robot and people, step by step, from the same seed and departure."""
    from tvo_core.crowds.live import among_people
    from tvo_core.crowds.walkers import walking_site, warmup_for

    grid, robot = _corridor(), PRESETS["turtlebot"]
    site = walking_site(grid, (CROWD,))
    frames = list(among_people(grid, (), UTC, T0, (30, 40), (520, 60), robot, (CROWD,), seed=3, site=site))
    assert frames[-1].status == "arrived" and frames[0].events[0].kind == "depart"
    assert all(f.people is not None for f in frames) and max(len(f.people) for f in frames) > 5
    warmup = warmup_for(site, (CROWD,))
    free = Mission(grid, (), (520, 60), robot).route((30.5, 40.5), ())
    limit = 2.0 * free.length * RES / robot.max_speed + 180.0
    plan = arrivals(site, (CROWD,), 3, T0 - timedelta(seconds=warmup), warmup + limit, UTC)
    record = drive_among(
        grid,
        Mission(grid, (), (520, 60), robot),
        (),
        UTC,
        T0,
        (30, 40),
        Walkers(site, plan),
        warmup,
        limit_s=limit,
        trace=True,
    )
    assert len(record.frames) == len(frames)
    for (t, x, y, theta), frame, people in zip(record.frames, frames, record.people):
        assert (round(frame.t_s, 3), frame.x, frame.y) == (t, x, y) and abs(frame.theta - theta) < 1e-9
        assert np.allclose(frame.people, [(px, py) for _, px, py in people])
    speeds = np.array([f.speed for f in frames])
    assert speeds.max() <= robot.max_speed + 1e-9 and (speeds < 0.5 * robot.max_speed).sum() > 0  # it slowed for people

"""Safety with the robot's body, proven on traces: the whole disc stays clear of walls and of
active closures, and every limit of the robot holds at every control step.

Distances are from the robot's centre to each cell's *square*, never to its centre.
"""

from __future__ import annotations

import math
from datetime import datetime, timedelta

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tvo_core.data import MAPS, SCHEDULES
from tvo_core.maps.geometry import Rect
from tvo_core.maps.grid import OccupancyGrid
from tvo_core.maps.mapio import load_map
from tvo_core.maps.polygon import shape_mask
from tvo_core.planning.footprint import blocks, grow_rect, inflate, square_distance
from tvo_core.planning.gaps import gaps_used, seal
from tvo_core.planning.planner import plan
from tvo_core.planning.sight import visible
from tvo_core.planning.with_closures import closed
from tvo_core.robot.model import CLEARANCE_MARGIN, PRESETS, RobotModel
from tvo_core.robot.simulate import Frame, simulate
from tvo_core.schedules.checking import load_schedule
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.timeparse import zone
from tvo_core.schedules.windows import AlwaysWindow, OneOffWindow

from .helpers import fuzz_examples

TZ = zone("UTC")
T0 = datetime(2026, 12, 14, 9, 0, tzinfo=TZ)
MM = 0.001


def point_to_squares(x: float, y: float, cells: np.ndarray) -> float:
    """Distance from the point (x, y) (pixels) to the nearest of ``cells`` ((N, 2) [x, y] squares)."""
    if len(cells) == 0:
        return math.inf
    dx = np.maximum(0.0, np.maximum(cells[:, 0] - x, x - (cells[:, 0] + 1)))
    dy = np.maximum(0.0, np.maximum(cells[:, 1] - y, y - (cells[:, 1] + 1)))
    return float(np.hypot(dx, dy).min())


def point_to_rect(x: float, y: float, r: Rect) -> float:
    return math.hypot(max(0.0, r.x1 - x, x - r.x2), max(0.0, r.y1 - y, y - r.y2))


def point_to_shape(x: float, y: float, shape, width: int, height: int) -> float:
    """A rect in closed form; any other shape through the cells it covers, square by square."""
    if isinstance(shape, Rect):
        return point_to_rect(x, y, shape)
    return point_to_squares(x, y, np.argwhere(shape_mask(shape, width, height))[:, ::-1])


def check_trace(grid: OccupancyGrid, closures: list[Closure], frames: list[Frame], robot: RobotModel) -> None:
    """Every sample's disc clear of walls and active closures by at least 1 mm, and every limit held."""
    res = grid.resolution
    blocked = grid.blocked()
    reach = int(math.ceil(robot.radius / res)) + 3  # walls further than this cannot touch the disc
    # Each closure's windows over the trace, worked out once (asking at every sample walks cron
    # afresh each time): a sample is in a window as Closure.active_at says, s <= at < e.
    windows = (
        [c.occurrences(frames[0].at, frames[-1].at + timedelta(seconds=1), TZ) for c in closures] if frames else []
    )
    for f in frames:
        x0, y0 = max(0, int(f.x) - reach), max(0, int(f.y) - reach)
        window = blocked[y0 : int(f.y) + reach + 1, x0 : int(f.x) + reach + 1]
        near = np.argwhere(window)[:, ::-1] + (x0, y0)
        clearance = min(point_to_squares(f.x, f.y, near) * res, reach * res) - robot.radius
        assert clearance >= MM, f"t={f.t_s:.2f}: the disc is {clearance * 1000:.1f} mm from a wall"
        if not f.escaping:
            for c, open_ in zip(closures, windows):
                if any(start <= f.at < end for start, end in open_):
                    gap = point_to_shape(f.x, f.y, c.shape, grid.width, grid.height) * res - robot.radius
                    assert gap >= MM, f"t={f.t_s:.2f}: the disc is {gap * 1000:.1f} mm from closure {c.id!r}"
    dt = frames[1].t_s - frames[0].t_s if len(frames) > 1 else 0.05
    xs = np.array([f.x for f in frames]) * res
    ys = np.array([f.y for f in frames]) * res
    theta = np.unwrap(np.array([f.theta for f in frames]))
    moving = np.array([f.t_s for f in frames])
    steady = np.isclose(np.diff(moving), dt)  # skip the jumps made while waiting for a window
    speed = np.hypot(np.diff(xs), np.diff(ys)) / dt
    rate = np.diff(theta) / dt
    tol = 1e-6
    assert (speed[steady] <= robot.max_speed + tol).all()
    assert (np.abs(rate[steady]) <= robot.max_turn_rate + tol).all()
    both = steady[1:] & steady[:-1]
    dv = np.diff(speed) / dt
    dw = np.diff(rate) / dt
    assert (dv[both] <= robot.max_accel + tol).all(), f"accel {dv[both].max()}"
    assert (-dv[both] <= robot.max_decel + tol).all(), f"decel {(-dv[both]).max()}"
    hard = both & (-dv > robot.max_accel + tol)
    escaping = np.array([f.escaping for f in frames[2:]])
    assert (escaping[hard]).all(), "braking beyond the normal rate happens only in an emergency"
    assert (np.abs(dw[both]) <= robot.max_angular_accel + tol).all(), f"angular accel {np.abs(dw[both]).max()}"
    # A spin in place never moves the centre; a straight never turns: no corner is cut.
    assert ((speed[steady] < tol) | (np.abs(rate[steady]) < tol)).all()


# -- the rule itself ----------------------------------------------------------------------------


@settings(max_examples=fuzz_examples(40), deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(0.2, 4.5))
def test_inflation_is_the_squares_rule(seed, radius):
    rng = np.random.default_rng(seed)
    blocked = rng.random((14, 16)) < 0.08
    grown = inflate(blocked, radius)
    occupied = [tuple(p) for p in np.argwhere(blocked)[:, ::-1]]
    for y in range(blocked.shape[0]):
        for x in range(blocked.shape[1]):
            nearest = min((square_distance((x, y), o) for o in occupied), default=math.inf)
            assert grown[y, x] == (nearest <= radius), (x, y, nearest, radius)


@settings(max_examples=fuzz_examples(60), deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.one_of(st.floats(0.05, 12.0), st.integers(1, 12).map(float), st.integers(1, 144).map(math.sqrt)),
)
def test_inflating_by_rows_gives_the_distance_transforms_cells(seed, radius):
    """The row-shift dilation (small bodies) against one Euclidean distance transform (the
    rule as first written, still used for large ones), radii on a lattice distance included."""
    from scipy.ndimage import binary_dilation, distance_transform_edt

    rng = np.random.default_rng(seed)
    blocked = rng.random((37, 41)) < rng.uniform(0.002, 0.05)
    blocked[rng.integers(37), :] |= rng.random() < 0.3  # a wall across, now and then
    around = binary_dilation(blocked, structure=np.ones((3, 3), bool))
    want = distance_transform_edt(~around) <= radius if blocked.any() else blocked
    assert np.array_equal(inflate(blocked, radius), want)


@settings(max_examples=fuzz_examples(40), deadline=None)
@given(st.integers(0, 30), st.integers(0, 30), st.integers(1, 8), st.integers(1, 8), st.floats(0.0, 4.0))
def test_a_closure_grows_by_the_same_rule(x, y, w, h, radius):
    rect = Rect(x, y, x + w, y + h)
    as_cells = np.zeros((40, 40), bool)
    as_cells[rect.clipped(40, 40).slices()] = True
    out = np.zeros((40, 40), bool)
    grow_rect(out, rect, radius)
    assert np.array_equal(out, inflate(as_cells, radius) if radius > 0 else as_cells)
    probes = [(0, 0), (x, y), (x + w, y + h), (min(39, x + w + 2), y), (x, min(39, y + h + 3))]
    assert all(blocks(rect, cell, radius) == out[cell[1], cell[0]] for cell in probes), "the one-cell test agrees"


@settings(max_examples=fuzz_examples(60), deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.floats(0.01, 11.99),
    st.floats(0.01, 11.99),
    st.floats(0.01, 11.99),
    st.floats(0.01, 11.99),
)
def test_line_of_sight_sees_every_cell_the_segment_touches(seed, x0, y0, x1, y1):
    blocked = np.random.default_rng(seed).random((12, 12)) < 0.15
    t = np.linspace(0.0, 1.0, 4001)
    xs, ys = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
    touched = blocked[np.floor(ys).astype(int), np.floor(xs).astype(int)].any()
    seen = visible(blocked, (x0, y0), (x1, y1))
    if touched:
        assert not seen
    assert visible(blocked, (x0, y0), (x1, y1)) == visible(blocked, (x0, y0), (x1, y1), compiled=False)


def test_a_segment_through_a_corner_between_two_blocks_is_blocked():
    blocked = np.zeros((4, 4), bool)
    blocked[1, 2] = blocked[2, 1] = True  # two blocks touching at the corner (2, 2)
    assert not visible(blocked, (1.5, 1.5), (2.5, 2.5))
    assert visible(blocked, (0.5, 0.5), (0.5, 3.5))


# -- random missions ------------------------------------------------------------------------------


def random_site(seed: int) -> tuple[OccupancyGrid, np.random.Generator]:
    rng = np.random.default_rng(seed)
    data = np.zeros((70, 90), np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    for _ in range(int(rng.integers(0, 4))):
        x, y = int(rng.integers(15, 70)), int(rng.integers(12, 50))
        data[y : y + int(rng.integers(3, 12)), x : x + int(rng.integers(3, 12))] = 100
    return OccupancyGrid(data, 0.05), rng


def free_cell(safe: np.ndarray, rng: np.random.Generator) -> tuple[int, int]:
    ys, xs = np.nonzero(~safe)
    i = int(rng.integers(len(xs)))
    return int(xs[i]), int(ys[i])


@pytest.mark.parametrize("preset", ["turtlebot", "p3dx"])
@settings(max_examples=fuzz_examples(10), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_random_missions_keep_the_disc_clear_and_the_limits(preset, seed):
    robot = PRESETS[preset]
    grid, rng = random_site(seed)
    safe = inflate(grid.blocked(), robot.planning_radius / grid.resolution)
    start, goal = free_cell(safe, rng), free_cell(safe, rng)
    closures = []
    for i in range(int(rng.integers(0, 4))):
        x, y = int(rng.integers(1, 80)), int(rng.integers(1, 60))
        opens = T0 + timedelta(seconds=float(rng.uniform(0, 12)))
        if i == 0 and rng.random() < 0.5:  # one drops right over the robot's start
            x, y, opens = max(1, start[0] - 4), max(1, start[1] - 4), T0 + timedelta(seconds=0.5)
        rect = Rect(x, y, min(89, x + int(rng.integers(3, 15))), min(69, y + int(rng.integers(3, 15))))
        closures.append(
            Closure(f"c{i}", rect, windows=(OneOffWindow(opens, opens + timedelta(seconds=float(rng.uniform(3, 40)))),))
        )
    frames = list(simulate(grid, closures, TZ, T0, start, goal, robot, limit_s=600))
    assert frames[-1].status in ("arrived", "stopped")
    check_trace(grid, closures, frames, robot)
    if frames[-1].status == "arrived":
        end = frames[-1]
        assert math.hypot(end.x - (goal[0] + 0.5), end.y - (goal[1] + 0.5)) < 1e-6


# -- the reproductions from the issue, as regressions ----------------------------------------


@pytest.mark.parametrize(
    "schedule_name, map_name, preset, depart",
    [
        ("lunch.yaml", "building.yaml", "turtlebot", (11, 29)),  # was 6.6 cm inside a wall at t = 134 s
        ("experiment1.yaml", "lab.yaml", "p3dx", (9, 5)),  # came within 0.2445 m with a 0.267 m radius
        ("lunch-polygon.yaml", "building.yaml", "turtlebot", (11, 29)),  # a slanted polygon closes on the way
    ],
)
def test_the_paper_routes_keep_the_disc_clear_of_every_wall(schedule_name, map_name, preset, depart):
    schedule = load_schedule(SCHEDULES / schedule_name)
    grid = load_map(MAPS / map_name)
    robot = PRESETS[preset]
    at = datetime(2026, 12, 14, *depart, tzinfo=schedule.tz)
    places = schedule.places
    frames = list(simulate(grid, schedule.closures, schedule.tz, at, places["S"], places["G"], robot))
    assert frames[-1].status == "arrived"
    check_trace(grid, list(schedule.closures), frames, robot)


def test_a_closure_that_opens_over_the_robot_is_left_towards_the_goal_and_briefly():
    data = np.zeros((60, 200), np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    grid = OccupancyGrid(data, 0.05)
    robot = PRESETS["turtlebot"]
    spill = Closure(
        "spill", Rect(20, 10, 50, 50), windows=(OneOffWindow(T0 + timedelta(seconds=1), T0 + timedelta(hours=1)),)
    )
    frames = list(simulate(grid, [spill], TZ, T0, (25, 30), (190, 30), robot))
    events = [e for f in frames for e in f.events]
    assert frames[-1].status == "arrived"
    assert [e.kind for e in events].count("escape") == 1
    escaping = [f for f in frames if f.escaping]
    assert escaping and escaping[-1].x > 50, "it left by the side that faces the goal"
    assert escaping[-1].t_s - escaping[0].t_s < 4.0
    assert not [e for e in events if e.kind == "stop"], "no emergency stop"
    check_trace(grid, [spill], frames, robot)


def test_every_limit_is_in_the_simulate_json_and_the_margin_is_stated():
    robot = PRESETS["p3dx"]
    assert robot.as_json() == {
        "name": "Pioneer P3-DX",
        "radius_m": 0.267,
        "max_speed_mps": 1.2,
        "max_accel_mps2": 0.3,
        "max_decel_mps2": 1.0,
        "max_angular_speed_rps": pytest.approx(math.radians(100)),
        "max_angular_accel_rps2": pytest.approx(math.radians(100)),
    }
    assert robot.planning_radius == pytest.approx(0.267 + CLEARANCE_MARGIN)


# -- closures that leak --------------------------------------------------------------------------


def corridor() -> np.ndarray:
    walls = np.ones((30, 80), bool)
    walls[10:21, :] = False  # a corridor of 11 cells (0.55 m), rows 10..20
    return walls


def test_a_closure_one_pixel_short_of_the_wall_leaks_and_sealing_it_closes_the_corridor():
    walls = corridor()
    short = Closure("x", Rect(40, 12, 44, 21), windows=(AlwaysWindow(),))  # rows 10, 11 left open
    path = plan(closed(walls, [short]), (5, 15), (75, 15))
    found = gaps_used(walls, [short], path.cells, 0.05)
    assert [str(g) for g in found] == ["closure 'x' leaves a 0.10 m gap at its north end; the route passes through it"]
    sealed = seal(walls, short, 0.05)
    assert sealed == Rect(40, 10, 44, 21)
    from tvo_core.errors import NoPathError

    with pytest.raises(NoPathError):
        plan(closed(walls, [Closure("x", sealed)]), (5, 15), (75, 15))


def test_no_gap_is_reported_where_the_route_does_not_use_it_or_there_is_no_wall():
    walls = corridor()
    open_hall = np.zeros((60, 80), bool)
    sealed = Closure("x", Rect(40, 10, 44, 21))
    around = plan(closed(open_hall, [Closure("y", Rect(40, 10, 44, 21))]), (5, 15), (75, 15))
    assert gaps_used(open_hall, [Closure("y", Rect(40, 10, 44, 21))], around.cells, 0.05) == []
    assert gaps_used(walls, [sealed], np.array([[5, 15]]), 0.05) == []


def test_tvo_plan_warns_about_a_leaking_closure(tmp_path):
    import json

    from tvo_core.maps.mapio import save_map

    from .helpers import run_tvo

    data = np.where(corridor(), 100, 0).astype(np.int8)
    save_map(OccupancyGrid(data, 0.05), tmp_path / "corridor")
    (tmp_path / "s.yaml").write_text(
        "version: 1\ntimezone: UTC\nmap: corridor.yaml\nplaces: {A: [5, 15], B: [75, 15]}\n"
        "closures:\n  - id: works\n    rect: [40, 12, 44, 21]\n    windows:\n      - always: true\n"
    )
    args = [
        "plan",
        str(tmp_path / "corridor.yaml"),
        "--schedule",
        str(tmp_path / "s.yaml"),
        "--at",
        "2026-12-14T09:00",
        "--start",
        "A",
        "--goal",
        "B",
    ]
    text = run_tvo(*args, "--radius", "0")
    assert text.returncode == 0
    assert "warning: closure 'works' leaves a 0.10 m gap at its north end; the route passes through it" in text.stderr
    data_out = json.loads(run_tvo(*args, "--radius", "0", "--json").stdout)
    assert data_out["gaps"] == [{"closure": "works", "side": "north", "width_m": 0.1, "sealed": [40, 10, 44, 21]}]
    # The TurtleBot does not fit through 10 cm: for its body the corridor is closed.
    robot = run_tvo(*args, "--robot", "turtlebot")
    assert robot.returncode == 1 and "'works'" in robot.stderr


def test_the_trace_does_not_repeat_its_last_sample():
    import json

    from .helpers import run_tvo

    out = run_tvo(
        "simulate",
        str(MAPS / "lab.yaml"),
        "--schedule",
        str(SCHEDULES / "experiment1.yaml"),
        "--at",
        "2026-12-14T09:25",
        "--start",
        "S",
        "--goal",
        "G",
        "--json",
        "--trace",
    )
    trace = json.loads(out.stdout)["trace"]
    times = [sample[0] for sample in trace]
    assert len(times) == len(set(times)), "one sample per control step"


def test_simulate_trace_says_which_frames_are_an_escape(tmp_path, capsys):
    """The README's promise: each ``--trace`` frame carries ``escaping``, true while the robot
    leaves a closure that opened over it (and only then)."""
    import json

    from tvo_core.cli.main import main
    from tvo_core.maps.mapio import save_map

    data = np.zeros((60, 200), np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    save_map(OccupancyGrid(data, 0.05), tmp_path / "hall")
    schedule = tmp_path / "spill.yaml"
    opens = (T0 + timedelta(seconds=1)).astimezone(TZ)
    schedule.write_text(
        f"version: 1\ntimezone: {TZ.key}\nmap: hall.yaml\nclosures:\n  - id: spill\n    rect: [20, 10, 50, 50]\n"
        f"    windows:\n      - start: {opens.strftime('%Y-%m-%dT%H:%M:%S')}\n        duration: 1h\n"
    )
    at = T0.astimezone(TZ).strftime("%Y-%m-%dT%H:%M:%S")
    code = main(["simulate", str(schedule), "--start", "25,30", "--goal", "190,30", "--at", at, "--json", "--trace"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["arrived"]
    assert all(len(row) == 5 and isinstance(row[4], bool) for row in out["trace"])
    escaping = [row for row in out["trace"] if row[4]]
    assert escaping and escaping[0][0] >= 1.0, "none before the closure opens"
    assert escaping[-1][1] > 50 and not out["trace"][-1][4], "out of it on the goal's side, and not at the end"


def test_a_closure_opening_over_the_driving_robot_is_driven_out_of_not_stopped_in():
    """The paper's lunch closure opens over the TurtleBot (departing 11:27:41): it keeps its
    speed out of the closure and stops beyond it at its normal rate, 1.15 s inside instead of
    2.85 s braking to a standstill among the people first; the trace stays safe."""
    schedule = load_schedule(SCHEDULES / "lunch.yaml")
    grid = load_map(MAPS / "building.yaml")
    robot = PRESETS["turtlebot"]
    at = datetime(2026, 12, 14, 11, 27, 41, tzinfo=schedule.tz)
    places = schedule.places
    frames = list(simulate(grid, schedule.closures, schedule.tz, at, places["S"], places["G"], robot))
    assert frames[-1].status == "arrived"
    escaping = [f for f in frames if f.escaping]
    assert escaping and escaping[-1].t_s - escaping[0].t_s < 1.5
    assert min(f.speed for f in escaping) > 0.9 * escaping[0].speed, "no braking while inside"
    events = [e for f in frames for e in f.events]
    assert any(e.kind == "escape" and "driving on out of it" in e.detail for e in events)
    check_trace(grid, list(schedule.closures), frames, robot)


def test_a_shared_body_is_one_per_map_content_and_radius():
    from tvo_core.planning import footprint
    from tvo_core.planning.footprint import BodyGrid

    cells = np.zeros((20, 20), np.int8)
    cells[10, 5] = 100
    grid = OccupancyGrid(cells.copy(), 0.05)
    body = BodyGrid.shared(grid, 0.1)
    assert BodyGrid.shared(OccupancyGrid(cells.copy(), 0.05), 0.1) is body  # another load, the same cells
    assert BodyGrid.shared(grid, 0.15) is not body
    moved = cells.copy()
    moved[10, 6] = 100
    edited = BodyGrid.shared(OccupancyGrid(moved, 0.05), 0.1)
    assert edited is not body and edited.base()[10, 9] and not body.base()[10, 9]
    assert BodyGrid.shared(OccupancyGrid(cells.copy(), 0.1), 0.1) is not body  # another scale
    assert len(footprint._SHARED) <= footprint._SHARED.size

"""Slow zones (``limit:`` on a closure): the limit read and checked, the route of least time
exact against a brute-force Dijkstra, the robot within every limit on its traces, and Nav2's
speed filter given exactly the limits tvo plans with."""

from __future__ import annotations

import heapq
import json
import math
import re
from dataclasses import replace
from datetime import datetime
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from tvo_core.maps.geometry import Rect
from tvo_core.maps.grid import OccupancyGrid
from tvo_core.maps.mapio import load_map, save_map
from tvo_core.nav2.speed_mask import ABSOLUTE, PERCENT, speed_mask
from tvo_core.planning.planner import plan
from tvo_core.planning.slow_zones import Pace, plan_timed, speed_field, travel_time
from tvo_core.planning.with_closures import plan_with
from tvo_core.robot.model import PRESETS
from tvo_core.robot.simulate import simulate
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.speed_limit import LimitError, SpeedLimit, parse_limit
from tvo_core.schedules.timeparse import zone
from tvo_core.schedules.windows import AlwaysWindow

from .helpers import run_tvo
from .nav2_emulation import speed_filter_limit

TZ = zone("Europe/Berlin")
T0 = datetime(2026, 12, 14, 9, 0, tzinfo=TZ)
BOT = PRESETS["turtlebot"]
ROOT = Path(__file__).resolve().parents[1]


def zone_of(cid: str, rect: tuple[int, int, int, int], limit: SpeedLimit | None) -> Closure:
    return Closure(cid, Rect(*rect), windows=(AlwaysWindow(),), limit=limit)


# --- the limit as the schedule says it ------------------------------------------------------------


@pytest.mark.parametrize(
    ("raw", "want"),
    [(0.3, SpeedLimit(0.3)), ("0.3 m/s", SpeedLimit(0.3)), ("50%", SpeedLimit(50, "%")), (1, SpeedLimit(1.0))],
)
def test_a_limit_is_metres_per_second_or_a_percentage(raw, want):
    assert parse_limit(raw) == want


@pytest.mark.parametrize(
    ("raw", "why"),
    [
        (0, "above 0"),
        (-0.2, "above 0"),
        ("100%", "below 100%"),
        ("0%", "above 0"),
        ("12.5%", "whole number"),
        (1.5, "above 1 m/s"),
        (0.333, "two decimals"),
        ("fast", "m/s (0.3) or a percentage"),
        (True, "m/s (0.3) or a percentage"),
        ([0.3], "m/s (0.3) or a percentage"),
    ],
)
def test_a_limit_that_is_not_one_says_why(raw, why):
    with pytest.raises(LimitError, match=re.escape(why)):
        parse_limit(raw)


@given(st.one_of(st.text(max_size=12), st.floats(allow_nan=True), st.integers(), st.none(), st.lists(st.integers())))
def test_any_limit_is_read_or_refused_with_a_reason(raw):
    try:
        limit = parse_limit(raw)
    except LimitError as exc:
        assert str(exc)
        return
    assert (limit.unit == "%" and 1 <= limit.value < 100) or (limit.unit == "m/s" and 0 < limit.value <= 1.0)


@given(st.integers(1, 100), st.booleans())
def test_a_limit_reads_back_as_it_is_written(hundredths, percent):
    limit = SpeedLimit(float(min(hundredths, 99)), "%") if percent else SpeedLimit(hundredths / 100)
    assert parse_limit(limit.yaml_value()) == limit
    assert parse_limit(limit.text()) == limit


SCHEDULE = """version: 1
timezone: Europe/Berlin
closures:
  - id: lobby
    rect: [10, 10, 20, 20]
    limit: {first}
    windows:
      - always: true
  - id: hall
    rect: [30, 10, 40, 20]
    limit: {second}
    windows:
      - always: true
"""


@pytest.mark.parametrize(
    ("first", "second", "line", "why"),
    [
        ("0.3", "fast", 11, "limit must be a speed in m/s"),
        ("0.3", "50%", 9, "limits speed in % but 'lobby' (line 4) in m/s"),
        ("2.0", "0.2", 6, "above 1 m/s"),
    ],
)
def test_tvo_check_names_the_line_of_a_bad_limit(tmp_path, first, second, line, why):
    path = tmp_path / "s.yaml"
    path.write_text(SCHEDULE.format(first=first, second=second))
    out = run_tvo("check", str(path))
    assert out.returncode != 0 and "Traceback" not in out.stderr
    assert f"{path}:{line}:" in out.stderr and why in out.stderr, out.stderr


def test_an_edited_schedule_keeps_its_limits_as_written(tmp_path):
    from tvo_core.schedules.document import ScheduleDocument

    path = tmp_path / "s.yaml"
    path.write_text(SCHEDULE.format(first='"0.3 m/s"', second="0.2"))
    doc = ScheduleDocument.open(path)
    lobby = doc.schedule.closure("lobby")
    doc.put(replace(lobby, label="Lobby"))
    doc.put(replace(doc.schedule.closure("hall"), limit=SpeedLimit(0.25)))
    doc.save()
    text = path.read_text()
    assert 'limit: "0.3 m/s"' in text and "limit: 0.25" in text and "label: Lobby" in text


# --- the route of least time ------------------------------------------------------------------


def brute_time(blocked: np.ndarray, speeds: np.ndarray, start, goal, pace: Pace) -> float:
    """Dijkstra over every cell, a step half in each of its two cells at their speeds."""
    h, w = blocked.shape
    slow = pace.cell_m / speeds
    best = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        d, (x, y) = heapq.heappop(heap)
        if (x, y) == goal:
            return d
        if d > best[(x, y)]:
            continue
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                nx, ny = x + dx, y + dy
                if (dx, dy) == (0, 0) or not (0 <= nx < w and 0 <= ny < h) or blocked[ny, nx]:
                    continue
                if dx and dy and (blocked[y, nx] or blocked[ny, x]):
                    continue
                nd = d + (math.sqrt(2) if dx and dy else 1.0) * 0.5 * (slow[y, x] + slow[ny, nx])
                if nd < best.get((nx, ny), math.inf):
                    best[(nx, ny)] = nd
                    heapq.heappush(heap, (nd, (nx, ny)))
    return math.inf


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(3, 16), st.integers(3, 16))
def test_the_route_of_least_time_is_exact_against_brute_force(seed, h, w):
    rng = np.random.default_rng(seed)
    blocked = rng.random((h, w)) < 0.25
    blocked[0, 0] = blocked[h - 1, w - 1] = False
    zones = [
        zone_of(f"z{i}", (int(x), int(y), int(x + rng.integers(1, 6)), int(y + rng.integers(1, 6))), SpeedLimit(v))
        for i, (x, y, v) in enumerate(
            zip(rng.integers(0, w, 3), rng.integers(0, h, 3), rng.choice([0.1, 0.35, 0.6], 3))
        )
    ]
    pace = Pace(0.7, 0.05)
    speeds = speed_field(blocked.shape, zones, float(rng.choice([0.0, 1.5])), pace.top_speed)
    assert speeds is not None
    want = brute_time(blocked, speeds, (0, 0), (w - 1, h - 1), pace)
    if math.isinf(want):
        with pytest.raises(Exception, match="not connected"):
            plan_timed(blocked, speeds, (0, 0), (w - 1, h - 1), pace)
        return
    for compiled in (True, False):
        found = plan_timed(blocked, speeds, (0, 0), (w - 1, h - 1), pace, compiled=compiled)
        assert found.time_s == pytest.approx(want, rel=1e-12, abs=1e-12)
        assert travel_time(found.cells, speeds, pace) == pytest.approx(want, rel=1e-12)
        steps = np.abs(np.diff(found.cells, axis=0))
        assert steps.max() <= 1 and not blocked[found.cells[:, 1], found.cells[:, 0]].any()


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_without_an_active_zone_it_is_the_shortest_path(seed):
    rng = np.random.default_rng(seed)
    blocked = rng.random((14, 14)) < 0.2
    blocked[0, 0] = blocked[13, 13] = False
    pace = Pace(0.7, 0.05)
    keepout = Closure("k", Rect(5, 5, 8, 8), windows=(AlwaysWindow(),))
    try:
        shortest = plan(blocked, (0, 0), (13, 13))
    except Exception:
        return
    found = plan_with(blocked, [], (0, 0), (13, 13), pace=pace)
    assert found.length == pytest.approx(shortest.length)
    assert found.time_s == pytest.approx(shortest.length * 0.05 / 0.7)
    # a keepout only: still the length-optimal search, timed at the top speed
    try:
        closed_path = plan_with(blocked, [keepout], (0, 0), (13, 13), pace=pace)
    except Exception:
        return
    assert closed_path.time_s == pytest.approx(closed_path.length * 0.05 / 0.7)


def test_overlapping_zones_take_the_lowest_limit_and_a_keepout_wins():
    slow = zone_of("slow", (2, 2, 8, 8), SpeedLimit(0.5))
    slower = zone_of("slower", (5, 5, 10, 10), SpeedLimit(0.2))
    pct = zone_of("pct", (0, 0, 2, 2), SpeedLimit(50, "%"))
    speeds = speed_field((12, 12), [slow, slower, pct], 0.0, 0.7)
    assert speeds[3, 3] == 0.5 and speeds[6, 6] == 0.2 and speeds[9, 9] == 0.2 and speeds[11, 11] == 0.7
    assert speeds[1, 1] == pytest.approx(0.35)
    # a keepout over a slow zone closes it: the route goes round, never through
    corridor = np.ones((5, 30), bool)
    corridor[1:4, :] = False
    keep = Closure("shut", Rect(10, 0, 12, 5), windows=(AlwaysWindow(),))
    with pytest.raises(Exception, match="shut"):
        plan_with(corridor, [keep, zone_of("z", (8, 0, 14, 5), SpeedLimit(0.2))], (0, 2), (29, 2), pace=Pace(0.7, 0.05))


def test_a_slow_passage_is_taken_when_it_is_quicker_and_left_when_not():
    """A ring: the short way through a slow zone, a long way round without one."""
    blocked = np.ones((30, 60), bool)
    blocked[1:29, 1:59] = False
    blocked[6:24, 10:50] = True  # the block in the middle: above it the short way, below the long way
    blocked[1:6, 30] = False
    start, goal, pace = (5, 3), (55, 3), Pace(0.7, 0.05)
    mild = plan_with(blocked, [zone_of("top", (25, 0, 35, 6), SpeedLimit(0.5))], start, goal, pace=pace)
    assert mild.cells[:, 1].max() < 6  # still over the top, slower
    assert mild.time_s > mild.length * 0.05 / 0.7
    crawl = plan_with(blocked, [zone_of("top", (25, 0, 35, 6), SpeedLimit(0.01))], start, goal, pace=pace)
    assert crawl.cells[:, 1].max() >= 24  # round the bottom: longer, and quicker
    assert crawl.length > mild.length and crawl.time_s < travel_time(
        mild.cells, speed_field(blocked.shape, [zone_of("top", (25, 0, 35, 6), SpeedLimit(0.01))], 0.0, 0.7), pace
    )


# --- the robot obeys the limits ---------------------------------------------------------------


def _corridor() -> OccupancyGrid:
    data = np.full((60, 420), 100, np.int8)
    data[10:50, 5:415] = 0
    return OccupancyGrid(data, 0.05)


@pytest.mark.parametrize("limit", [SpeedLimit(0.2), SpeedLimit(50, "%")])
def test_the_robot_is_within_the_limit_wherever_its_body_overlaps_the_zone(limit):
    grid = _corridor()
    box = (180, 10, 240, 50)  # 3 m of the corridor
    zone = zone_of("slow", box, limit)
    frames = list(simulate(grid, [zone], TZ, T0, (20, 30), (400, 30), BOT))
    free = list(simulate(grid, [], TZ, T0, (20, 30), (400, 30), BOT))
    assert frames[-1].status == "arrived"
    cap = limit.mps(BOT.max_speed)
    radius = BOT.radius / grid.resolution
    x1, y1, x2, y2 = box
    dt = frames[1].t_s - frames[0].t_s
    over = []
    for before, f in zip(frames, frames[1:]):
        for px, py in ((before.x, before.y), (f.x, f.y)):  # the step's speed holds from its start to its end
            gap = math.hypot(px - min(max(px, x1), x2), py - min(max(py, y1), y2))
            if gap < radius and f.speed > cap + 1e-9:
                over.append((f.t_s, f.speed))
    assert not over, over[:5]
    # and by finite differences of the poses, as a trace is checked, not by what the frame says
    xs, ys, ts = (np.array([getattr(f, k) for f in frames]) for k in ("x", "y", "t_s"))
    moved = np.hypot(np.diff(xs), np.diff(ys)) * grid.resolution / np.diff(ts)
    gaps = np.hypot(xs - np.clip(xs, x1, x2), ys - np.clip(ys, y1, y2))
    touching = (gaps[:-1] < radius) | (gaps[1:] < radius)
    assert touching.any() and moved[touching].max() <= cap + 1e-9
    speeds = [f.speed for f in frames]
    # it slows before it enters within its normal deceleration, never the emergency one
    assert all(abs(b - a) <= BOT.max_accel * dt + 1e-9 for a, b in zip(speeds, speeds[1:]))
    assert max(speeds) == pytest.approx(BOT.max_speed)  # and drives at full speed outside
    seconds_in_zone = 3.0 / cap
    assert frames[-1].t_s - free[-1].t_s >= seconds_in_zone - 3.0 / BOT.max_speed - 0.5


def test_a_slow_zone_is_no_obstacle_to_the_robot_nor_to_nav2s_keepout_mask(tmp_path):
    grid = _corridor()
    zone = zone_of("slow", (180, 0, 240, 60), SpeedLimit(0.2))  # the corridor's whole width
    frames = list(simulate(grid, [zone], TZ, T0, (20, 30), (400, 30), BOT))
    assert frames[-1].status == "arrived" and not any(e.kind in ("escape", "blocked") for f in frames for e in f.events)
    from tvo_core.nav2.masks import keepout_mask

    assert not (keepout_mask(grid, [zone]).data == 100).any()


# --- Nav2's speed filter ----------------------------------------------------------------------


@pytest.mark.parametrize(("unit", "limits"), [("m/s", (0.3, 0.15, 1.0)), ("%", (50, 25, 99))])
@pytest.mark.parametrize("rules", ["current", "humble"])
@pytest.mark.parametrize("grow_m", [0.0, 0.187])
def test_the_speed_filter_publishes_the_schedules_limit_at_every_cell(tmp_path, unit, limits, rules, grow_m):
    grid = OccupancyGrid(np.zeros((40, 60), np.int8), 0.05, (-1.0, 2.0, 0.0))
    zones = [
        zone_of("a", (5, 5, 25, 20), SpeedLimit(limits[0], unit)),
        zone_of("b", (20, 10, 40, 30), SpeedLimit(limits[1], unit)),  # overlaps a: the lower holds
        zone_of("c", (45, 30, 58, 38), SpeedLimit(limits[2], unit)),
        Closure("shut", Rect(45, 2, 55, 8), windows=(AlwaysWindow(),)),  # a keepout: not in this mask
    ]
    encoding = PERCENT if unit == "%" else ABSOLUTE
    meta, _ = save_map(speed_mask(grid, zones, encoding, grow_m=grow_m), tmp_path / "speed", raw=True)
    read = load_map(meta, rules=rules).data  # map_server's reading of the mask, by that release's rules
    want = speed_field(grid.shape, zones, grow_m / grid.resolution, BOT.max_speed)
    assert want is not None
    info = yaml.safe_load(meta.read_text())
    assert info["mode"] == "raw"
    for y in range(grid.height):
        for x in range(grid.width):
            limit, percentage = speed_filter_limit(int(read[y, x]), *encoding.as_params().values())
            assert percentage == (unit == "%")
            if limit == 0.0:  # NO_SPEED_LIMIT: the controller's own top speed
                got = BOT.max_speed
            else:  # a limit above the top speed (1 m/s for a 0.7 m/s robot) is no limit either
                got = min(BOT.max_speed, limit / 100 * BOT.max_speed if percentage else limit)
            assert got == pytest.approx(want[y, x], abs=1e-9), (x, y)
    assert not (read < 0).any()  # no unknown cell: the filter would refuse it


def test_tvo_export_writes_the_speed_mask_beside_the_keepout_mask(tmp_path):
    out = run_tvo(
        "export", str(ROOT / "schedules" / "slow-zones.yaml"), "--at", "2026-12-14T12:00",
        "--format", "nav2-speed", "-o", str(tmp_path / "m"), "--json",
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    said = json.loads(out.stdout)
    assert said["active"] == [] and said["speed"]["active"] == ["cafeteria-slow"]
    assert said["speed"]["filter_info"] == {"type": 2, "base": 0.0, "multiplier": 0.01}
    mask = load_map(tmp_path / "m.speed.yaml").data
    assert set(np.unique(mask)) == {0, 30}
    assert not (load_map(tmp_path / "m.yaml").data == 100).any()  # the keepout mask closes nothing


def test_nav2_params_add_the_speed_filter_its_servers_and_their_lifecycle(tmp_path):
    facts = json.loads((ROOT / "tests" / "fixtures" / "nav2_parameters.json").read_text())
    for distro in ("humble", "kilted", "rolling"):
        out = run_tvo(
            "nav2", "params", "--distro", distro, "--speed", "--speed-mask", "/x/speed.yaml",
            "--speed-unit", "percent", "-o", str(tmp_path / "p.yaml"),
        )  # fmt: skip
        assert out.returncode == 0, out.stderr
        doc = yaml.safe_load((tmp_path / "p.yaml").read_text())
        info = doc["speed_costmap_filter_info_server"]["ros__parameters"]
        assert set(info) <= set(facts[distro]["costmap_filter_info_server"])
        assert (info["type"], info["base"], info["multiplier"]) == (1, 0.0, 1.0)
        server = doc["speed_filter_mask_server"]["ros__parameters"]
        assert server["yaml_filename"] == "/x/speed.yaml" and info["mask_topic"] == server["topic_name"]
        assert set(server) <= set(facts[distro]["map_server"])
        manager = doc["lifecycle_manager_speed_zone"]["ros__parameters"]
        assert manager["node_names"] == ["speed_filter_mask_server", "speed_costmap_filter_info_server"]
        costmap = doc["global_costmap"]["global_costmap"]["ros__parameters"]
        assert costmap["filters"] == ["keepout_filter", "speed_filter"]
        speed = costmap["speed_filter"]
        # speed_limit_topic is SpeedFilter's own (speed_filter.cpp, every release); the rest CostmapFilter's
        assert set(speed) - {"plugin", "speed_limit_topic"} <= set(facts[distro]["costmap_filter"])
        assert speed["filter_info_topic"] == info["filter_info_topic"]
        assert "speed_filter" not in doc["local_costmap"]["local_costmap"]["ros__parameters"]


# --- tvo serve ----------------------------------------------------------------------------------


def _served_site(tmp_path: Path) -> Path:
    import shutil

    (tmp_path / "maps").mkdir()
    (tmp_path / "schedules").mkdir()
    for name in ("building.yaml", "building.pgm"):
        shutil.copy(ROOT / "maps" / name, tmp_path / "maps" / name)
    shutil.copy(ROOT / "schedules" / "slow-zones.yaml", tmp_path / "schedules" / "slow-zones.yaml")
    return tmp_path / "schedules" / "slow-zones.yaml"


def _serve(schedule: Path, out: Path, hook: Path, start: str, until: str) -> None:
    import subprocess
    import sys

    proc = subprocess.run(
        [
            sys.executable, "-m", "tvo_tui.launcher", "serve", str(schedule), "--out", str(out), "--hook", str(hook),
            "--clock-start", start, "--clock-speed", "30", "--until", until, "--grow", "turtlebot",
        ],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr


def test_serve_publishes_the_speed_mask_beside_the_keepout_mask_and_tells_the_hook(tmp_path):
    schedule = _served_site(tmp_path)
    out, told = tmp_path / "out", tmp_path / "told"
    hook = tmp_path / "hook.sh"
    hook.write_text(f'#!/bin/sh\necho "$TVO_ACTIVE|$TVO_SPEED|$(grep image: "$TVO_SPEED")" >> {told}\n')
    hook.chmod(0o755)
    _serve(schedule, out, hook, "2026-12-14T11:29:50", "2026-12-14T11:30:20")
    calls = [line.split("|") for line in told.read_text().splitlines()]
    assert [c[0] for c in calls] == ["", "cafeteria-slow"]  # at start nothing, at 11:30 the slow zone
    assert all(c[1] == str((out / "speed.yaml").resolve()) for c in calls)
    grid = load_map(ROOT / "maps" / "building.yaml")
    want = speed_field(grid.shape, [c for c in _zones(schedule, grid)], BOT.planning_radius / grid.resolution, 0.7)
    assert want is not None
    for (_, _, image), slowing in zip(calls, (False, True)):
        name = image.split()[-1]
        (out / "read.yaml").write_text((out / "speed.yaml").read_text().replace(
            (out / "speed.yaml").read_text().split("image:", 1)[1].split()[0], name))  # fmt: skip
        values = load_map(out / "read.yaml").data
        if slowing:  # SpeedFilter's limit at every cell is the one tvo plans the robot's centre with
            assert np.array_equal(values == 30, want < 0.7) and set(np.unique(values)) == {0, 30}
        else:
            assert not values.any()
    assert not (load_map(out / "keepout.yaml").data == 100).any()  # a slow zone closes nothing
    state = json.loads((out / "state.json").read_text())
    assert state["speed_filter"] == {
        "mask": "speed.yaml", "slowing": ["cafeteria-slow"], "type": 2, "base": 0.0, "multiplier": 0.01,
    }  # fmt: skip
    # restarted later in the same state: the masks on disk are already right, nobody is told again
    _serve(schedule, out, hook, "2026-12-14T11:31:00", "2026-12-14T11:31:05")
    assert len(told.read_text().splitlines()) == 2


def _zones(schedule: Path, grid: OccupancyGrid) -> list[Closure]:
    from tvo_core.schedules.checking import load_schedule

    return [load_schedule(schedule, grid=grid).closure("cafeteria-slow")]


def test_the_nav2_hook_loads_the_speed_mask_too_and_fails_when_nav2_did_not(tmp_path):
    import os
    import subprocess
    import sys

    from .test_nav2 import FAKE_RCLPY, FAKE_SRV

    fake = tmp_path / "fake"
    (fake / "rclpy").mkdir(parents=True)
    (fake / "rclpy" / "__init__.py").write_text(
        FAKE_RCLPY.replace('assert name == os.environ["FAKE_SERVICE"], name', 'assert name in os.environ["FAKE_SERVICE"].split(","), name')
    )  # fmt: skip
    (fake / "nav2_msgs").mkdir()
    (fake / "nav2_msgs" / "__init__.py").write_text("")
    (fake / "nav2_msgs" / "srv.py").write_text(FAKE_SRV)
    hook = tmp_path / "hook.py"
    assert run_tvo("nav2", "hook", "--distro", "kilted", "-o", str(hook)).returncode == 0
    for answer, code in (("ok", 0), ("missing", 1)):
        calls = tmp_path / f"calls-{answer}"
        env = {
            **os.environ, "PYTHONPATH": str(fake), "FAKE_NAV2": answer, "FAKE_CALLS": str(calls),
            "FAKE_SERVICE": "/keepout_filter_mask_server/load_map,/speed_filter_mask_server/load_map",
            "TVO_KEEPOUT": "/srv/tvo/keepout.yaml", "TVO_SPEED": "/srv/tvo/speed.yaml", "TVO_HOOK_WAIT_S": "0.1",
        }  # fmt: skip
        ran = subprocess.run([sys.executable, str(hook)], env=env, capture_output=True, text=True, timeout=60)
        assert ran.returncode == code, ran.stderr
        want = ['"/srv/tvo/keepout.yaml"', '"/srv/tvo/speed.yaml"'] if code == 0 else ['"/srv/tvo/keepout.yaml"']
        assert calls.read_text().split() == want


# --- the forecast -------------------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.lists(st.sets(st.sampled_from(["c0", "c1", "c2", "c3"])), min_size=1, max_size=8))
def test_the_forecasts_times_equal_planning_each_set_afresh(seed, order):
    from tvo_core.planning.forecast import Forecaster

    rng = np.random.default_rng(seed)
    h, w = int(rng.integers(8, 16)), int(rng.integers(8, 16))
    base = rng.random((h, w)) < 0.2
    base[0, 0] = base[h - 1, w - 1] = False
    closures = [
        Closure(
            f"c{i}", Rect(int(x), int(y), int(x + a), int(y + b)), windows=(AlwaysWindow(),),
            limit=None if i % 2 else SpeedLimit(float(rng.choice([0.05, 0.2, 0.5]))),
        )
        for i, (x, y, a, b) in enumerate(rng.integers([0, 0, 1, 1], [w, h, 5, 5], size=(4, 4)))
    ]  # fmt: skip
    pace, grow = Pace(0.7, 0.05), float(rng.choice([0.0, 1.3]))
    forecaster = Forecaster(base, closures, (0, 0), (w - 1, h - 1), grow=grow, pace=pace)
    for ids in order:
        found = forecaster.answer(sorted(ids))
        try:
            want = plan_with(base, [c for c in closures if c.id in ids], (0, 0), (w - 1, h - 1), grow=grow, pace=pace)
        except Exception:
            assert found.length is None
            continue
        assert found.time_s == pytest.approx(want.time_s, rel=1e-12)


# --- close or slow? -------------------------------------------------------------------------------


def test_among_a_crowd_the_robot_keeps_the_zones_limit_too():
    from .test_crowds import RES, _trip

    zone = zone_of("corridor", (280, 20, 320, 80), SpeedLimit(0.2))
    grid, robot, _, record = _trip((zone,))
    assert record.arrived
    t, x, y, _ = np.array(record.frames).T
    speed = np.hypot(np.diff(x), np.diff(y)) * RES / np.diff(t)
    radius = robot.radius / RES
    gap = np.hypot(x - np.clip(x, 280, 320), y - np.clip(y, 20, 80))
    inside = (gap[:-1] < radius) | (gap[1:] < radius)  # the step starts or ends with the body over the zone
    assert inside.any() and speed[inside].max() <= 0.2 + 1e-6
    assert speed.max() > 0.5  # and it drives faster elsewhere


def test_tvo_crowd_compares_closed_slowed_and_open_paired_by_seed(tmp_path):
    from tvo_core.crowds.experiment import Setup, run_pairs, slowed, summary

    from .test_crowds import CROWD, UTC, _corridor
    from .test_crowds import T0 as CROWD_T0

    closure = Closure("corridor", Rect(280, 20, 320, 80), "", (AlwaysWindow(),))
    setup = Setup(_corridor(), (CROWD,), (closure,), UTC, (30, 40), (520, 60), BOT, slowed((closure,), SpeedLimit(0.2)))
    assert setup.slowed is not None and setup.slowed[0].limit == SpeedLimit(0.2)
    pairs = run_pairs(setup, [CROWD_T0], [1], workers=1)
    report = summary(pairs)
    assert set(report["variants"]) == {"with", "without", "slowed"}
    assert set(report) >= {"differences", "slowed_differences", "slowed_vs_closed"}
    runs = pairs[0].runs
    assert report["slowed_vs_closed"]["trip_s_mean"]["mean"] == pytest.approx(
        runs["slowed"]["trip_s"] - runs["with"]["trip_s"], abs=0.01
    )
    # slowed, it drives through the corridor the closure sent it round: shorter than the detour
    assert runs["slowed"]["distance_m"] < runs["with"]["distance_m"]


def test_tvo_crowd_slow_says_closed_open_and_slowed_side_by_side(tmp_path):
    from .test_crowds import _corridor

    save_map(_corridor(), tmp_path / "corridor")
    (tmp_path / "s.yaml").write_text(
        "version: 1\ntimezone: UTC\nmap: corridor.yaml\nplaces:\n  S: [30, 40]\n  G: [520, 60]\n"
        "  west: [60, 50]\n  east: [540, 50]\n"
        'closures:\n  - id: middle\n    rect: [280, 20, 320, 80]\n    windows:\n      - between: "11:00-14:00"\n'
        'crowds:\n  - id: people\n    between: [west, east]\n    rate: 10\n    windows:\n      - between: "11:00-14:00"\n'
    )
    args = ["crowd", str(tmp_path / "s.yaml"), "--start", "S", "--goal", "G", "--from", "2026-12-14T12:00"]
    args += ["--to", "2026-12-14T12:05", "--seeds", "1", "--workers", "1"]
    out = run_tvo(*args, "--slow", "0.2")
    assert out.returncode == 0, out.stderr
    assert "slowed: the closures as slow zones at 0.2 m/s" in out.stdout
    header = next(line for line in out.stdout.splitlines() if "closed - open" in line)
    assert header.split()[:3] == ["closed", "open", "slowed"] and "slowed - closed" in header
    bad = run_tvo(*args, "--slow", "fast")
    assert bad.returncode == 2 and "--slow: limit must be a speed" in bad.stderr and "Traceback" not in bad.stderr


# --- tvo impact ---------------------------------------------------------------------------------


def test_tvo_impact_says_which_routes_the_slow_zones_make_slower_and_by_how_much():
    out = run_tvo(
        "impact", str(ROOT / "schedules" / "slow-zones.yaml"), "--from", "2026-12-14T11:00",
        "--to", "2026-12-14T14:00", "--json",
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    said = json.loads(out.stdout)
    [lunch] = said["slow_segments"]
    assert lunch["slowing"] == ["cafeteria-slow"] and lunch["start"].startswith("2026-12-14T11:30")
    slower = {(p["from"], p["to"]): p for p in lunch["slower"]}
    assert ("S", "G") in slower and ("S", "n4") not in slower  # the passage is on S-G's way, not on S-n4's
    from tvo_core.planning.footprint import BodyGrid
    from tvo_core.schedules.checking import load_schedule

    grid = load_map(ROOT / "maps" / "building.yaml")
    schedule = load_schedule(ROOT / "schedules" / "slow-zones.yaml", grid=grid)
    body = BodyGrid(grid, BOT.planning_radius)
    pace = Pace(BOT.max_speed, grid.resolution)
    s, g = schedule.places["S"], schedule.places["G"]
    through = plan_with(body.base(), [schedule.closure("cafeteria-slow")], s, g, grow=body.radius_cells, pace=pace)
    plain = plan_with(body.base(), [], s, g, grow=body.radius_cells, pace=pace)
    assert slower[("S", "G")]["time_s"] == pytest.approx(through.time_s, abs=1e-3)
    assert slower[("S", "G")]["base_time_s"] == pytest.approx(plain.time_s, abs=1e-3)
    assert "slow_segments" not in json.loads(run_tvo("impact", str(ROOT / "schedules" / "lunch.yaml"), "--json").stdout)

"""The route over the day: every stretch's answer equals planning that set afresh, however many
sets were answered from a route found before; and the command line."""

from __future__ import annotations

import json
import math
from datetime import timedelta
from unittest import mock

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tvo_core.data import SCHEDULES
from tvo_core.errors import NoPathError
from tvo_core.maps.geometry import Rect
from tvo_core.planning import detours
from tvo_core.planning import forecast as forecast_module
from tvo_core.planning.forecast import Forecaster, forecast
from tvo_core.planning.planner import path_length
from tvo_core.planning.with_closures import closed, plan_with
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.windows import AlwaysWindow

from .helpers import fuzz_examples, run_tvo, steps
from .references import T0, TZ, random_closures


def assert_a_route(found, base, closures, ids, start, goal, grow):
    """The answer's route (kept to answer later sets) is one the robot may drive with ``ids``
    closed: from start to goal by the planner's moves, as long as the answer says."""
    blocked = closed(base, [c for c in closures if c.id in ids], grow)
    w = base.shape[1]
    cells = [(int(i % w), int(i // w)) for i in found.route]
    assert cells[0] == start and cells[-1] == goal
    for (x, y), nxt in zip(cells, cells[1:]):
        assert nxt in {(nx, ny) for nx, ny, _ in steps(blocked, x, y)}
    assert math.isclose(path_length(np.array(cells)), found.length, abs_tol=1e-9)


def fresh(base, closures, ids, start, goal, grow=0.0):
    try:
        return plan_with(base, [c for c in closures if c.id in ids], start, goal, grow=grow).length
    except NoPathError:
        return None


@st.composite
def sites(draw):
    h, w = draw(st.integers(8, 16)), draw(st.integers(8, 16))
    rng = np.random.default_rng(draw(st.integers(0, 9999)))
    base = rng.random((h, w)) < 0.2
    start, goal = (0, 0), (w - 1, h - 1)
    base[0, 0] = base[h - 1, w - 1] = False
    n = draw(st.integers(1, 5))
    closures = [
        Closure(f"c{i}", Rect(int(x), int(y), int(x) + int(a), int(y) + int(b)), windows=(AlwaysWindow(),))
        for i, (x, y, a, b) in enumerate(rng.integers([0, 0, 1, 1], [w, h, 4, 4], size=(n, 4)))
    ]
    order = draw(st.lists(st.sets(st.sampled_from([c.id for c in closures])), min_size=1, max_size=8))
    grow = draw(st.sampled_from([0.0, 0.0, 1.3]))
    return base, closures, start, goal, order, grow


@settings(max_examples=fuzz_examples(60), deadline=None)
@given(sites(), st.booleans(), st.sampled_from([1, 3, 12]))
def test_every_answer_equals_planning_that_set_afresh(site, guide_at_once, repair_margin):
    """Also with the route's repair kept close to the closures (on grids this small, the
    forecast's own margin lets a repair span the whole route)."""
    base, closures, start, goal, order, grow = site
    forecaster = Forecaster(base, closures, start, goal, grow=grow)
    for ids in order:
        with (
            mock.patch.object(forecast_module, "_GUIDE_AFTER", -1 if guide_at_once else 3),
            mock.patch.object(detours, "MARGIN", repair_margin),
        ):
            found = forecaster.answer(sorted(ids))
        want = fresh(base, closures, ids, start, goal, grow)
        assert (found.length is None) == (want is None)
        assert found.length is None or math.isclose(found.length, want, abs_tol=1e-9)
        if found.route is not None:
            assert_a_route(found, base, closures, ids, start, goal, grow)


def test_a_day_of_a_hundred_closures_needs_few_searches():
    from tvo_core.maps.mapio import load_map

    base = load_map(SCHEDULES.parent / "maps" / "building.yaml").blocked()
    closures = random_closures(100, np.random.default_rng(3))
    start, goal = (499, 82), (760, 1255)
    stretches = forecast(base, closures, start, goal, T0, T0 + timedelta(days=1), TZ)
    sets = {s.active for s in stretches}
    searched = sum(s.searched for s in stretches)
    assert len(sets) > 20 and searched < len(sets) / 2
    for s in stretches[:: max(1, len(stretches) // 6)]:  # a sample against planning afresh
        want = fresh(base, closures, set(s.active), start, goal)
        assert (s.length is None) == (want is None) and (want is None or math.isclose(s.length, want))


def test_tvo_forecast_json():
    out = run_tvo(
        "forecast", str(SCHEDULES / "lunch.yaml"), "--start", "S", "--goal", "G",
        "--from", "2026-12-14T11:00", "--to", "14:00", "--robot", "turtlebot", "--json",
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    rows = result["stretches"]
    assert [r["active"] for r in rows] == [[], ["cafeteria"], []]
    assert rows[1]["length"] > rows[0]["length"] and rows[0]["length"] == rows[2]["length"]
    assert all(r["reachable"] and r["blocking"] == [] for r in rows)
    assert set(rows[0]) == {"start", "end", "active", "length", "length_m", "time_s", "reachable", "blocking"}
    assert result["searches"] == 2 and result["plan_ms"] > 0


def test_a_forecaster_kept_while_the_window_moves_searches_only_the_new_sets_and_can_stop():
    """The console keeps one Forecaster while its day moves on the hour: the second window
    answers the sets it shares with the first from memory, and equals a fresh forecast."""
    base = np.zeros((40, 60), bool)
    closures = random_closures(12, np.random.default_rng(3))
    closures = [
        Closure(
            c.id,
            Rect(c.shape.x1 // 25, c.shape.y1 // 35, c.shape.x1 // 25 + 3, c.shape.y1 // 35 + 3),
            windows=c.windows,
        )
        for c in closures
    ]
    kept = Forecaster(base, closures, (0, 0), (59, 39))
    first = kept.over(T0, T0 + timedelta(hours=24), TZ)
    searched = kept.searches
    moved = kept.over(T0 + timedelta(hours=1), T0 + timedelta(hours=25), TZ)
    fresh_one = forecast(base, closures, (0, 0), (59, 39), T0 + timedelta(hours=1), T0 + timedelta(hours=25), TZ)
    same = lambda s: (s.start, s.end, s.active, s.length, s.blocking)  # noqa: E731 - 'searched' differs, as it should
    assert moved is not None and list(map(same, moved)) == list(map(same, fresh_one))
    new_sets = {s.active for s in moved} - {s.active for s in first}
    assert kept.searches - searched <= len(new_sets)
    assert kept.over(T0, T0 + timedelta(hours=24), TZ, stop=lambda: True) is None


def test_the_guided_search_keeps_its_memory_clean_between_searches_and_grows_a_full_open_list():
    """One GuidedPlanner answers many grids (the base with other cells closed each time): every
    answer is planning afresh, also when its open list had to grow, and when there is no way."""
    from tvo_core.planning import _compiled
    from tvo_core.planning.planner import GuidedPlanner, plan

    rng = np.random.default_rng(7)
    base = rng.random((30, 40)) < 0.15
    start, goal = (0, 0), (39, 29)
    base[0, 0] = base[29, 39] = False
    work = base.astype(np.uint8)
    to_goal = _compiled.kernel("distance_field")(work, *goal, np.zeros((0, 2), np.int64))
    guided = GuidedPlanner(to_goal, goal)
    guided._open_list(4)  # full at once: grown four times over, as often as it needs
    for wall_at in [None, 10, 20, 30, None]:
        grid = work.copy()
        if wall_at is not None:
            grid[:, wall_at] = 1
            grid[int(rng.integers(0, 30)), wall_at] = 0  # a door somewhere in the wall
        found = guided.plan(grid, start)
        try:
            want = plan(grid.astype(bool), start, goal).length
        except NoPathError:
            want = None
        assert (found is None) == (want is None)
        assert found is None or math.isclose(found.length, want, abs_tol=1e-9)
    grid = work.copy()
    grid[:, 20] = 1  # no door: no way
    assert guided.plan(grid, start) is None
    assert guided.plan(work, start) is not None and guided._capacity > 4


@settings(max_examples=fuzz_examples(40), deadline=None)
@given(st.integers(0, 9999), st.sampled_from([(0.25, 2), (1.0, 4), (4.0, 4), (512.0, 2048)]))
def test_the_guided_search_is_exact_however_coarse_its_buckets(seed, buckets):
    """The open list's buckets let f fall out of order by their width, and an entry beyond the
    ring's reach goes into its last bucket (4 per unit in a ring of 4 spans one unit of f, less
    than a step can raise it): still the shortest length, against a brute-force Dijkstra."""
    from tvo_core.planning import _compiled, _guided
    from tvo_core.planning.planner import _empty_heap

    from .helpers import brute_dijkstra

    rng = np.random.default_rng(seed)
    h, w = int(rng.integers(6, 18)), int(rng.integers(6, 18))
    base = rng.random((h, w)) < 0.15
    start, goal = (0, 0), (w - 1, h - 1)
    base[0, 0] = base[h - 1, w - 1] = False
    to_goal = _compiled.kernel("distance_field")(base.astype(np.uint8), *goal, np.zeros((0, 2), np.int64))
    grid = base | (rng.random((h, w)) < 0.15)  # closures: more cells blocked than the field knows
    grid[0, 0] = grid[h - 1, w - 1] = False
    n = h * w
    memory = (np.empty(n, np.int64), np.empty(n), np.zeros(n, np.uint8), *_empty_heap(4 * n), np.empty(4 * n, np.int64))
    per_unit, ring = buckets
    with (
        mock.patch.object(_guided, "_PER_UNIT", per_unit),
        mock.patch.object(_guided, "_RING", ring),
        mock.patch.object(_guided, "_search", _guided._search.py_func),
    ):
        status, _ = _guided.guided_astar.py_func(grid.astype(np.uint8), to_goal, *start, *goal, *memory)
    want = brute_dijkstra(grid, start, goal)
    if want == math.inf:
        assert status == 0
        return
    assert status == 1
    cells = _compiled.kernel("astar_trace")(memory[0], goal[1] * w + goal[0], w)
    assert math.isclose(path_length(cells), want, abs_tol=1e-9)
    assert not memory[2].any()  # the state is left all zero for the next search

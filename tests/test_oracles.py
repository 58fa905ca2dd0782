"""tvo against independent references on the same inputs (the ones the benchmarks race).

The planner against scipy's Dijkstra on the same 8-connected graph, the timeline against asking
every closure at every minute, the vectorised Algorithm 1 against its loop over cells, and the
merge against the paper's Algorithm 2 loops.
"""

from __future__ import annotations

import math
from datetime import timedelta

import numpy as np
import pytest

from tvo_core.data import MAPS, SCHEDULES
from tvo_core.maps.mapio import load_map
from tvo_core.planning.planner import Planner
from tvo_core.planning.with_closures import closed
from tvo_core.schedules.checking import load_schedule
from tvo_core.schedules.timeline import timeline
from tvo_core.sensing.laser import UHG_08LX, scan
from tvo_core.sensing.mapping import LogOddsMap

from .helpers import MAPS_REAL, needs_real_maps
from .references import T0, TZ, csr_graph, paper_merge, per_cell, poll_active, random_closures, scipy_solve


def _lengths_agree(blocked: np.ndarray, pairs) -> None:
    graph = csr_graph(blocked)
    planner = Planner(blocked)
    for start, goal in pairs:
        assert planner.plan(start, goal).length == pytest.approx(scipy_solve(graph, blocked, start, goal), abs=1e-6)


def test_planner_matches_scipy_on_the_building_with_and_without_the_lunch_closure():
    grid = load_map(MAPS / "building.yaml")
    schedule = load_schedule(SCHEDULES / "lunch.yaml")
    places = schedule.place_cells()
    pairs = [
        (places["S"], places["G"]),
        ((152, 700), (1150, 400)),
        ((900, 500), (560, 1187)),
        ((560, 1187), (620, 1187)),
    ]
    base = grid.blocked()
    _lengths_agree(base, pairs)
    _lengths_agree(closed(base, schedule.closures), pairs)


def test_planner_matches_scipy_on_random_grids():
    rng = np.random.default_rng(7)
    for density in (0.1, 0.25, 0.35):
        blocked = rng.random((60, 80)) < density
        free = np.argwhere(~blocked)
        pairs = []
        for _ in range(6):
            (ay, ax), (by, bx) = free[rng.integers(len(free), size=2)]
            pairs.append(((int(ax), int(ay)), (int(bx), int(by))))
        graph = csr_graph(blocked)
        planner = Planner(blocked)
        for start, goal in pairs:
            reference = scipy_solve(graph, blocked, start, goal)
            if math.isinf(reference):
                continue  # not connected: the planner's NoPathError is tested elsewhere
            assert planner.plan(start, goal).length == pytest.approx(reference, abs=1e-6)


@needs_real_maps
def test_planner_matches_scipy_on_a_real_map():
    grid = load_map(MAPS_REAL / "tum_kitchen" / "tum_kitchen.yaml")
    blocked = grid.blocked()
    free = np.argwhere(~blocked)
    rng = np.random.default_rng(3)
    graph = csr_graph(blocked)
    planner = Planner(blocked)
    checked = 0
    for _ in range(20):
        (ay, ax), (by, bx) = free[rng.integers(len(free), size=2)]
        reference = scipy_solve(graph, blocked, (int(ax), int(ay)), (int(bx), int(by)))
        if not math.isinf(reference):
            assert planner.plan((int(ax), int(ay)), (int(bx), int(by))).length == pytest.approx(reference, abs=1e-6)
            checked += 1
    assert checked >= 10


def test_timeline_matches_polling_every_minute():
    closures = random_closures(12, np.random.default_rng(11))  # each asked at every minute of a day
    minutes = 24 * 60
    polled = poll_active(closures, T0, minutes, TZ)
    segments = timeline(closures, T0, T0 + timedelta(minutes=minutes), TZ)
    from_timeline = []
    for k in range(minutes):
        at = T0 + timedelta(minutes=k)
        segment = next(s for s in segments if s.start <= at < s.end)
        from_timeline.append(segment.active)
    assert from_timeline == polled
    assert len({ids for ids in polled}) > 5, "the random schedule should change many times"


def test_vectorised_algorithm_1_matches_the_loop_over_cells():
    grid = load_map(MAPS / "building.yaml")
    x, y = 152.5 * 0.05, (1327 - 700.5) * 0.05  # the west corridor: long views both ways
    s = scan(grid, x, y, math.pi / 2, rng=np.random.default_rng(0))
    built = LogOddsMap(grid)
    built.integrate(s, UHG_08LX)
    reference = per_cell(grid, s, built.model, UHG_08LX)
    assert np.count_nonzero(reference) > 5_000
    np.testing.assert_allclose(built.log_odds - built.model.l0, reference, atol=1e-5)


def test_merge_matches_the_papers_algorithm_2_loops():
    base = np.zeros((300, 300), bool)
    base[::7, ::5] = True
    closures = random_closures(12, np.random.default_rng(5))
    small = [c for c in closures if c.shape.x2 <= 300 and c.shape.y2 <= 300] or closures[:1]
    assert np.array_equal(closed(base, small), paper_merge(base, [c.shape for c in small]))

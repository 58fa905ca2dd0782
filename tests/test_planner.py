"""The planner: exact 8-connected shortest paths with no corner cutting."""

from __future__ import annotations

import math
import os
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tvo_core.errors import NoPathError
from tvo_core.planning.footprint import inflate
from tvo_core.planning.planner import path_length, plan

from .helpers import blocked_from, brute_dijkstra, find, fuzz_examples
from .references import jump_table_eager

SQ2 = math.sqrt(2)


def assert_legal(blocked: np.ndarray, cells: np.ndarray) -> None:
    for (x0, y0), (x1, y1) in zip(cells[:-1], cells[1:]):
        dx, dy = x1 - x0, y1 - y0
        assert max(abs(dx), abs(dy)) == 1, "steps are to one of the 8 neighbours"
        assert not blocked[y1, x1]
        if dx and dy:
            assert not blocked[y0, x1] and not blocked[y1, x0], "no squeezing past a corner"


def test_straight_corridor():
    rows = """
    S....G
    """
    blocked = blocked_from(rows.replace("S", ".").replace("G", "."))
    path = plan(blocked, (0, 0), (5, 0))
    assert path.length == 5
    assert path.as_list() == [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0], [5, 0]]


def test_diagonal_costs_sqrt2():
    blocked = np.zeros((4, 4), bool)
    path = plan(blocked, (0, 0), (3, 3))
    assert path.length == pytest.approx(3 * SQ2)
    assert len(path.cells) == 4


def test_no_squeezing_between_touching_corners():
    rows = """
    .#
    #.
    """
    with pytest.raises(NoPathError, match="not connected"):
        plan(blocked_from(rows), (0, 0), (1, 1))


def test_goes_around_a_wall_on_the_short_side():
    rows = """
    .........
    .S..#..G.
    ....#....
    ....#....
    ....#....
    """
    blocked = blocked_from(rows.replace("S", ".").replace("G", "."))
    start, goal = find(rows, "S"), find(rows, "G")
    path = plan(blocked, start, goal)
    assert path.length == pytest.approx(4 + 2 * SQ2)
    assert_legal(blocked, path.cells)
    assert path.start == start and path.goal == goal


def test_corner_rule_costs_a_step_around_a_pillar():
    rows = """
    ...
    .#.
    ...
    """
    blocked = blocked_from(rows)
    # (0, 1) to (1, 0) would be one diagonal past the pillar's corner; it must go round.
    path = plan(blocked, (0, 1), (1, 0))
    assert path.length == 2


@pytest.mark.parametrize(
    "start, goal, message",
    [
        ((-1, 0), (2, 2), r"start \(-1, 0\) is outside the map \(3 x 3 pixels\)"),
        ((0, 0), (3, 0), r"goal \(3, 0\) is outside the map"),
        ((1, 1), (0, 0), r"start \(1, 1\) is on a blocked cell"),
        ((0, 0), (1, 1), r"goal \(1, 1\) is on a blocked cell"),
    ],
)
def test_bad_ends_name_which(start, goal, message):
    blocked = blocked_from("...\n.#.\n...")
    with pytest.raises(NoPathError, match=message):
        plan(blocked, start, goal)


def test_start_equals_goal():
    path = plan(np.zeros((3, 3), bool), (1, 1), (1, 1))
    assert path.length == 0 and path.as_list() == [[1, 1]]


def test_deterministic():
    rng = np.random.default_rng(1)
    blocked = rng.random((60, 60)) < 0.25
    blocked[0, 0] = blocked[59, 59] = False
    try:
        first = plan(blocked, (0, 0), (59, 59))
    except NoPathError:
        pytest.skip("seed gave a disconnected grid")
    for _ in range(3):
        again = plan(blocked, (0, 0), (59, 59))
        assert np.array_equal(first.cells, again.cells) and first.expanded == again.expanded


@pytest.mark.parametrize("algorithm", ["jps", "astar"])
def test_interpreted_kernel_gives_identical_results(algorithm):
    """The numba kernels and the same code run by CPython agree cell for cell."""
    rng = np.random.default_rng(7)
    for _ in range(6):
        blocked = rng.random((24, 31)) < 0.3
        blocked[0, 0] = blocked[-1, -1] = False
        try:
            fast = plan(blocked, (0, 0), (30, 23), algorithm=algorithm)
        except NoPathError as exc:
            with pytest.raises(NoPathError) as slow_exc:
                plan(blocked, (0, 0), (30, 23), compiled=False, algorithm=algorithm)
            assert str(slow_exc.value) == str(exc)
            continue
        slow = plan(blocked, (0, 0), (30, 23), compiled=False, algorithm=algorithm)
        assert np.array_equal(fast.cells, slow.cells)
        assert fast.length == slow.length and fast.expanded == slow.expanded


def test_ahead_of_time_just_in_time_and_cpython_kernels_agree(monkeypatch):
    """The install's compiled search (numba.pycc), numba's just-in-time one (the fallback) and
    CPython running the same code give the same path, cell for cell."""
    from tvo_core.planning import _compiled, planner

    if _compiled.load() is None:
        pytest.skip("the install did not compile the kernels ahead of time")
    rng = np.random.default_rng(11)
    for _ in range(8):
        blocked = rng.random((33, 47)) < 0.3
        blocked[0, 0] = blocked[-1, -1] = False
        answers = []
        for how in ("ahead", "jit", "cpython"):
            if how == "jit":
                monkeypatch.setattr(_compiled, "load", lambda: None)
            try:
                path = planner.plan(blocked, (0, 0), (46, 32), compiled=how != "cpython")
                answers.append((path.cells.tolist(), path.length, path.expanded))
            except NoPathError as exc:
                answers.append(str(exc))
        monkeypatch.undo()
        assert answers[0] == answers[1] == answers[2]


def test_the_compiled_distance_fields_and_routes_agree_with_numbas():
    from tvo_core.planning import _compiled, _field

    ahead = _compiled.load()
    if ahead is None:
        pytest.skip("the install did not compile the kernels ahead of time")
    rng = np.random.default_rng(5)
    for _ in range(10):
        blocked = (rng.random((29, 37)) < 0.3).astype(np.uint8)
        blocked[0, 0] = 0
        free = np.argwhere(blocked == 0)[:, ::-1]
        targets = free[rng.choice(len(free), 3)].astype(np.int64)
        for want in (np.zeros((0, 2), np.int64), targets):
            a = ahead.distance_field(blocked, 0, 0, want)
            b = _field.distance_field(blocked, 0, 0, want)
            c = _field.distance_field.py_func(blocked, 0, 0, want)
            assert np.array_equal(a, b) and np.array_equal(a, c)
        for x, y in targets:
            assert np.array_equal(ahead.descend(a, blocked, x, y), _field.descend(b, blocked, x, y))


def test_the_compiled_search_lets_other_threads_run():
    """As numba's kernels do (``nogil``): the console plans in a worker while it draws. With a
    long switch interval another thread can run Python only when the GIL is let go, so its
    timestamps fall inside the search only if the compiled search releases it."""
    import threading
    import time

    from tvo_core.planning import _compiled, planner

    ahead = _compiled.load()
    if ahead is None:
        pytest.skip("the install did not compile the kernels ahead of time")
    blocked = np.zeros((1200, 1200), bool)
    blocked[::4, 1:-1] = True  # a serpentine: the search walks the whole map
    blocked[::8, 1] = blocked[4::8, -2] = False
    grid = planner.pad(blocked)
    memo = planner.new_memo(grid)
    s = planner._Scratch.for_cells(grid.size, 2 * grid.size + 16)
    window: list[float] = []

    def run() -> None:
        window.append(time.perf_counter())
        ahead.jps(grid, memo, 1, 1, 1200, 1200, s.parent, s.g_cost, s.state, s.opened, *s.heap, s.stack)
        window.append(time.perf_counter())

    before = sys.getswitchinterval()
    sys.setswitchinterval(0.5)
    try:
        worker = threading.Thread(target=run)
        stamps = []
        worker.start()
        while worker.is_alive():
            stamps.append(time.perf_counter())
        worker.join()
    finally:
        sys.setswitchinterval(before)
    assert window[1] - window[0] > 0.005, "the search ran long enough to tell"
    assert any(window[0] < t < window[1] for t in stamps), "another thread ran while the search did"


@pytest.mark.skipif(os.environ.get("CI") != "true", reason="an install without a C compiler falls back to numba")
def test_ci_installs_compile_the_search_ahead_of_time():
    """On CI (which has gcc) the install must have built the extension, or the tests above
    that hold it to the other kernels would skip unseen."""
    from tvo_core.planning import _compiled

    assert _compiled.load() is not None, f"no {_compiled.module_name()} built by pip install (see setup.py)"


def test_a_kernel_edited_after_the_install_is_not_run_stale(tmp_path, monkeypatch):
    from tvo_core.planning import _compiled

    for name in _compiled.SOURCES:
        (tmp_path / name).write_bytes((_compiled.HERE / name).read_bytes())
    monkeypatch.setattr(_compiled, "HERE", tmp_path)
    built_for = _compiled.module_name()
    (tmp_path / "_jps.py").write_text((tmp_path / "_jps.py").read_text() + "\n# edited\n")
    assert _compiled.module_name() != built_for, "the extension's name follows the sources"


@st.composite
def grids(draw):
    h = draw(st.integers(1, 14))
    w = draw(st.integers(1, 14))
    density = draw(st.sampled_from([0.0, 0.15, 0.3, 0.45]))
    seed = draw(st.integers(0, 2**32 - 1))
    blocked = np.random.default_rng(seed).random((h, w)) < density
    sx, sy = draw(st.integers(0, w - 1)), draw(st.integers(0, h - 1))
    gx, gy = draw(st.integers(0, w - 1)), draw(st.integers(0, h - 1))
    blocked[sy, sx] = blocked[gy, gx] = False
    return blocked, (sx, sy), (gx, gy)


@pytest.mark.parametrize("algorithm", ["jps", "jps-jit", "astar"])
@settings(max_examples=fuzz_examples(300), deadline=None)
@given(case=grids())
def test_optimal_against_brute_force_dijkstra(algorithm, case):
    """``jps`` runs the install's compiled search when there is one; ``jps-jit`` numba's, the
    fallback without a C compiler."""
    import contextlib
    from unittest import mock

    from tvo_core.planning import _compiled

    blocked, start, goal = case
    best = brute_dijkstra(blocked, start, goal)
    jit = mock.patch.object(_compiled, "load", lambda: None) if algorithm == "jps-jit" else contextlib.nullcontext()
    with jit:
        algorithm = algorithm.removesuffix("-jit")
        if math.isinf(best):
            with pytest.raises(NoPathError):
                plan(blocked, start, goal, algorithm=algorithm)
            return
        path = plan(blocked, start, goal, algorithm=algorithm)
    assert path.length == pytest.approx(best, abs=1e-9)
    assert path_length(path.cells) == pytest.approx(path.length)
    assert_legal(blocked, path.cells)
    assert path.start == start and path.goal == goal


def test_heap_overflow_retries_transparently(monkeypatch):
    from tvo_core.planning import planner

    monkeypatch.setattr(planner, "_HEAP_START", 4)
    blocked = np.zeros((40, 40), bool)
    blocked[5:35, 20] = True
    path = planner.plan(blocked, (0, 20), (39, 20))
    assert path.length == pytest.approx(brute_dijkstra(blocked, (0, 20), (39, 20)))


def test_inflation_by_radius_measures_between_squares():
    blocked = np.zeros((9, 9), bool)
    blocked[4, 4] = True
    tiny = inflate(blocked, 0.1)
    assert tiny[3:6, 3:6].all() and tiny.sum() == 9, "every cell touching the wall's square, diagonals too"
    grown = inflate(blocked, 1.0)
    assert grown[4, 2] and grown[2, 4] and not grown[2, 2]  # squares 1 apart straight, sqrt 2 diagonally
    assert inflate(blocked, 1.5)[2, 2]
    assert not blocked[4, 3], "inflation never changes its input"


def test_jps_and_astar_agree_on_a_real_sized_map():
    """Big open rooms, speckle and a long detour: the two kernels find equal lengths."""
    from tvo_core.data import SCHEDULES
    from tvo_core.maps.mapio import load_map
    from tvo_core.planning.planner import Planner
    from tvo_core.planning.with_closures import closed
    from tvo_core.schedules.checking import load_schedule

    schedule = load_schedule(SCHEDULES / "lunch.yaml")
    blocked = closed(load_map(schedule.map_path).blocked(), schedule.closures)
    s, g = schedule.places["S"], schedule.places["G"]
    jps = Planner(blocked).plan(s, g)
    astar = Planner(blocked, algorithm="astar").plan(s, g)
    assert jps.length == pytest.approx(astar.length, abs=1e-9)
    assert jps.expanded < astar.expanded / 3
    assert_legal(blocked, jps.cells)
    planner = Planner(blocked)
    for goal in [(152, 1187), (1001, 402), s]:
        assert planner.plan(s, goal).length == pytest.approx(plan(blocked, s, goal, algorithm="astar").length, abs=1e-9)


def test_a_corridor_longer_than_int16_is_planned_exactly():
    """Jump distances past 32,767 cells once wrapped around and gave a false NoPathError."""
    from tvo_core.planning.planner import Planner

    corridor = np.zeros((1, 40000), bool)
    jps, astar = Planner(corridor), Planner(corridor, algorithm="astar")
    for start, goal in (((5, 0), (39000, 0)), ((39999, 0), (0, 0)), ((100, 0), (33000, 0))):
        assert jps.plan(start, goal).length == astar.plan(start, goal).length == abs(goal[0] - start[0])
    tall = np.zeros((40000, 3), bool)
    assert Planner(tall).plan((1, 10), (1, 39990)).length == 39980


@settings(max_examples=fuzz_examples(60), deadline=None)
@given(case=grids(), more=st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 10**6)), max_size=4))
def test_one_planner_many_searches_stays_exact_and_its_memo_matches_the_eager_table(case, more):
    """The jump memo that searches fill lazily holds exactly JPS+'s eagerly built table wherever
    it has an entry, and searches that reuse a Planner's memo and scratch (after paths found,
    refused and unreachable) find the brute-force length every time and leave the scratch clean."""
    from tvo_core.planning.planner import Planner

    blocked, start, goal = case
    h, w = blocked.shape
    planner = Planner(blocked)
    free = np.flatnonzero(~blocked.ravel())
    pairs = [(start, goal)] + [
        (
            (int(free[a % len(free)] % w), int(free[a % len(free)] // w)),
            (int(free[b % len(free)] % w), int(free[b % len(free)] // w)),
        )
        for a, b in more
    ]
    for s, g in pairs + pairs[:1]:
        best = brute_dijkstra(blocked, s, g)
        if math.isinf(best):
            with pytest.raises(NoPathError):
                planner.plan(s, g)
        else:
            assert planner.plan(s, g).length == pytest.approx(best, abs=1e-9)
        assert planner._scratch is not None and not planner._scratch.state.any()
    eager = jump_table_eager(planner.grid)
    known = planner.memo != 0
    assert np.array_equal(planner.memo[known], eager[known])


def test_a_planner_that_outgrows_its_open_list_keeps_its_memo_and_stays_exact(monkeypatch):
    from tvo_core.planning import planner

    monkeypatch.setattr(planner, "_HEAP_START", 2)
    rng = np.random.default_rng(4)
    blocked = rng.random((60, 60)) < 0.25
    blocked[0, 0] = blocked[59, 59] = blocked[0, 59] = False
    one = planner.Planner(blocked)
    for goal in ((59, 59), (59, 0), (59, 59)):
        best = brute_dijkstra(blocked, (0, 0), goal)
        if math.isinf(best):
            continue
        assert one.plan((0, 0), goal).length == pytest.approx(best, abs=1e-9)
    assert len(one._scratch.stack) > 2 and not one._scratch.state.any()

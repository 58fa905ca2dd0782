"""The way out of closures the robot stands in, on the compiled distance field: a hand-drawn
corridor, and random sites against the heapq search tvo used before (tests/references.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tvo_core.errors import NoPathError
from tvo_core.planning.escape import ESCAPE_WEIGHT, escape_route
from tvo_core.planning.planner import Planner

from .helpers import blocked_from, find, fuzz_examples
from .references import escape_heapq

CORRIDOR = """
#################
#...............#
#....cccccc.....#
#....ccRccc...G.#
#....cccccc.....#
#...............#
#################
"""


def _length(route: list[tuple[int, int]]) -> float:
    return sum(math.hypot(bx - ax, by - ay) for (ax, ay), (bx, by) in zip(route, route[1:]))


def test_out_of_a_closure_towards_the_goal_and_through_the_closure_only():
    walls = blocked_from(CORRIDOR.replace("c", ".").replace("R", ".").replace("G", "."))
    closed = walls | blocked_from(CORRIDOR.replace("c", "#").replace("R", "#").replace("G", "."))
    robot, goal = find(CORRIDOR, "R"), find(CORRIDOR, "G")
    route = escape_route(walls, closed, robot, goal, slack=40, sectors=16)
    assert route[0] == robot
    ex, ey = route[-1]
    assert not closed[ey, ex], "it ends outside the closure"
    assert all(closed[y, x] for x, y in route[:-1]), "and stays inside until it leaves"
    assert ex > robot[0], "the goal is east: it leaves east, not back west the way it is nearer"
    steps = list(zip(route, route[1:]))
    assert all(max(abs(bx - ax), abs(by - ay)) == 1 for (ax, ay), (bx, by) in steps)


def test_no_exit_reachable_gives_no_way_out():
    walls = blocked_from("#####\n#...#\n#####")
    closed = walls.copy()
    closed[1, 1:4] = True
    assert escape_route(walls, closed, (2, 1), (3, 1), slack=10, sectors=16) == []


@st.composite
def sites(draw):
    h, w = draw(st.integers(5, 14)), draw(st.integers(5, 14))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    walls = rng.random((h, w)) < draw(st.floats(0.0, 0.3))
    closed = walls.copy()
    x0, y0 = draw(st.integers(0, w - 1)), draw(st.integers(0, h - 1))
    x1, y1 = draw(st.integers(x0, w - 1)), draw(st.integers(y0, h - 1))
    closed[y0 : y1 + 1, x0 : x1 + 1] = True
    robot = (draw(st.integers(x0, x1)), draw(st.integers(y0, y1)))
    walls[robot[1], robot[0]] = False
    free = np.argwhere(~closed)
    if len(free) == 0:
        return None
    gy, gx = free[draw(st.integers(0, len(free) - 1))]
    return walls, closed, robot, (int(gx), int(gy)), draw(st.floats(0.0, 12.0))


@settings(max_examples=fuzz_examples(150), deadline=None)
@given(sites())
def test_the_kernel_escape_is_as_good_as_the_heapq_search(site):
    if site is None:
        return
    walls, closed, robot, goal, slack = site
    expected = escape_heapq(walls, closed, robot, goal, slack, 16)
    route = escape_route(walls, closed, robot, goal, slack=slack, sectors=16)
    if expected is None:
        assert route == []
        return
    way, exit_cell = expected
    assert route and route[0] == robot and not closed[route[-1][1], route[-1][0]]
    planner = Planner(closed)

    def cost(length: float, end: tuple[int, int]) -> float:
        try:
            return ESCAPE_WEIGHT * length + planner.plan(end, goal).length
        except NoPathError:
            return math.inf

    # The same choice, or one exactly as good: ties between exits may fall either way. With no
    # exit that leads on to the goal, both take the nearest exit.
    ours, theirs = cost(_length(route), route[-1]), cost(way, exit_cell)
    if math.isinf(theirs):
        assert math.isinf(ours) and _length(route) == pytest.approx(way, rel=1e-9, abs=1e-9)
    else:
        assert ours == pytest.approx(theirs, rel=1e-9, abs=1e-9)

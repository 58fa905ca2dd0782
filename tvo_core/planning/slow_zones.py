"""Slow zones on the grid: the speed allowed in each cell, and the route of least time through them.

A zone's limit holds wherever the robot's body overlaps it, so each zone grows by the robot's
planning radius by the closures' own rule (:mod:`.footprint`): the cells where the robot's centre
is slowed, the cells Nav2's speed filter, which reads the cell under the centre, must be given.
Where zones overlap the lowest limit holds. Without an active zone the planners stay the plain
shortest-path search; with one the route is the one of least time (:mod:`._timed`), exact for the
grid, and its length and time are both reported.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ..errors import NoPathError
from ..schedules.closure import Closure
from . import _compiled
from .footprint import grown_window
from .planner import FOUND, Path, Point, check_endpoint, heap_search, path_length


@dataclass(frozen=True)
class Pace:
    """What turns cells into seconds: the robot's top speed (m/s) and the map's cell size (m)."""

    top_speed: float
    cell_m: float


def speed_field(shape: tuple[int, int], zones: Sequence[Closure], grow: float, top_speed: float) -> np.ndarray | None:
    """The fastest the robot's centre may go in each cell (m/s, ``top_speed`` outside every zone),
    with ``zones`` grown by ``grow`` cells; None when no zone applies."""
    limited = [z for z in zones if z.limit is not None]
    if not limited:
        return None
    speeds = np.full(shape, float(top_speed))
    for zone in limited:
        assert zone.limit is not None
        rows, cols, cells = grown_window(shape, zone.shape, grow)  # the zone's own area, not the map's
        here = speeds[rows, cols]
        np.minimum(here, zone.limit.mps(top_speed), out=here, where=cells)
    return speeds


def travel_time(cells: np.ndarray, speeds: np.ndarray | None, pace: Pace) -> float:
    """Seconds to drive ``cells`` (N, 2 [x, y]) at the speeds allowed, each step half in each cell
    (the search's own cost, so a route's time is the one it was chosen for)."""
    if len(cells) < 2:
        return 0.0
    if speeds is None:
        return path_length(cells) * pace.cell_m / pace.top_speed
    slow = pace.cell_m / speeds[cells[:, 1], cells[:, 0]]
    steps = np.where(np.abs(np.diff(cells, axis=0)).sum(axis=1) == 2, math.sqrt(2.0), 1.0)
    return float((steps * 0.5 * (slow[:-1] + slow[1:])).sum())


def _kernel(compiled: bool) -> tuple[Any, Any]:
    """The search and its trace: compiled ahead of time when the install built them (no numba
    to load, see :mod:`._compiled`), else numba's, else (``compiled=False``) CPython's."""
    if compiled:
        return _compiled.kernel("timed_astar"), _compiled.kernel("astar_trace")
    from . import _astar, _timed

    search: Any = _timed.timed_astar  # a numba dispatcher: its Python source is py_func
    trace: Any = _astar.trace
    return search.py_func, trace.py_func


def plan_timed(
    blocked: np.ndarray, speeds: np.ndarray, start: Point, goal: Point, pace: Pace, *, compiled: bool = True
) -> Path:
    """The route of least time from ``start`` to ``goal`` avoiding ``blocked`` at ``speeds``
    (m/s per cell, see :func:`speed_field`); raises :class:`NoPathError` as :func:`.planner.plan`."""
    check_endpoint(blocked, start, "start")
    check_endpoint(blocked, goal, "goal")
    search, trace = _kernel(compiled)
    grid = np.ascontiguousarray(blocked, dtype=np.uint8)
    slow = np.ascontiguousarray(pace.cell_m / speeds, dtype=np.float64)
    fastest = pace.cell_m / pace.top_speed
    w = grid.shape[1]
    t0 = time.perf_counter()
    status, expanded, parent = heap_search(search, grid.shape, grid, slow, fastest, *start, *goal)
    elapsed = (time.perf_counter() - t0) * 1000.0
    if status != FOUND:
        raise NoPathError(
            f"no path from ({start[0]}, {start[1]}) to ({goal[0]}, {goal[1]}): they are not connected "
            f"({expanded:,} cells expanded from the start)"
        )
    cells = trace(parent, goal[1] * w + goal[0], w)
    return Path(cells, path_length(cells), int(expanded), elapsed, travel_time(cells, speeds, pace))

"""Exact shortest paths on the 8-connected grid: the paper's A* (straight 1, diagonal sqrt 2).

``plan(blocked, start, goal)`` is a plain function over a boolean array; it raises
:class:`~tvo_core.errors.NoPathError` instead of returning a flag. A diagonal step is allowed
only when both orthogonal neighbours are free, so the robot never squeezes between two
obstacles that touch at a corner.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from . import astar_kernel
from .errors import NoPathError
from .grid import OccupancyGrid

SQRT2 = math.sqrt(2.0)
#: Open-list entries to start with (12 MB); a search that needs more retries with 4x as many.
_HEAP_START = 1 << 19
Point = tuple[int, int]


@dataclass(frozen=True, eq=False)
class Path:
    """A planned path: ``cells`` is (N, 2) int [x, y] from start to goal, both included."""

    cells: np.ndarray
    length: float
    expanded: int
    elapsed_ms: float = 0.0

    @property
    def start(self) -> Point:
        return int(self.cells[0, 0]), int(self.cells[0, 1])

    @property
    def goal(self) -> Point:
        return int(self.cells[-1, 0]), int(self.cells[-1, 1])

    def as_list(self) -> list[list[int]]:
        return self.cells.tolist()


def path_length(cells: np.ndarray) -> float:
    """Length in cells: straight steps count 1 and diagonal steps sqrt 2."""
    if len(cells) < 2:
        return 0.0
    steps = np.abs(np.diff(cells, axis=0)).sum(axis=1)
    diagonal = int(np.count_nonzero(steps == 2))
    straight = int(len(steps) - diagonal)
    return straight + diagonal * SQRT2


def _describe(point: Point) -> str:
    return f"({point[0]}, {point[1]})"


def check_endpoint(blocked: np.ndarray, point: Point, which: str) -> None:
    """Raise :class:`NoPathError` if ``point`` is off the map or blocked."""
    h, w = blocked.shape
    x, y = point
    if not (0 <= x < w and 0 <= y < h):
        raise NoPathError(f"{which} {_describe(point)} is outside the map ({w} x {h} pixels)")
    if blocked[y, x]:
        raise NoPathError(f"{which} {_describe(point)} is on a blocked cell")


_warm = False


def warm_up() -> None:
    """Load the compiled kernel (from numba's cache) now, so the first timing is the search's."""
    global _warm
    if not _warm:
        one = np.zeros((1, 2), dtype=np.uint8)
        parent = np.empty(2, dtype=np.int64)
        astar_kernel.astar(one, 0, 0, 1, 0, parent, np.empty(4), np.empty(4), np.empty(4, dtype=np.int64))
        astar_kernel.trace(parent, 1, 2)
        _warm = True


def plan(blocked: np.ndarray, start: Point, goal: Point, *, compiled: bool = True) -> Path:
    """The shortest path from ``start`` to ``goal`` avoiding ``blocked`` (bool, H x W).

    ``compiled=False`` runs the very same kernel interpreted; it exists for tests and for
    debugging and returns identical results, only slower.
    """
    check_endpoint(blocked, start, "start")
    check_endpoint(blocked, goal, "goal")
    grid = np.ascontiguousarray(blocked, dtype=np.uint8)
    h, w = grid.shape
    parent = np.empty(h * w, dtype=np.int64)
    if compiled:
        warm_up()
    kernel = astar_kernel.astar if compiled else astar_kernel.astar.py_func
    capacity = min(h * w + 1, _HEAP_START)
    t0 = time.perf_counter()
    while True:
        heap = (np.empty(capacity), np.empty(capacity), np.empty(capacity, dtype=np.int64))
        status, expanded = kernel(grid, int(start[0]), int(start[1]), int(goal[0]), int(goal[1]),
                                  parent, *heap)
        if status != astar_kernel.HEAP_FULL:
            break
        capacity *= 4
    elapsed = (time.perf_counter() - t0) * 1000.0
    if status == astar_kernel.NOT_FOUND:
        raise NoPathError(
            f"no path from {_describe(start)} to {_describe(goal)}: they are not connected "
            f"({expanded:,} cells reachable from the start)"
        )
    tracer = astar_kernel.trace if compiled else astar_kernel.trace.py_func
    cells = tracer(parent, int(goal[1]) * w + int(goal[0]), w)
    return Path(cells=cells, length=path_length(cells), expanded=int(expanded), elapsed_ms=elapsed)


def inflate(blocked: np.ndarray, radius_cells: float) -> np.ndarray:
    """Block every cell whose centre lies within ``radius_cells`` of a blocked cell's centre."""
    if radius_cells <= 0 or not blocked.any():
        return blocked.copy()
    from scipy.ndimage import distance_transform_edt  # imported only when inflation is asked for

    distance = distance_transform_edt(~blocked)
    return distance <= radius_cells


def blocked_for(grid: OccupancyGrid, *, radius_m: float = 0.0, allow_unknown: bool = False) -> np.ndarray:
    """The cells a robot of ``radius_m`` may not occupy on ``grid``."""
    blocked = grid.blocked(allow_unknown=allow_unknown)
    if radius_m > 0:
        blocked = inflate(blocked, radius_m / grid.resolution)
    return blocked


def explain_endpoint(grid: OccupancyGrid, blocked: np.ndarray, point: Point, which: str,
                     *, allow_unknown: bool = False) -> None:
    """Like :func:`check_endpoint`, but says whether the cell is occupied, unknown or too close."""
    h, w = blocked.shape
    x, y = point
    if not (0 <= x < w and 0 <= y < h):
        raise NoPathError(f"{which} {_describe(point)} is outside the map ({w} x {h} pixels)")
    if not blocked[y, x]:
        return
    value = int(grid.data[y, x])
    if value >= 100:
        raise NoPathError(f"{which} {_describe(point)} is on an occupied cell")
    if value < 0 and not allow_unknown:
        raise NoPathError(f"{which} {_describe(point)} is on an unknown cell (use --allow-unknown to permit)")
    raise NoPathError(f"{which} {_describe(point)} is too close to an obstacle for the robot's radius")


def plan_on_grid(grid: OccupancyGrid, start: Point, goal: Point, *, radius_m: float = 0.0,
                 allow_unknown: bool = False) -> Path:
    """Plan on a map, with reasons that name what is wrong with either end."""
    blocked = blocked_for(grid, radius_m=radius_m, allow_unknown=allow_unknown)
    explain_endpoint(grid, blocked, start, "start", allow_unknown=allow_unknown)
    explain_endpoint(grid, blocked, goal, "goal", allow_unknown=allow_unknown)
    return plan(blocked, start, goal)

"""Exact shortest paths on the 8-connected grid: the paper's A* (straight 1, diagonal sqrt 2).

``plan(blocked, start, goal)`` is a plain function over a boolean array; it raises
:class:`~tvo_core.errors.NoPathError` instead of returning a flag. A diagonal step is allowed
only when both orthogonal neighbours are free, so the robot never squeezes between two
obstacles that touch at a corner.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, replace
from types import ModuleType
from typing import Any

import numpy as np

from ..errors import NoPathError
from ..maps.grid import OccupancyGrid
from . import _compiled
from .footprint import inflate_walls

SQRT2 = math.sqrt(2.0)
#: Open-list entries to start with: two per cell, at most 64 M. ``np.empty`` is lazy, so only
#: the entries a search uses cost memory; one that needs more retries with 4x as many.
_HEAP_START = 1 << 26
Point = tuple[int, int]


@dataclass(frozen=True, eq=False)
class Path:
    """A planned path: ``cells`` is (N, 2) int [x, y] from start to goal, both included."""

    cells: np.ndarray
    length: float
    expanded: int
    elapsed_ms: float = 0.0
    #: Seconds at the robot's top speed and the slow zones' limits, when planned for a robot
    #: (:mod:`.slow_zones`); None for a plain shortest path.
    time_s: float | None = None

    @property
    def start(self) -> Point:
        return int(self.cells[0, 0]), int(self.cells[0, 1])

    @property
    def goal(self) -> Point:
        return int(self.cells[-1, 0]), int(self.cells[-1, 1])

    def as_list(self) -> list[list[int]]:
        cells: list[list[int]] = self.cells.tolist()
        return cells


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


ALGORITHMS = ("jps", "astar")
FOUND, NOT_FOUND, HEAP_FULL = 1, 0, -1  # the kernels' status codes (see astar_kernel)


def _kernels() -> tuple[ModuleType, ModuleType]:
    """The just-in-time search modules, imported on first use: numba's import and cache load
    cost a few hundred milliseconds that a console should not spend before its first frame."""
    from . import _astar as astar_kernel
    from . import _jps as jps_kernel

    return astar_kernel, jps_kernel


def _search_kernels(algorithm: str, compiled: bool) -> tuple[Any, Any]:
    """The search and trace functions: jump point search compiled ahead of time when the
    install built it (no numba to load, see :mod:`._compiled`), else numba's, else CPython's."""
    if algorithm == "jps" and compiled:
        ahead = _compiled.load()
        if ahead is not None:
            return ahead.jps, ahead.trace
    module = _kernels()[0 if algorithm == "astar" else 1]
    search, trace = getattr(module, algorithm), module.trace
    return (search, trace) if compiled else (search.py_func, trace.py_func)


def pad(blocked: np.ndarray) -> np.ndarray:
    """The grid as uint8 with a blocked border one cell wide, so the JPS kernel needs no bounds
    checks: every coordinate inside it is shifted by (1, 1)."""
    h, w = blocked.shape
    grid = np.ones((h + 2, w + 2), np.uint8)
    grid[1:-1, 1:-1] = blocked
    return grid


def new_memo(grid: np.ndarray) -> np.ndarray:
    """An empty jump memo for a padded grid: (4, H, W) int16 zeros, allocated lazily (the
    entries are described in :mod:`._jps`)."""
    return np.zeros((4,) + grid.shape, np.int16)


def _first_capacity(n_cells: int) -> int:
    """The open list a search on ``n_cells`` starts with (grown four times over when it fills)."""
    return min(2 * n_cells + 16, _HEAP_START)


def _empty_heap(capacity: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return np.empty(capacity), np.empty(capacity), np.empty(capacity, dtype=np.int64)


def heap_search(search: Any, shape: tuple[int, ...], *args: Any) -> tuple[int, int, np.ndarray]:
    """Run an A* kernel, ``search(*args, parent, hf, hg, hn)`` (:mod:`._astar`'s convention), on
    a grid of ``shape``, with a heap four times larger each time it fills: (status, expanded, parent)."""
    h, w = shape
    parent = np.empty(h * w, dtype=np.int64)
    capacity = _first_capacity(h * w)
    while True:
        status, expanded = search(*args, parent, *_empty_heap(capacity))
        if status != HEAP_FULL:
            return status, expanded, parent
        capacity *= 4


@dataclass(frozen=True, eq=False)
class _Scratch:
    """One search's working memory, kept by a Planner and left clean by every search."""

    parent: np.ndarray
    g_cost: np.ndarray
    state: np.ndarray
    opened: np.ndarray
    heap: tuple[np.ndarray, np.ndarray, np.ndarray]
    stack: np.ndarray

    @classmethod
    def for_cells(cls, n_cells: int, capacity: int) -> _Scratch:
        # np.empty and np.zeros are lazy: only the pages a search touches cost memory.
        return cls(
            parent=np.empty(n_cells, np.int32),
            g_cost=np.empty(n_cells),
            state=np.zeros(n_cells, np.uint8),
            opened=np.empty(n_cells, np.int32),
            heap=_empty_heap(capacity),
            stack=np.empty(capacity, np.int64),
        )


_warm: set[str] = set()
_warm_lock = threading.Lock()


def warm_up(algorithm: str = "jps") -> None:
    """Load the compiled kernels (from numba's cache) now, so timings are the search's own.
    Threads that ask at once (the console's workers) load them once, behind a lock."""
    with _warm_lock:
        if algorithm in _warm or (algorithm == "jps" and _compiled.load() is not None):
            return
        astar_kernel, jps_kernel = _kernels()
        if algorithm == "jps":
            Planner(np.zeros((1, 2), bool), compiled=True, _warm=True).plan((0, 0), (1, 0))
        else:
            one = np.zeros((1, 2), dtype=np.uint8)
            parent = np.empty(2, dtype=np.int64)
            astar_kernel.astar(one, 0, 0, 1, 0, parent, *_empty_heap(4))
            astar_kernel.trace(parent, 1, 2)
        _warm.add(algorithm)


class Planner:
    """Shortest paths on one blocked grid (bool, H x W). Build it once, plan many times.

    ``algorithm`` is ``"jps"`` (jump point search, the default) or ``"astar"``. Both return an
    optimal path, possibly different ones of equal length. A JPS planner costs nothing to build:
    it remembers the jump distances its searches walk (see :mod:`._jps`) and reuses its scratch
    memory, so later searches on the same grid are faster than the first. ``compiled=False``
    runs the very same kernels in CPython: for tests and debugging, with identical results.
    A Planner's memory is its own: use one from one thread at a time (``plan`` makes its own).
    """

    def __init__(
        self, blocked: np.ndarray, *, algorithm: str = "jps", compiled: bool = True, _warm: bool = False
    ) -> None:
        if algorithm not in ALGORITHMS:
            raise ValueError(f"algorithm must be one of {ALGORITHMS}, got {algorithm!r}")
        self.blocked = blocked
        self.algorithm = algorithm
        self.compiled = compiled
        if compiled and not _warm:
            warm_up(algorithm)
        self._search_kernel, self._trace = _search_kernels(algorithm, compiled)
        t0 = time.perf_counter()
        if algorithm == "jps":
            self.grid = pad(blocked)  # coordinates inside shift by (1, 1)
            self.memo = new_memo(self.grid)
        else:
            self.grid = np.ascontiguousarray(blocked, dtype=np.uint8)
        self.prepare_ms = (time.perf_counter() - t0) * 1000.0
        self._scratch: _Scratch | None = None

    def _search(self, ends: tuple[int, int, int, int]) -> tuple[int, int, np.ndarray]:
        h, w = self.grid.shape
        if self.algorithm == "astar":
            return heap_search(self._search_kernel, self.grid.shape, self.grid, *ends)
        search = self._search_kernel
        if self._scratch is None:
            self._scratch = _Scratch.for_cells(h * w, _first_capacity(h * w))
        while True:
            s = self._scratch
            status, expanded = search(
                self.grid, self.memo, *ends, s.parent, s.g_cost, s.state, s.opened, *s.heap, s.stack
            )
            if status != HEAP_FULL:
                return status, expanded, s.parent
            # The search left its scratch clean; a larger open list, the rest kept.
            capacity = len(s.stack) * 4
            self._scratch = replace(s, heap=_empty_heap(capacity), stack=np.empty(capacity, np.int64))

    def plan(self, start: Point, goal: Point) -> Path:
        check_endpoint(self.blocked, start, "start")
        check_endpoint(self.blocked, goal, "goal")
        w = self.grid.shape[1]
        shift = 1 if self.algorithm == "jps" else 0
        ends = (int(start[0]) + shift, int(start[1]) + shift, int(goal[0]) + shift, int(goal[1]) + shift)
        t0 = time.perf_counter()
        status, expanded, parent = self._search(ends)
        elapsed = (time.perf_counter() - t0) * 1000.0
        if status == NOT_FOUND:
            raise NoPathError(
                f"no path from {_describe(start)} to {_describe(goal)}: they are not connected "
                f"({expanded:,} cells expanded from the start)"
            )
        cells = self._trace(parent, ends[3] * w + ends[2], w)
        if shift:
            cells -= shift
        return Path(cells=cells, length=path_length(cells), expanded=int(expanded), elapsed_ms=elapsed)


def plan(blocked: np.ndarray, start: Point, goal: Point, *, compiled: bool = True, algorithm: str = "jps") -> Path:
    """The shortest path from ``start`` to ``goal`` avoiding ``blocked`` (bool, H x W).

    Raises :class:`NoPathError` naming the end that is off the map or blocked, or saying that
    the two are not connected. For many searches on one grid, build a :class:`Planner` once.
    """
    return Planner(blocked, algorithm=algorithm, compiled=compiled).plan(start, goal)


def blocked_for(grid: OccupancyGrid, *, radius_m: float = 0.0, allow_unknown: bool = False) -> np.ndarray:
    """The cells where a robot of ``radius_m`` may not put its centre on ``grid`` (see footprint)."""
    blocked = grid.blocked(allow_unknown=allow_unknown)
    if radius_m > 0:
        blocked = inflate_walls(blocked, radius_m / grid.resolution)
    return blocked


def explain_endpoint(
    grid: OccupancyGrid,
    blocked: np.ndarray,
    point: Point,
    which: str,
    *,
    allow_unknown: bool = False,
    unknown_hint: str = " (use --allow-unknown to permit)",
) -> None:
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
        raise NoPathError(f"{which} {_describe(point)} is on an unknown cell{unknown_hint}")
    raise NoPathError(
        f"{which} {_describe(point)} is too close to an obstacle or the map's edge for the robot's radius"
    )


class GuidedPlanner:
    """Shortest paths to one goal on grids that differ from a base only by cells closed on it,
    each search guided by ``to_goal``, the exact distance to the goal on the base (:mod:`._guided`).

    Its working memory is kept from one search to the next: fresh memory costs a page fault for
    every page a search touches, which took two thirds of the time of a search of the forecast.
    One thread at a time, as a :class:`Planner`."""

    def __init__(self, to_goal: np.ndarray, goal: Point) -> None:
        self.to_goal, self.goal = np.ascontiguousarray(to_goal, dtype=np.float64), goal
        n_cells = to_goal.size
        self._search = _compiled.kernel("guided_astar")
        self._trace = _compiled.kernel("astar_trace")
        self._cells = (np.empty(n_cells, np.int64), np.empty(n_cells), np.zeros(n_cells, np.uint8))
        self._open_list(_first_capacity(n_cells))

    def _open_list(self, capacity: int) -> None:
        """The open entries' arrays (f, g, cell, next in its bucket), ``capacity`` entries each."""
        self._capacity = capacity
        self._entries = (*_empty_heap(capacity), np.empty(capacity, np.int64))

    def plan(self, blocked: np.ndarray, start: Point) -> Path | None:
        """The shortest path from ``start`` on ``blocked`` (uint8, the base with cells closed);
        None when there is none. The ends must be free: the caller checks them."""
        w = blocked.shape[1]
        (sx, sy), (gx, gy) = start, self.goal
        t0 = time.perf_counter()
        while True:
            status, expanded = self._search(blocked, self.to_goal, sx, sy, gx, gy, *self._cells, *self._entries)
            if status != HEAP_FULL:
                break
            self._open_list(self._capacity * 4)
        if status != FOUND:
            return None
        cells = self._trace(self._cells[0], gy * w + gx, w)
        return Path(cells, path_length(cells), int(expanded), (time.perf_counter() - t0) * 1000.0)

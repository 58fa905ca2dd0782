"""The robot's body on the grid: which cells its centre may occupy, exactly, for a disc of radius r.

A cell is blocked for the robot when some point of it lies within ``r`` of some point of an
occupied cell: the distance between the two *squares*, not between their centres, is at most
``r``. So wherever in a free cell the robot's centre is, its whole disc is more than ``r`` from
every occupied cell. (Inflating by centre distances, as before, let the disc overlap a wall by up
to half a cell.)

Between cells (i, j) and (k, l) the squares are ``hypot(max(0, |i-k| - 1), max(0, |j-l| - 1))``
apart: the centre distance to the 3 x 3 block around the occupied cell. So the exact rule is one
3 x 3 dilation and one Euclidean distance transform. Closures grow by the same rule: rects in
closed form, polygons by inflating the cells they cover (:mod:`tvo_core.maps.polygon`), in a
window around them.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Iterable

import numpy as np

from ..kept import Kept
from ..maps.geometry import Rect
from ..maps.grid import OccupancyGrid
from ..maps.polygon import Shape

#: Up to this radius (cells) a body is inflated by shifting rows, about 4 r + 1 passes over the
#: map; beyond it one distance transform is cheaper. Both give exactly the same cells.
SHIFT_RADIUS = 32


def inflate(blocked: np.ndarray, radius_cells: float) -> np.ndarray:
    """Cells whose square lies within ``radius_cells`` of a blocked cell's square (a new array)."""
    if radius_cells <= 0 or not blocked.any():
        return blocked.copy()
    around = _dilate_3x3(np.asarray(blocked, bool))
    if radius_cells > SHIFT_RADIUS:
        from scipy.ndimage import distance_transform_edt  # only for bodies this large

        return np.asarray(distance_transform_edt(~around) <= radius_cells)
    return _dilate_disc(around, radius_cells)


def inflate_walls(blocked: np.ndarray, radius_cells: float) -> np.ndarray:
    """:func:`inflate` for a whole map, beyond whose edge nothing is known: the cells within
    ``radius_cells`` of the edge are blocked as if a wall ran round it (as Nav2's footprint checks
    count a footprint cell off the costmap as lethal), so no part of the body leaves the map."""
    if radius_cells <= 0:
        return blocked.copy()
    framed = np.ones((blocked.shape[0] + 2, blocked.shape[1] + 2), bool)
    framed[1:-1, 1:-1] = blocked
    return inflate(framed, radius_cells)[1:-1, 1:-1]


def _dilate_3x3(cells: np.ndarray) -> np.ndarray:
    """Every cell next to (or on) a set one, the eight neighbours included: rows, then columns."""
    across = cells.copy()
    across[:, 1:] |= cells[:, :-1]
    across[:, :-1] |= cells[:, 1:]
    out = across.copy()
    out[1:] |= across[:-1]
    out[:-1] |= across[1:]
    return out


def _dilate_disc(cells: np.ndarray, radius: float) -> np.ndarray:
    """Every cell whose centre is within ``radius`` of a set cell's centre (the offsets that
    ``hypot(dx, dy) <= radius`` admits, as grow_rect tests them): each row of the disc is a run
    of columns, so the set cells are widened one column at a time and the run of each width
    laid over the rows at that height."""
    reach = int(math.floor(radius))
    dy = np.arange(-reach, reach + 1)
    dx = np.arange(reach + 1)
    inside = np.hypot(dy[:, None], dx[None, :]) <= radius
    half = inside.sum(axis=1) - 1  # the run at height dy covers |dx| <= half[dy]
    h = cells.shape[0]
    out = np.zeros_like(cells)
    wide = cells.copy()
    for width in range(reach + 1):
        if width:
            wide[:, width:] |= cells[:, :-width]
            wide[:, :-width] |= cells[:, width:]
        for shift in dy[half == width]:
            if shift >= 0:
                out[shift:] |= wide[: h - shift]
            else:
                out[:shift] |= wide[-shift:]
    return out


def grow_rect(out: np.ndarray, rect: Rect, radius_cells: float) -> None:
    """Block in ``out`` every cell within ``radius_cells`` of ``rect`` (squares), ``rect`` included.
    At radius 0 (a point robot) that is the rect itself, as :func:`inflate` leaves a map as it is."""
    h, w = out.shape
    if radius_cells <= 0:
        clipped = rect.clipped(w, h)
        if not clipped.is_empty():
            out[clipped.slices()] = True
        return
    reach = int(math.floor(radius_cells)) + 1
    x0, x1 = max(0, rect.x1 - reach), min(w, rect.x2 + reach)
    y0, y1 = max(0, rect.y1 - reach), min(h, rect.y2 + reach)
    if x0 >= x1 or y0 >= y1:
        return
    xs = np.arange(x0, x1)
    ys = np.arange(y0, y1)
    # Cell x spans [x, x + 1); the rect spans [x1, x2): the gap between them along x.
    gap_x = np.maximum(0, np.maximum(rect.x1 - (xs + 1), xs - rect.x2 + 0))
    gap_y = np.maximum(0, np.maximum(rect.y1 - (ys + 1), ys - rect.y2 + 0))
    near = np.hypot(gap_y[:, None], gap_x[None, :]) <= radius_cells
    out[y0:y1, x0:x1] |= near


def grow_shape(out: np.ndarray, shape: Shape, radius_cells: float) -> None:
    """Block in ``out`` every cell within ``radius_cells`` of a cell ``shape`` covers (squares)."""
    if isinstance(shape, Rect):
        grow_rect(out, shape, radius_cells)
        return
    h, w = out.shape
    reach = int(math.floor(radius_cells)) + 1 if radius_cells > 0 else 0
    b = shape.bounds
    window = Rect(b.x1 - reach, b.y1 - reach, b.x2 + reach, b.y2 + reach).clipped(w, h)
    if window.is_empty():
        return
    covered = np.zeros((window.height, window.width), bool)
    block, mask = shape.cells(w, h)
    if not block.is_empty():
        covered[block.y1 - window.y1 : block.y2 - window.y1, block.x1 - window.x1 : block.x2 - window.x1] = mask
    out[window.slices()] |= inflate(covered, radius_cells)


def grown_window(
    size: tuple[int, int], shape: Shape, radius_cells: float, *, margin: int = 0
) -> tuple[slice, slice, np.ndarray]:
    """``shape`` grown by ``radius_cells`` (as :func:`grow_shape`) in the box that holds it and
    ``margin`` cells more, clipped to a map of ``size`` (H, W): (rows, columns, mask). A hundred
    closures on a large map cost their own areas, not the map's each."""
    h, w = size
    reach = (int(math.floor(radius_cells)) + 1 if radius_cells > 0 else 0) + margin
    b = shape.bounds
    box = Rect(b.x1 - reach, b.y1 - reach, b.x2 + reach, b.y2 + reach).clipped(w, h)
    if box.is_empty():
        return slice(0, 0), slice(0, 0), np.zeros((0, 0), bool)
    local = np.zeros((box.height, box.width), bool)
    if isinstance(shape, Rect):
        grow_rect(local, shape.translated(-box.x1, -box.y1), radius_cells)  # whole cells: the same cells
    else:  # a polygon's cells come from its own coordinates (no float shifted), then grow here
        block, cells = shape.cells(w, h)
        if not block.is_empty():
            local[block.y1 - box.y1 : block.y2 - box.y1, block.x1 - box.x1 : block.x2 - box.x1] = cells
            if radius_cells > 0:
                local = inflate(local, radius_cells)
    return slice(box.y1, box.y2), slice(box.x1, box.x2), local


def closed_near(
    size: tuple[int, int], shape: Shape, radius_cells: float, already: np.ndarray
) -> tuple[slice, slice, np.ndarray]:
    """The cells ``shape`` (grown) closes beyond ``already`` (blocked) and their eight neighbours:
    a route that passes there is the one a closure may lengthen (it may have squeezed
    diagonally past a corner the closure now forbids). (rows, columns, mask), as grown_window."""
    rows, cols, mask = grown_window(size, shape, radius_cells, margin=1)
    if not mask.size:
        return rows, cols, mask
    return rows, cols, _dilate_3x3(mask & ~already[rows, cols])


def blocks(shape: Shape, cell: tuple[int, int], radius_cells: float) -> bool:
    """Is ``cell`` in ``shape`` grown by ``radius_cells`` (the rule of :func:`grow_shape`, for one cell)?"""
    if radius_cells <= 0:
        return shape.contains(*cell)
    if not isinstance(shape, Rect):
        reach = int(math.floor(radius_cells)) + 1
        x, y = cell
        near = shape.cells(x + reach + 1, y + reach + 1)  # clipped to the cells up to the window's end
        block, mask = near
        if block.is_empty():
            return False
        ys, xs = np.nonzero(mask)
        gap_x = np.maximum(0, np.abs(xs + block.x1 - x) - 1)
        gap_y = np.maximum(0, np.abs(ys + block.y1 - y) - 1)
        return bool((np.hypot(gap_x, gap_y) <= radius_cells).any())
    rect = shape
    x, y = cell
    gap_x = max(0, rect.x1 - (x + 1), x - rect.x2)
    gap_y = max(0, rect.y1 - (y + 1), y - rect.y2)
    return math.hypot(gap_x, gap_y) <= radius_cells


def grown_mask(size: tuple[int, int], shapes: Iterable[Shape], radius_cells: float) -> np.ndarray:
    """The cells the robot may not occupy because of ``shapes`` (closures), grown by its radius."""
    out = np.zeros(size, bool)
    for shape in shapes:
        grow_shape(out, shape, radius_cells)
    return out


def square_distance(cell: tuple[int, int], other: tuple[int, int]) -> float:
    """The distance between two cells' squares, in cells (0 when they touch)."""
    return math.hypot(max(0, abs(cell[0] - other[0]) - 1), max(0, abs(cell[1] - other[1]) - 1))


class BodyGrid:
    """Where a robot of ``radius_m`` may put its centre on ``grid``: the map inflated by the exact
    rule, computed once on first use (from any thread), and the radius in cells for closures."""

    def __init__(self, grid: OccupancyGrid, radius_m: float) -> None:
        self.grid = grid
        self.radius_m = radius_m
        self.radius_cells = radius_m / grid.resolution
        self._base: np.ndarray | None = None
        self._walls: np.ndarray | None = None
        self._lock = threading.Lock()

    @classmethod
    def shared(cls, grid: OccupancyGrid, radius_m: float) -> BodyGrid:
        """The body for ``grid``'s content and ``radius_m``, one per process for as long as it is
        among the last few asked for: what is worked out for a body (its inflated walls, each
        place's field in :meth:`SiteImpact.bare <tvo_core.planning.impact.SiteImpact.bare>`) is
        then worked out once for every console the process opens on the same map, not once per
        console. Keyed by the map's content (:attr:`OccupancyGrid.fingerprint`), so an edited map
        is another body."""
        return _SHARED.get((grid.fingerprint, radius_m), lambda: cls(grid, radius_m))

    def walls(self) -> np.ndarray:
        """The map's own blocked cells (uninflated), computed once."""
        with self._lock:
            if self._walls is None:
                self._walls = self.grid.blocked()
            return self._walls

    def base(self) -> np.ndarray:
        walls = self.walls()
        with self._lock:
            if self._base is None:
                self._base = inflate_walls(walls, self.radius_cells)
            return self._base


#: Bodies :meth:`BodyGrid.shared` keeps: a console's own, and one more (another robot, another map).
_SHARED: Kept[tuple[object, ...], BodyGrid] = Kept(2)

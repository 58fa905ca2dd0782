"""Polygons in map pixels, and the one coverage rule every closure shape follows.

A cell (i, j) is covered when its centre (i + 0.5, j + 0.5) lies inside the shape or on its
boundary. For a :class:`~tvo_core.maps.geometry.Rect` ``[x1, y1, x2, y2)`` that is exactly
columns x1..x2-1 and rows y1..y2-1, so a rect and the polygon of its four corners cover the same
cells. Planning, export, the console's drawing and ``tvo check``'s area all use :func:`Shape.cells`.

Rasterising is a vectorised scanline: each row's centre line crosses the edges that span it
(half-open in y, so a vertex is counted once), crossings pair up left to right, and each pair's
covered cells are found with the exact side-of-edge test, so a centre that lies on an edge is in
whatever the floating-point estimate of the crossing says. Vertices and horizontal edges through
cell centres, which the half-open rule skips, are added after.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .geometry import Rect

Vertex = tuple[float, float]
MAX_VERTICES = 10_000  # a schedule file is hand-written or exported; more is a mistake or an attack
#: The farthest a vertex or point may lie from pixel (0, 0), in pixels: past any map (the largest
#: is 64 M cells), and far inside what float and int64 arithmetic on coordinates can hold.
MAX_COORDINATE = float(2**31)
MAX_SPAN_CELLS = 1 << 26  # 8192 x 8192: no map tvo reads is larger, so no closure need be
CHUNK_CELLS = 1 << 22  # rows are rasterised in blocks of about this many cells, to bound memory


@dataclass(frozen=True)
class Polygon:
    """A simple polygon, its vertices in order (either winding), in map pixels: x right, y down."""

    vertices: tuple[Vertex, ...]

    @property
    def bounds(self) -> Rect:
        """The smallest rect holding every cell whose centre may be covered (may be empty)."""
        xs, ys = self._xy()
        return Rect(
            math.ceil(xs.min() - 0.5),
            math.ceil(ys.min() - 0.5),
            math.floor(xs.max() - 0.5) + 1,
            math.floor(ys.max() - 0.5) + 1,
        )

    def _xy(self) -> tuple[np.ndarray, np.ndarray]:
        v = np.asarray(self.vertices, dtype=np.float64)
        return v[:, 0], v[:, 1]

    def cells(self, width: int, height: int) -> tuple[Rect, np.ndarray]:
        """The covered cells inside a ``width`` x ``height`` map: the block they lie in and its mask."""
        block = self.bounds.clipped(width, height)
        if block.is_empty():
            return block, np.zeros((max(0, block.height), max(0, block.width)), bool)
        return block, _coverage(*self._xy(), block)

    @property
    def area(self) -> int:
        """Covered cells, on an unbounded map (counted a block of rows at a time). Remembered
        for the last few polygons: checking one asks more than once, and closures that share a
        polygon (a YAML alias) ask for the same one."""
        return _area(self)

    def contains(self, x: int, y: int) -> bool:
        """Is cell (x, y) covered?"""
        if not self.bounds.contains(x, y):
            return False
        return bool(_coverage(*self._xy(), Rect(x, y, x + 1, y + 1))[0, 0])

    def translated(self, dx: float, dy: float) -> "Polygon":
        return Polygon(tuple((x + dx, y + dy) for x, y in self.vertices))

    def as_list(self) -> list[list[float | int]]:
        return [[_number(x), _number(y)] for x, y in self.vertices]

    def __str__(self) -> str:
        corners = ", ".join(f"({_number(x)}, {_number(y)})" for x, y in self.vertices[:4])
        more = f", … {len(self.vertices)} vertices" if len(self.vertices) > 4 else ""
        return f"polygon [{corners}{more}]"


Shape = Rect | Polygon  # what a closure covers


@functools.lru_cache(maxsize=64)
def _area(polygon: Polygon) -> int:
    block = polygon.bounds
    if block.is_empty():
        return 0
    rows = max(1, CHUNK_CELLS // block.width)
    xs, ys = polygon._xy()
    return sum(
        int(_coverage_rows(xs, ys, Rect(block.x1, y, block.x2, min(block.y2, y + rows))).sum())
        for y in range(block.y1, block.y2, rows)
    )


def _number(v: float) -> float | int:
    return int(v) if float(v).is_integer() else v


def _side(px: np.ndarray, cy: np.ndarray, ax: np.ndarray, ay: np.ndarray, bx: np.ndarray, by: np.ndarray) -> np.ndarray:
    """> 0 where (px, cy) is right of the edge's crossing of row ``cy``, 0 on it, < 0 left of it.
    Exact for coordinates that are multiples of 1/2^k of moderate size (products, not a division)."""
    return np.asarray(((px - ax) * (by - ay) - (cy - ay) * (bx - ax)) * np.sign(by - ay))


def _coverage(xs: np.ndarray, ys: np.ndarray, block: Rect) -> np.ndarray:
    """Mask over ``block`` of the cells whose centres are inside or on the polygon (xs, ys)."""
    rows = max(1, CHUNK_CELLS // max(1, block.width))
    if block.height <= rows:
        return _coverage_rows(xs, ys, block)
    out = np.zeros((block.height, block.width), bool)
    for y in range(block.y1, block.y2, rows):
        part = Rect(block.x1, y, block.x2, min(block.y2, y + rows))
        out[y - block.y1 : part.y2 - block.y1] = _coverage_rows(xs, ys, part)
    return out


def _coverage_rows(xs: np.ndarray, ys: np.ndarray, block: Rect) -> np.ndarray:
    h, w = block.height, block.width
    ax, ay = xs, ys
    bx, by = np.roll(xs, -1), np.roll(ys, -1)
    out = np.zeros((h, w), bool)

    # Crossings of row centres with the edges that span them, half-open in y.
    slanted = ay != by
    ex0, ey0, ex1, ey1 = ax[slanted], ay[slanted], bx[slanted], by[slanted]
    lo, hi = np.minimum(ey0, ey1), np.maximum(ey0, ey1)
    first = np.maximum(np.ceil(lo - 0.5), block.y1).astype(np.int64)
    last = np.minimum(np.ceil(hi - 0.5) - 1, block.y2 - 1).astype(np.int64)
    counts = np.maximum(0, last - first + 1)
    if counts.sum():
        edge = np.repeat(np.arange(len(counts)), counts)
        offsets = np.cumsum(counts) - counts
        row = first[edge] + (np.arange(edge.size) - offsets[edge])
        cy = row + 0.5
        x0, y0, x1, y1 = ex0[edge], ey0[edge], ex1[edge], ey1[edge]
        cross = x0 + (cy - y0) * (x1 - x0) / (y1 - y0)
        order = np.lexsort((cross, row))
        row, cross, cy = row[order], cross[order], cy[order]
        x0, y0, x1, y1 = x0[order], y0[order], x1[order], y1[order]
        left, right = slice(0, None, 2), slice(1, None, 2)
        # First covered column right of the left crossing, last one left of the right crossing,
        # estimated in floating point and then settled by the exact side test.
        kl = np.ceil(cross[left] - 0.5)
        args_l = (cy[left], x0[left], y0[left], x1[left], y1[left])
        kl = np.where(_side(kl - 0.5, *args_l) >= 0, kl - 1, kl)
        kl = np.where(_side(kl + 0.5, *args_l) < 0, kl + 1, kl)
        kr = np.floor(cross[right] - 0.5)
        args_r = (cy[right], x0[right], y0[right], x1[right], y1[right])
        kr = np.where(_side(kr + 1.5, *args_r) <= 0, kr + 1, kr)
        kr = np.where(_side(kr + 0.5, *args_r) > 0, kr - 1, kr)
        kl = np.maximum(kl, block.x1).astype(np.int64) - block.x1
        kr = np.minimum(kr, block.x2 - 1).astype(np.int64) - block.x1
        rows = row[left] - block.y1
        keep = kl <= kr
        diff = np.zeros((h, w + 1), np.int16)
        np.add.at(diff, (rows[keep], kl[keep]), 1)
        np.add.at(diff, (rows[keep], kr[keep] + 1), -1)
        out |= np.cumsum(diff, axis=1, dtype=np.int16)[:, :w] > 0

    # The boundary the half-open rule skips: horizontal edges on a centre line, and vertices.
    flat = (ay == by) & ((ay - 0.5) % 1 == 0)
    for y, xa, xb in zip(ay[flat], np.minimum(ax, bx)[flat], np.maximum(ax, bx)[flat]):
        r = int(y - 0.5) - block.y1
        c0, c1 = max(math.ceil(xa - 0.5), block.x1) - block.x1, min(math.floor(xb - 0.5), block.x2 - 1) - block.x1
        if 0 <= r < h and c0 <= c1:
            out[r, c0 : c1 + 1] = True
    on_centre = ((xs - 0.5) % 1 == 0) & ((ys - 0.5) % 1 == 0)
    cx, cyv = (xs[on_centre] - 0.5).astype(np.int64) - block.x1, (ys[on_centre] - 0.5).astype(np.int64) - block.y1
    inside = (cx >= 0) & (cx < w) & (cyv >= 0) & (cyv < h)
    out[cyv[inside], cx[inside]] = True
    return out


def shape_mask(shape: Shape, width: int, height: int) -> np.ndarray:
    """The covered cells of any shape as a full (height, width) mask."""
    out = np.zeros((height, width), bool)
    block, mask = shape.cells(width, height)
    if not block.is_empty():
        out[block.slices()] |= mask
    return out


def problem(polygon: Polygon) -> str | None:
    """Why ``polygon`` is not a usable closure shape, or None: too few vertices, a repeated
    vertex, all on one line, crossing or touching itself, or covering no cell."""
    v = polygon.vertices
    if len(v) < 3:
        return f"a polygon needs at least three vertices, got {len(v)}"
    if len(v) > MAX_VERTICES:
        return f"a polygon may have at most {MAX_VERTICES:,} vertices, got {len(v):,}"
    far = next((i for i, (x, y) in enumerate(v) if not (abs(x) <= MAX_COORDINATE and abs(y) <= MAX_COORDINATE)), None)
    if far is not None:
        return f"vertex {far + 1} {_point(v[far])} lies beyond any map (more than {MAX_COORDINATE:,.0f} pixels out)"
    seen: dict[Vertex, int] = {}
    for index, vertex in enumerate(v):
        if vertex in seen:
            closing = " (a polygon closes by itself: do not repeat the first vertex)" if seen[vertex] == 0 else ""
            return f"vertex {index + 1} repeats vertex {seen[vertex] + 1} {_point(vertex)}{closing}"
        seen[vertex] = index
    b = polygon.bounds
    if b.area > MAX_SPAN_CELLS:
        size = f"{b.width:,} x {b.height:,}" if max(b.width, b.height) < 10**9 else "over a billion"
        return f"it spans {size} pixels, more than any map tvo reads"
    xs, ys = polygon._xy()
    if not np.any((xs[1] - xs[0]) * (ys - ys[0]) - (ys[1] - ys[0]) * (xs - xs[0])):  # vertices distinct here
        return "all its vertices lie on one line: it encloses nothing"
    crossing = _self_crossing(xs, ys)
    if crossing is not None:
        i, j = crossing
        return f"it crosses itself: edge {i + 1} (from vertex {i + 1}) meets edge {j + 1} (from vertex {j + 1})"
    if polygon.area == 0:
        return "it covers no cell (a cell is covered when its centre lies inside)"
    return None


def _point(vertex: Vertex) -> str:
    return f"({_number(vertex[0])}, {_number(vertex[1])})"


def _orient(
    ax: np.ndarray, ay: np.ndarray, bx: np.ndarray, by: np.ndarray, cx: np.ndarray, cy: np.ndarray
) -> np.ndarray:
    return np.asarray(np.sign((bx - ax) * (cy - ay) - (by - ay) * (cx - ax)))


def _self_crossing(xs: np.ndarray, ys: np.ndarray) -> tuple[int, int] | None:
    """The first pair of edges that meet other than at their shared vertex, or None. Edges are
    swept by their left end, so each edge is tested only against those whose x ranges overlap."""
    n = len(xs)
    ax, ay, bx, by = xs, ys, np.roll(xs, -1), np.roll(ys, -1)
    # Neighbours share a vertex; they are wrong only when they fold back along one line.
    nx, ny = np.roll(bx, -1), np.roll(by, -1)
    folds = (_orient(ax, ay, bx, by, nx, ny) == 0) & ((ax - bx) * (nx - bx) + (ay - by) * (ny - by) > 0)
    if folds.any():
        i = int(np.argmax(folds))
        return i, (i + 1) % n
    x_lo, x_hi = np.minimum(ax, bx), np.maximum(ax, bx)
    y_lo, y_hi = np.minimum(ay, by), np.maximum(ay, by)
    order = np.argsort(x_lo, kind="stable")
    sorted_lo = x_lo[order]
    for p, i in enumerate(order):
        q = int(np.searchsorted(sorted_lo, x_hi[i], side="right"))
        js = order[p + 1 : q]
        js = js[(np.abs(js - i) != 1) & (np.abs(js - i) != n - 1)]  # not its neighbours
        js = js[(y_lo[js] <= y_hi[i]) & (y_hi[js] >= y_lo[i])]
        if not js.size:
            continue
        d1 = _orient(ax[i], ay[i], bx[i], by[i], ax[js], ay[js])
        d2 = _orient(ax[i], ay[i], bx[i], by[i], bx[js], by[js])
        d3 = _orient(ax[js], ay[js], bx[js], by[js], ax[i], ay[i])
        d4 = _orient(ax[js], ay[js], bx[js], by[js], bx[i], by[i])
        proper = (d1 * d2 <= 0) & (d3 * d4 <= 0)
        collinear = (d1 == 0) & (d2 == 0)  # on one line: they meet only if their spans overlap
        overlap = (np.maximum(x_lo[js], x_lo[i]) <= np.minimum(x_hi[js], x_hi[i])) & (
            np.maximum(y_lo[js], y_lo[i]) <= np.minimum(y_hi[js], y_hi[i])
        )
        hit = np.where(collinear, overlap, proper)
        if hit.any():
            j = int(js[np.argmax(hit)])
            return (min(i, j), max(i, j))
    return None

"""The map as the console draws it, without Textual: the occupancy grid downsampled to squares
of colour codes (:mod:`.palette`), the closures, the route, the robot and what is being drawn
composited over it. :class:`~tvo_tui.widgets.map_view.MapView` turns the codes into half-block
characters, two squares a terminal cell; tests compare the codes with the map directly.

At scale ``s`` a square covers s x s pixels and is drawn as a wall when it holds at least ``s``
occupied pixels, one pixel-line's worth: a one-pixel wall crossing the square always shows,
while a door with wall on either side leaves fewer than ``s`` and stays open, at every zoom;
lone speckles do not darken whole squares.
"""

from __future__ import annotations

import math

import numpy as np
from rich.style import Style

from tvo_core.maps.geometry import Rect
from tvo_core.maps.grid import OccupancyGrid
from tvo_core.maps.polygon import Polygon, Shape

from . import palette as P
from .views import Overlay

ARROWS = "→↗↑↖←↙↓↘"
#: Characters drawn over the squares: (column, terminal row) -> (text, style).
Glyphs = dict[tuple[int, int], tuple[str, Style]]


def downsample(grid: OccupancyGrid, scale: int) -> np.ndarray:
    """Base codes at ``scale`` pixels per square: FREE, WALL or UNKNOWN where a square holds one
    class, else the mix of them in eighths (:data:`palette.MIXED`): unknown by its share of the
    square, wall by the square root of its share (the map's image shrunk by averaging, with its
    thin walls brought up to be seen)."""
    h, w = grid.shape
    hh, ww = math.ceil(h / scale), math.ceil(w / scale)
    data = grid.data
    if scale == 1:
        out = np.full((h, w), P.FREE, np.uint8)
        out[data < 0] = P.UNKNOWN
        out[data >= 100] = P.WALL
        return out
    padded = np.full((hh * scale, ww * scale), -1, np.int8)  # past the map's edge: unknown
    padded[:h, :w] = data
    blocks = padded.reshape(hh, scale, ww, scale)
    cells = scale * scale
    wall = np.rint(np.sqrt((blocks >= 100).sum(axis=(1, 3)) / cells) * P.LEVELS).astype(np.intp)
    unknown = np.rint((blocks < 0).sum(axis=(1, 3)) * (P.LEVELS / cells)).astype(np.intp)
    return P.MIXED[wall, np.minimum(unknown, P.LEVELS - wall)]


def fit_scale(grid: OccupancyGrid, width: int, height: int, area: Rect | None = None) -> int:
    """The smallest scale at which ``area`` (default: the whole map) fits ``width`` x ``height``
    terminal cells."""
    if width <= 0 or height <= 0:
        return 1
    w, h = (area.width, area.height) if area is not None else (grid.width, grid.height)
    return max(1, math.ceil(w / width), math.ceil(h / (2 * height)))


def mapped_area(grid: OccupancyGrid, margin: int = 4) -> Rect:
    """The box round every known cell (free or occupied), with a small margin: on a map that is
    mostly unknown canvas, this is what an operator wants to see."""
    known = grid.data >= 0
    rows, cols = np.flatnonzero(known.any(axis=1)), np.flatnonzero(known.any(axis=0))
    if not rows.size:
        return Rect(0, 0, grid.width, grid.height)
    return Rect(
        max(0, int(cols[0]) - margin),
        max(0, int(rows[0]) - margin),
        min(grid.width, int(cols[-1]) + 1 + margin),
        min(grid.height, int(rows[-1]) + 1 + margin),
    )


class Raster:
    """One map's squares at every scale asked for, and the overlay composited on them; keeps
    what stays between frames (the downsampled map per scale, the closures' layer, shapes'
    squares), since the robot moves twenty times a second and the closures rarely."""

    def __init__(self, grid: OccupancyGrid) -> None:
        self.grid = grid
        self.scale = 1
        self.overlay = Overlay()
        self._base_cache: dict[int, np.ndarray] = {}
        self._square_cache: dict[tuple[Shape, int], tuple[int, int, np.ndarray]] = {}
        self._closed_for: tuple[tuple[int, object], np.ndarray] | None = None

    def base(self, scale: int) -> np.ndarray:
        """The map alone at ``scale``."""
        if scale not in self._base_cache:
            self._base_cache[scale] = downsample(self.grid, scale)
        return self._base_cache[scale]

    def square_of(self, x: float, y: float) -> tuple[int, int]:
        return int(x) // self.scale, int(y) // self.scale

    def _squares(self, shape: Shape) -> tuple[int, int, np.ndarray]:
        """The squares (at this scale) holding a covered cell: (x0, y0, mask), cached per shape."""
        key = (shape, self.scale)
        if key in self._square_cache:
            return self._square_cache[key]
        s = self.scale
        block, mask = shape.cells(self.grid.width, self.grid.height)
        found: tuple[int, int, np.ndarray] = (0, 0, np.zeros((0, 0), bool))
        if not block.is_empty() and mask.any():
            x0, y0 = block.x1 // s, block.y1 // s
            pad = np.zeros((((block.y2 - 1) // s + 1 - y0) * s, ((block.x2 - 1) // s + 1 - x0) * s), bool)
            pad[block.y1 - y0 * s : block.y2 - y0 * s, block.x1 - x0 * s : block.x2 - x0 * s] = mask
            hh, ww = pad.shape[0] // s, pad.shape[1] // s
            found = (x0, y0, np.asarray(pad.reshape(hh, s, ww, s).any(axis=(1, 3))))
        if len(self._square_cache) > 256:
            self._square_cache.clear()
        self._square_cache[key] = found
        return found

    def _paint(self, codes: np.ndarray, base: np.ndarray, shape: Shape, fill: int, wall: int) -> None:
        if isinstance(shape, Rect):
            s = self.scale
            rect = shape.clipped(self.grid.width, self.grid.height)
            if rect.is_empty():
                return
            x1, y1 = rect.x1 // s, rect.y1 // s
            x2, y2 = (rect.x2 - 1) // s + 1, (rect.y2 - 1) // s + 1
            block = codes[y1:y2, x1:x2]
            under = base[y1:y2, x1:x2]
            block[:] = fill
            block[P.WALLISH[under]] = wall
            return
        x0, y0, mask = self._squares(shape)
        h, w = mask.shape
        block, under = codes[y0 : y0 + h, x0 : x0 + w], base[y0 : y0 + h, x0 : x0 + w]
        block[mask] = fill
        block[mask & P.WALLISH[under]] = wall

    def _edges(self, codes: np.ndarray, points: list[tuple[float, float]], code: int, *, closed: bool) -> None:
        """Straight lines between ``points`` (pixels), in squares."""
        s, (h, w) = self.scale, codes.shape
        pairs = list(zip(points, points[1:] + points[:1] if closed else points[1:]))
        for (ax, ay), (bx, by) in pairs or [(points[0], points[0])]:
            qa, qb = (int(ax) // s, int(ay) // s), (int(bx) // s, int(by) // s)
            n = max(abs(qb[0] - qa[0]), abs(qb[1] - qa[1]), 1)
            t = np.linspace(0, 1, n + 1)
            xs = np.clip(np.rint(qa[0] + t * (qb[0] - qa[0])).astype(int), 0, w - 1)
            ys = np.clip(np.rint(qa[1] + t * (qb[1] - qa[1])).astype(int), 0, h - 1)
            codes[ys, xs] = code

    def _outline(self, codes: np.ndarray, shape: Shape, code: int) -> None:
        if isinstance(shape, Polygon):
            self._edges(codes, list(shape.vertices), code, closed=True)
            return
        rect = shape.clipped(self.grid.width, self.grid.height)
        if rect.is_empty():
            return
        s = self.scale
        x1, y1 = rect.x1 // s, rect.y1 // s
        x2, y2 = (rect.x2 - 1) // s, (rect.y2 - 1) // s
        codes[y1 : y2 + 1, x1] = code
        codes[y1 : y2 + 1, x2] = code
        codes[y1, x1 : x2 + 1] = code
        codes[y2, x1 : x2 + 1] = code

    def _sweep(self, codes: np.ndarray, base: np.ndarray, squares: np.ndarray, radius: float) -> None:
        """Tint the free squares within ``radius`` squares of the path: the robot's body goes there."""
        from scipy.ndimage import distance_transform_edt

        h, w = codes.shape
        reach = int(np.ceil(radius)) + 1
        x0, y0 = max(0, int(squares[:, 0].min()) - reach), max(0, int(squares[:, 1].min()) - reach)
        x1, y1 = min(w, int(squares[:, 0].max()) + reach + 1), min(h, int(squares[:, 1].max()) + reach + 1)
        on = np.ones((y1 - y0, x1 - x0), bool)
        on[squares[:, 1] - y0, squares[:, 0] - x0] = False
        near = distance_transform_edt(on) <= radius
        window = codes[y0:y1, x0:x1]
        window[near & (base[y0:y1, x0:x1] == P.FREE) & (window == P.FREE)] = P.SWEPT

    def _closed_layer(self, base: np.ndarray) -> np.ndarray:
        """The map at this scale with the closures painted, kept while they and the scale stay:
        the robot moves twenty times a second, the closures only at an edit or a boundary."""
        key = (self.scale, self.overlay.closures)
        if self._closed_for is None or self._closed_for[0] != key:
            codes = base.copy()
            for shape, state in self.overlay.closures:
                fill, wall = P.STATE_CODES[state]
                self._paint(codes, base, shape, fill, wall)
            self._closed_for = (key, codes)
        return self._closed_for[1]

    def compose(
        self,
        scale: int,
        overlay: Overlay,
        cursor: tuple[int, int],
        drawn: tuple[Rect | None, Polygon | None, Shape | None] = (None, None, None),
    ) -> tuple[np.ndarray, Glyphs]:
        """The map at ``scale`` (a code a square, an even number of rows) with ``overlay``, what
        is being drawn (a box, a polygon's sketch, a shape moved) and the cursor over it, and
        the characters drawn on top (the robot's heading, the places' names)."""
        self.scale, self.overlay = scale, overlay
        base = self.base(scale)
        codes = self._closed_layer(base).copy()
        if overlay.selected is not None:
            self._outline(codes, overlay.selected, P.SELECTED)
        if overlay.path is not None and len(overlay.path):
            squares = np.unique(overlay.path // self.scale, axis=0)
            if overlay.body_radius >= self.scale:  # zoomed in far enough for the body to show
                self._sweep(codes, base, squares, overlay.body_radius / self.scale)
            codes[squares[:, 1], squares[:, 0]] = P.PATH
        if overlay.scan is not None and len(overlay.scan):
            squares = (overlay.scan // self.scale).astype(np.int64)
            keep = (
                (squares[:, 0] >= 0)
                & (squares[:, 1] >= 0)
                & (squares[:, 0] < codes.shape[1])
                & (squares[:, 1] < codes.shape[0])
            )
            squares = squares[keep]
            codes[squares[:, 1], squares[:, 0]] = P.SCAN
        if overlay.people is not None and len(overlay.people):
            squares = (overlay.people // self.scale).astype(np.int64)
            inside = (squares[:, 0] >= 0) & (squares[:, 1] >= 0)
            inside &= (squares[:, 0] < codes.shape[1]) & (squares[:, 1] < codes.shape[0])
            squares = squares[inside]
            codes[squares[:, 1], squares[:, 0]] = P.PERSON
        box, sketch, moved = drawn
        if box is not None:
            self._outline(codes, box, P.BOX)
        if sketch is not None:
            self._edges(codes, list(sketch.vertices), P.BOX, closed=False)
        if moved is not None:
            self._outline(codes, moved, P.BOX)
        for point, code in ((overlay.start, P.START), (overlay.goal, P.GOAL)):
            if point is not None:
                qx, qy = self.square_of(*point)
                codes[qy, qx] = code
        glyphs: Glyphs = {}
        if overlay.robot is not None:
            rx, ry, heading = overlay.robot
            qx, qy = self.square_of(rx, ry)
            codes[qy, qx] = P.ROBOT
            arrow = ARROWS[int(round((heading % (2 * math.pi)) / (math.pi / 4))) % 8]
            glyphs[(qx, qy // 2)] = (arrow, Style(color=P.COLORS[P.WALL], bgcolor=P.COLORS[P.ROBOT], bold=True))
        self._label_places(codes, glyphs)
        cx, cy = self.square_of(*cursor)
        if 0 <= cy < codes.shape[0] and 0 <= cx < codes.shape[1]:
            codes[cy, cx] = P.CURSOR
        if codes.shape[0] % 2:
            codes = np.vstack([codes, np.full((1, codes.shape[1]), P.UNKNOWN, np.uint8)])
        return codes, glyphs

    def _label_places(self, codes: np.ndarray, glyphs: Glyphs) -> None:
        """Each named place's name, just right of it, at every zoom; never over the route,
        the robot or the ends (those cells keep their colours)."""
        h, w = codes.shape
        keep = (P.PATH, P.ROBOT, P.START, P.GOAL)
        for name, x, y in self.overlay.places:
            qx, qy = self.square_of(x, y)
            row = qy // 2
            for i, ch in enumerate(name[:12]):
                col = qx + 1 + i
                if col >= w or (col, row) in glyphs:
                    break
                top, bottom = codes[2 * row, col], codes[min(2 * row + 1, h - 1), col]
                if top in keep or bottom in keep:
                    break
                glyphs[(col, row)] = (ch, P.LABEL_STYLE)

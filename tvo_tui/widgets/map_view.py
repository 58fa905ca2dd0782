"""The map: the whole occupancy grid downsampled to fit, two map rows per terminal row.

A ``ScrollView`` that renders lines (as Textual's checkerboard example does): each terminal cell
is an upper half block whose foreground is one square of map and background the square below.
At scale ``s`` a square covers s x s pixels and is drawn as a wall when it holds at least ``s``
occupied pixels, one pixel-line's worth: a one-pixel wall crossing the square always shows,
while a door with wall on either side leaves fewer than ``s`` and stays open, at every zoom;
lone speckles do not darken whole squares.

The view owns what is about looking and pointing: the cursor, the zoom, and what is being drawn:
a box, a polygon (its vertices at cell centres), or a closure's shape being moved. It reports
with messages (``CursorMoved``, ``BoxDrawn``, ``PolygonDrawn``, ``ShapeMoved``, ``BoxCancelled``);
what to draw over the map (closures, the path, start, goal, the robot) comes down as ``overlay``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from rich.segment import Segment
from rich.style import Style
from textual import events
from textual.binding import BindingType
from textual.geometry import Size
from textual.message import Message
from textual.reactive import reactive
from textual.scroll_view import ScrollView
from textual.strip import Strip

from tvo_core.maps.geometry import Rect
from tvo_core.maps.grid import OccupancyGrid
from tvo_core.maps.polygon import Polygon, Shape

from .. import keys
from .. import palette as P
from ..views import Overlay

ARROWS = "→↗↑↖←↙↓↘"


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


class MapView(ScrollView, can_focus=True):
    """The map widget: set ``overlay``; it owns ``cursor``, ``scale`` and the box being drawn."""

    DEFAULT_CSS = """
    MapView { scrollbar-size: 1 1; }
    """

    BINDINGS: ClassVar[list[BindingType]] = [*keys.MAP]

    scale: reactive[int] = reactive(4)
    cursor: reactive[tuple[int, int]] = reactive((0, 0))
    overlay: reactive[Overlay] = reactive(Overlay, always_update=True)
    box_anchor: reactive[tuple[int, int] | None] = reactive(None)
    vertices: reactive[tuple[tuple[int, int], ...] | None] = reactive(None)  # the polygon being drawn
    moving: reactive[tuple[Shape, tuple[int, int]] | None] = reactive(None)  # a shape, where it was picked up

    @dataclass
    class CursorMoved(Message):
        """The cursor is on pixel (x, y); ``box`` is the box being drawn, if any."""

        x: int
        y: int
        box: Rect | None
        drawing: bool = False  # a polygon or a move is under way

    @dataclass
    class BoxDrawn(Message):
        """The operator confirmed a box (clipped to the map)."""

        rect: Rect

    @dataclass
    class PolygonDrawn(Message):
        """The operator closed a polygon (vertices at the centres of the cells picked)."""

        polygon: Polygon

    @dataclass
    class ShapeMoved(Message):
        """The operator dropped a closure's shape somewhere else."""

        shape: Shape

    @dataclass
    class BoxCancelled(Message):
        """The operator dropped what was being drawn or moved."""

    def __init__(self, grid: OccupancyGrid, **kwargs) -> None:
        super().__init__(**kwargs)
        self.grid = grid
        self.mapped = mapped_area(grid)
        self.fitted_scale = 1
        self._zoomed = False  # until the operator zooms, the map keeps fitting the widget
        self._base_cache: dict[int, np.ndarray] = {}
        self._square_cache: dict[tuple[Shape, int], tuple[int, int, np.ndarray]] = {}
        self._codes: np.ndarray = np.zeros((1, 1), np.uint8)
        self._glyphs: dict[tuple[int, int], tuple[str, Style]] = {}
        self._closed_for: tuple[tuple[int, object], np.ndarray] | None = None

    @property
    def box(self) -> Rect | None:
        return Rect.from_corners(*self.box_anchor, *self.cursor) if self.box_anchor is not None else None

    @property
    def drawing(self) -> bool:
        """Anything under way: a box, a polygon, a move."""
        return self.box_anchor is not None or self.vertices is not None or self.moving is not None

    @property
    def moved(self) -> Shape | None:
        """Where the shape being moved would land."""
        if self.moving is None:
            return None
        shape, (ax, ay) = self.moving
        return shape.translated(self.cursor[0] - ax, self.cursor[1] - ay)

    @property
    def sketch(self) -> Polygon | None:
        """The polygon being drawn, with the cursor as its next vertex (for drawing and sizes)."""
        if self.vertices is None:
            return None
        cells = [*self.vertices, self.cursor] if self.vertices[-1] != self.cursor else list(self.vertices)
        return Polygon(tuple((x + 0.5, y + 0.5) for x, y in cells))

    # -- pointing -------------------------------------------------------------------------------

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action in ("confirm_box", "cancel_box"):  # shown in the footer only while drawing
            return self.drawing
        if action == "drop_vertex":
            return self.vertices is not None
        if action == "new_box":
            return not self.drawing
        return True

    def move_to(self, cell: tuple[int, int]) -> None:
        """Put the cursor on ``cell`` (clamped to the map) and say so."""
        x = min(max(0, int(cell[0])), self.grid.width - 1)
        y = min(max(0, int(cell[1])), self.grid.height - 1)
        self.cursor = (x, y)
        self.post_message(self.CursorMoved(x, y, self.box, self.vertices is not None or self.moving is not None))

    def action_move_cursor(self, dx: int, dy: int) -> None:
        self.move_to((self.cursor[0] + dx * self.scale, self.cursor[1] + dy * self.scale))

    def action_new_box(self) -> None:
        self.begin_box(self.cursor)

    def begin_box(self, anchor: tuple[int, int], cursor: tuple[int, int] | None = None) -> None:
        """Start a box at ``anchor``; ``cursor`` (the opposite corner) defaults to where it is."""
        self.box_anchor = anchor
        self.refresh_bindings()
        self.move_to(cursor or self.cursor)

    def action_polygon(self) -> None:
        """``o`` starts a polygon at the cursor; pressed again, closes it as drawn: the cursor is
        its last vertex, as the outline and the status show (three vertices or more)."""
        if self.vertices is None:
            if not self.drawing:
                self.vertices = (self.cursor,)
                self.refresh_bindings()
                self.move_to(self.cursor)
            return
        polygon = self.sketch
        if polygon is None or len(polygon.vertices) < 3:
            self.notify("A polygon needs three vertices: press enter at each corner", markup=False)
            return
        self.vertices = None
        self.refresh_bindings()
        self.post_message(self.PolygonDrawn(polygon))

    def action_drop_vertex(self) -> None:
        if self.vertices is not None:
            self.vertices = self.vertices[:-1] or None
            self.refresh_bindings()
            self.move_to(self.cursor)

    def begin_move(self, shape: Shape) -> None:
        """Pick up ``shape`` at the cursor: the cursor keys carry it, ``enter`` drops it."""
        self.moving = (shape, self.cursor)
        self.refresh_bindings()
        self.move_to(self.cursor)

    def action_confirm_box(self) -> None:
        if self.vertices is not None:
            if self.cursor != self.vertices[-1]:
                self.vertices = (*self.vertices, self.cursor)
            return
        moved = self.moved
        if moved is not None:
            self.moving = None
            self.refresh_bindings()
            self.post_message(self.ShapeMoved(moved))
            return
        box = self.box
        if box is None:
            return
        self.box_anchor = None
        self.refresh_bindings()
        self.post_message(self.BoxDrawn(box.clipped(self.grid.width, self.grid.height)))

    def action_cancel_box(self) -> None:
        if not self.drawing:
            return
        self.box_anchor = self.vertices = self.moving = None
        self.refresh_bindings()
        self.post_message(self.BoxCancelled())
        self.post_message(self.CursorMoved(*self.cursor, None))

    # -- zoom -----------------------------------------------------------------------------------

    def zoom_levels(self) -> list[int]:
        """Scales from 1:1 up to the whole map: powers of two and the fitting scale."""
        fit = self.fitted_scale
        return sorted({1, fit} | {2**k for k in range(1, 16) if 2**k < fit})

    def action_zoom(self, direction: int) -> None:
        self._zoomed = True
        levels = self.zoom_levels()
        if direction > 0:
            smaller = [s for s in levels if s < self.scale]
            self.scale = smaller[-1] if smaller else levels[0]
        else:
            larger = [s for s in levels if s > self.scale]
            self.scale = larger[0] if larger else levels[-1]
        self.move_to(self.cursor)

    def action_fit(self) -> None:
        """Fit the mapped area (known cells) to the widget, and show it."""
        # The whole widget, not the part beside the scrollbars: fitted, the map needs none.
        self.fitted_scale = fit_scale(self.grid, *self.size, self.mapped)
        self.scale = self.fitted_scale
        self.call_after_refresh(self._show_mapped)

    def _show_mapped(self) -> None:
        if self.scale != self.fitted_scale:
            return
        m, s = self.mapped, self.scale
        self.scroll_to(m.x1 // s, m.y1 // s // 2, animate=False)

    def follow(self, x: float, y: float) -> None:
        """Keep the point (the robot) in view when zoomed in: scroll only when it nears an edge."""
        qx, qy = self.square_of(x, y)
        row = qy // 2
        w, h = self.scrollable_content_region.size
        sx, sy = self.scroll_offset
        if w <= 0 or h <= 0:
            return
        margin_x, margin_y = max(1, w // 6), max(1, h // 6)
        if not (sx + margin_x <= qx < sx + w - margin_x and sy + margin_y <= row < sy + h - margin_y):
            self.scroll_to(max(0, qx - w // 2), max(0, row - h // 2), animate=False)

    def on_resize(self) -> None:
        if self.scale == self.fitted_scale or not self._zoomed:
            self.action_fit()

    # -- attributes down ------------------------------------------------------------------------

    def watch_scale(self, old: int, new: int) -> None:
        self.virtual_size = Size(math.ceil(self.grid.width / new), math.ceil(math.ceil(self.grid.height / new) / 2))
        self._rebuild()
        self.scroll_to_cursor(animate=False, center=True)

    def watch_cursor(self) -> None:
        self._rebuild()
        self.scroll_to_cursor(animate=False)

    def watch_overlay(self) -> None:
        self._rebuild()
        robot = self.overlay.robot
        if robot is not None and self.scale < self.fitted_scale:  # zoomed in: follow the robot
            self.follow(robot[0], robot[1])

    def watch_box_anchor(self) -> None:
        self._rebuild()

    def watch_vertices(self) -> None:
        self._rebuild()

    def watch_moving(self) -> None:
        self._rebuild()

    def on_mount(self) -> None:
        self.virtual_size = Size(
            math.ceil(self.grid.width / self.scale), math.ceil(math.ceil(self.grid.height / self.scale) / 2)
        )
        self._rebuild()
        self.call_after_refresh(self.action_fit)

    def base(self, scale: int) -> np.ndarray:
        if scale not in self._base_cache:
            self._base_cache[scale] = downsample(self.grid, scale)
        return self._base_cache[scale]

    def square_of(self, x: float, y: float) -> tuple[int, int]:
        return int(x) // self.scale, int(y) // self.scale

    def scroll_to_cursor(self, *, animate: bool = False, center: bool = False) -> None:
        qx, qy = self.square_of(*self.cursor)
        row = qy // 2
        w, h = self.scrollable_content_region.size
        if w <= 0 or h <= 0:
            return
        sx, sy = self.scroll_offset
        if center:
            self.scroll_to(max(0, qx - w // 2), max(0, row - h // 2), animate=False)
            return
        nx = sx if sx <= qx < sx + w else max(0, qx - w // 2)
        ny = sy if sy <= row < sy + h else max(0, row - h // 2)
        if (nx, ny) != (sx, sy):
            self.scroll_to(nx, ny, animate=animate)

    # -- drawing --------------------------------------------------------------------------------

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

    def _rebuild(self) -> None:
        base = self.base(self.scale)
        codes = self._closed_layer(base).copy()
        overlay = self.overlay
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
        box, sketch, moved = self.box, self.sketch, self.moved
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
        glyphs: dict[tuple[int, int], tuple[str, Style]] = {}
        if overlay.robot is not None:
            rx, ry, heading = overlay.robot
            qx, qy = self.square_of(rx, ry)
            codes[qy, qx] = P.ROBOT
            arrow = ARROWS[int(round((heading % (2 * math.pi)) / (math.pi / 4))) % 8]
            glyphs[(qx, qy // 2)] = (arrow, Style(color=P.COLORS[P.WALL], bgcolor=P.COLORS[P.ROBOT], bold=True))
        self._label_places(codes, glyphs)
        cx, cy = self.square_of(*self.cursor)
        if 0 <= cy < codes.shape[0] and 0 <= cx < codes.shape[1]:
            codes[cy, cx] = P.CURSOR
        if codes.shape[0] % 2:
            codes = np.vstack([codes, np.full((1, codes.shape[1]), P.UNKNOWN, np.uint8)])
        self._codes = codes
        self._glyphs = glyphs
        self.refresh()

    def _label_places(self, codes: np.ndarray, glyphs: dict[tuple[int, int], tuple[str, Style]]) -> None:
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

    def render_line(self, y: int) -> Strip:
        sx, sy = self.scroll_offset
        row = sy + y
        width = self.scrollable_content_region.width
        if row * 2 + 1 >= self._codes.shape[0] + 1 or row < 0:
            return Strip.blank(width)
        top = self._codes[2 * row, sx : sx + width]
        bottom = self._codes[2 * row + 1, sx : sx + width]
        segments: list[Segment] = []
        run_start = 0
        n = len(top)
        glyph_cols = {x - sx: g for (x, r), g in self._glyphs.items() if r == row and sx <= x < sx + width}
        col = 0
        while col < n:
            if col in glyph_cols:
                text, style = glyph_cols[col]
                segments.append(Segment(text, style))
                col += 1
                continue
            t, b = int(top[col]), int(bottom[col])
            run_start = col
            col += 1
            while col < n and col not in glyph_cols and top[col] == t and bottom[col] == b:
                col += 1
            segments.append(Segment("▀" * (col - run_start), P.half_block(t, b)))
        strip = Strip(segments, n)
        return strip.extend_cell_length(width)

    # -- mouse ----------------------------------------------------------------------------------

    def on_click(self, event: events.Click) -> None:
        offset = event.get_content_offset(self)
        if offset is None:
            return
        sx, sy = self.scroll_offset
        qx = sx + offset.x
        qy = (sy + offset.y) * 2
        self.move_to((qx * self.scale + self.scale // 2, qy * self.scale + self.scale // 2))

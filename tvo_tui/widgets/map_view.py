"""The map: the whole occupancy grid downsampled to fit, two map rows per terminal row.

A ``ScrollView`` that renders lines (as Textual's checkerboard example does): each terminal cell
is an upper half block whose foreground is one square of map and background the square below.
What a square shows is :mod:`tvo_tui.raster`'s (no Textual there); the view turns its codes
into characters.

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
from ..raster import Glyphs, Raster, fit_scale, mapped_area
from ..views import Overlay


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
        self.raster = Raster(grid)
        self._codes: np.ndarray = np.zeros((1, 1), np.uint8)
        self._glyphs: Glyphs = {}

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
        # Again once laid out: the scrollbars a zoom brings (or takes away) change the region to
        # centre in, and keys pressed quickly zoom again before the next layout.
        self.call_after_refresh(self._centre_at, new)

    def _centre_at(self, scale: int) -> None:
        if self.scale == scale:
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

    def _rebuild(self) -> None:
        self._codes, self._glyphs = self.raster.compose(
            self.scale, self.overlay, self.cursor, (self.box, self.sketch, self.moved)
        )
        self.refresh()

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

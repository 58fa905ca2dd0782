"""The console's closure keys, and the map's drawing messages that end in a closure.

Select, draw, edit, redraw, seal, enable, delete and undo: each turns into a call on the
:class:`~tvo_tui.editing.EditSession` and a redraw (:class:`.console_view.ConsoleView`'s
``update_*``, which push the session down to the widgets).
"""

from __future__ import annotations

from datetime import datetime, timedelta

from textual.timer import Timer

from tvo_core.maps.geometry import Rect
from tvo_core.maps.polygon import Shape, problem
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.windows import AlwaysWindow

from ..formatting import windows_text
from ..views import Site
from ..widgets.closure_list import ClosureList
from ..widgets.impact_panel import ImpactPanel
from ..widgets.map_view import MapView
from .closure_dialog import ClosureDialog, DialogResult
from .console_view import ConsoleView

IMPACT_DELAY_S = 0.3  # the cursor rests this long before the site's impact is worked out


class ClosureKeys(ConsoleView):
    """The closure half of the console's routing (named handlers, so Textual finds them here)."""

    _impact_timer: Timer | None = None

    def on_map_view_cursor_moved(self, message: MapView.CursorMoved) -> None:
        s = self.session
        if message.box is not None or message.drawing:
            if s.reshaping is None and s.selected is not None and self.map_view.moving is None:
                s.select(None)
                self._selection_changed()
        elif s.select_under((message.x, message.y)):
            self._selection_changed()
        self.update_status()
        self._impact_soon()

    # -- what the shape being drawn would do (a moment after the cursor stops) -----------------

    def _impact_soon(self) -> None:
        if self._impact_timer is not None:
            self._impact_timer.stop()
        self._impact_timer = self.set_timer(IMPACT_DELAY_S, self._drawing_impact)

    def site(self, start: datetime, end: datetime) -> Site:
        s = self.session
        return Site(self.body, s.places, s.closures, s.tz, start, end)

    def _drawing_impact(self) -> None:
        view, s = self.map_view, self.session
        shape: Shape | None = view.box or view.moved
        sketch = view.sketch
        if sketch is not None and len(sketch.vertices) >= 3 and problem(sketch) is None:
            shape = sketch
        panel = self.query_one("#drawing-impact", ImpactPanel)
        if shape is None:
            panel.request(None, None, None)
            return
        ident = s.reshaping or (s.selected if view.moving is not None else None) or "(drawing)"
        now = self.clock.now
        candidate = Closure(ident, shape, windows=(AlwaysWindow(),))
        key = (shape, ident, s.generation, now.replace(second=0, microsecond=0))
        panel.request(key, self.site(now, now + timedelta(minutes=1)), candidate)

    def on_map_view_box_drawn(self, message: MapView.BoxDrawn) -> None:
        self._drawn(message.rect)

    def on_map_view_polygon_drawn(self, message: MapView.PolygonDrawn) -> None:
        self._drawn(message.polygon)

    def _drawn(self, shape: Shape) -> None:
        """A shape is drawn: the redrawn closure's new shape, or a new closure (the dialog asks)."""
        s = self.session
        self.update_status()
        self._impact_soon()
        if s.reshaping is not None:
            cid, s.reshaping = s.reshaping, None
            s.reshape(cid, shape)
            self._edited()
            self.notify(f"'{cid}' now covers {shape}", title="Redrawn", markup=False)
            return
        self._open_dialog(shape)

    def on_map_view_shape_moved(self, message: MapView.ShapeMoved) -> None:
        closure = self.session.selected_closure
        if closure is not None:
            self.session.reshape(closure.id, message.shape)
            self._edited()
            self.notify(f"'{closure.id}' now covers {message.shape}", title="Moved", markup=False)

    def on_map_view_box_cancelled(self) -> None:
        self.session.reshaping = None
        self.update_status()
        self._impact_soon()

    def on_closure_list_selected(self, message: ClosureList.Selected) -> None:
        self.session.select(message.closure_id)
        self._go_to_selected()

    def _selection_changed(self) -> None:
        self.update_list()
        self.update_map()
        self.refresh_bindings()

    def _go_to_selected(self) -> None:
        closure = self.session.selected_closure
        if closure is not None:
            r = closure.shape.bounds
            self.map_view.cursor = ((r.x1 + r.x2) // 2, (r.y1 + r.y2) // 2)
        self._selection_changed()
        self.update_status()

    def _edited(self) -> None:
        self.update_all()
        self.refresh_bindings()

    def _dialog_done(self, result: DialogResult | None) -> None:
        if result is None:
            return
        added = self.session.closure(result.closure.id) is None
        self.session.put(result.closure)
        self._edited()
        self.notify(
            f"'{result.closure.id}': {windows_text(result.closure, self.session.tz)}",
            markup=False,
            title=f"Closure {'added' if added else 'changed'} (not saved yet)",
        )

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action in ("edit", "delete", "toggle_enabled", "reshape", "move_closure"):
            return True if self.session.selected is not None and not self.map_view.drawing else None
        if action == "undo":
            return True if self.session.history else None
        if action == "redo":
            return True if self.session.undone else None
        if action == "seal":  # shown only when the route slips past a closure
            return bool(self.planner.gaps)
        return super().check_action(action, parameters)  # the clock's half, then the screen

    def go_to_closure(self, closure_id: str) -> None:
        self.session.select(closure_id)
        self._go_to_selected()

    def action_next_closure(self) -> None:
        if self.session.select_next() is not None:
            self._go_to_selected()

    def action_reshape(self) -> None:
        """Redraw the selected closure (a box from its top-left corner, a polygon vertex by vertex
        from the cursor); its label and windows stay."""
        closure = self.session.selected_closure
        if closure is None:
            return
        self.session.reshaping = closure.id
        if isinstance(closure.shape, Rect):
            r = closure.shape
            self.map_view.begin_box((r.x1, r.y1), (r.x2 - 1, r.y2 - 1))
        else:
            self.map_view.action_polygon()

    def action_move_closure(self) -> None:
        """Pick up the selected closure: the cursor keys carry it, enter drops it, escape leaves it."""
        closure = self.session.selected_closure
        if closure is not None:
            self.map_view.begin_move(closure.shape)

    def action_seal(self) -> None:
        """Stretch the leaking closure to the walls (w, shown when the route slips past one)."""
        sealed = self.session.seal(self.planner.gaps, self.body.walls(), self.grid.resolution)
        if sealed is not None:
            self._edited()
            self.notify(f"'{sealed.id}' now reaches the walls: {sealed.shape}", title="Gap sealed", markup=False)

    def action_edit(self) -> None:
        closure = self.session.selected_closure
        if closure is not None:
            self._open_dialog(closure.shape, closure)

    def _open_dialog(self, shape: Shape, existing: Closure | None = None) -> None:
        taken = {c.id for c in self.session.closures}
        res = self.grid.resolution
        start = self.session.day_start(self.clock.now)
        site = self.site(start, start + timedelta(hours=24))  # the console's day, as the timeline
        dialog = ClosureDialog(
            shape,
            self.session.tz,
            self.clock.now,
            taken,
            existing=existing,
            resolution=res,
            site=site,
            schedule=self.session.doc.path,
        )
        self.app.push_screen(dialog, self._dialog_done)

    def action_delete(self) -> None:
        closure = self.session.selected_closure
        if closure is not None:
            self.session.remove(closure.id)
            self._edited()
            self.notify(f"'{closure.id}' deleted (u undoes)", title="Closure deleted", markup=False)

    def action_toggle_enabled(self) -> None:
        if self.session.selected is not None:
            self.session.toggle_enabled(self.session.selected)
            self._edited()

    def action_undo(self) -> None:
        what = self.session.undo()
        if what is not None:
            self._edited()
            self.notify(f"Undone: {what} (U redoes)", title="Undo", markup=False)

    def action_redo(self) -> None:
        what = self.session.redo()
        if what is not None:
            self._edited()
            self.notify(f"Redone: {what}", title="Redo", markup=False)

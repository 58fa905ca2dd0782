"""The operator console: the map, the closures, the timeline and the route, by keyboard.

Attributes down, messages up: this screen owns the state (the schedule document, the clock, the
route) and sets the widgets' attributes; widgets and workers report back with messages.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
from datetime import datetime, timedelta
from pathlib import Path

from textual import on, work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import Footer

from tvo_core.schedules.timeline import active as active_closures
from tvo_core.schedules.merge import effective_blocked
from tvo_core.planning.with_closures import plan_with
from tvo_core.schedules.timeline import timeline
from tvo_core.errors import ConflictError, NoPathError, TvoError
from tvo_core.maps.geometry import Rect
from tvo_core.maps.grid import OccupancyGrid
from tvo_core.planning.planner import plan
from tvo_core.robot.model import PRESETS
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.schedule_file import ScheduleDocument
from tvo_core.robot.simulate import simulate
from tvo_core.schedules.timeparse import parse_instant

from ..clock import SimClock
from ..messages import ForecastReady, PathReady
from ..widgets.closure_list import ClosureList, Row
from ..widgets.map_view import Layers, MapView, fit_scale
from ..widgets.status_bar import StatusBar
from ..widgets.timeline import Lane, Timeline
from .closure_dialog import ClosureDialog, DialogResult
from .help import HelpScreen
from .prompts import AskText, Choose

STEP_BIG = 10
PLACE_SNAP = 3  # squares: s/g near a named place pick the place


def _move(key: str, dx: int, dy: int, name: str, show: bool = False) -> Binding:
    return Binding(key, f"move_cursor({dx},{dy})", name, show=show, id=f"move_cursor_{key.replace('+', '_')}")


class ConsoleScreen(Screen):
    """The main screen."""

    BINDINGS = [
        _move("up", 0, -1, "Cursor up"), _move("down", 0, 1, "Cursor down"),
        _move("left", -1, 0, "Cursor left"), _move("right", 1, 0, "Cursor right"),
        _move("k", 0, -1, "Cursor up"), _move("j", 0, 1, "Cursor down"),
        _move("h", -1, 0, "Cursor left"), _move("l", 1, 0, "Cursor right"),
        _move("shift+up", 0, -STEP_BIG, "Cursor up fast"), _move("shift+down", 0, STEP_BIG, "Cursor down fast"),
        _move("shift+left", -STEP_BIG, 0, "Cursor left fast"), _move("shift+right", STEP_BIG, 0, "Cursor right fast"),
        _move("K", 0, -STEP_BIG, "Cursor up fast"), _move("J", 0, STEP_BIG, "Cursor down fast"),
        _move("H", -STEP_BIG, 0, "Cursor left fast"), _move("L", STEP_BIG, 0, "Cursor right fast"),
        Binding("n", "new_box", "New", id="new_box"),
        Binding("enter", "confirm", "Confirm box", show=False, id="confirm"),
        Binding("escape", "cancel", "Cancel box", show=False, id="cancel"),
        Binding("e", "edit", "Edit", id="edit"),
        Binding("r", "reshape", "Redraw box", show=False, id="reshape"),
        Binding("d", "delete", "Del", id="delete"),
        Binding("x", "toggle", "On/off", id="toggle"),
        Binding("u", "undo", "Undo", id="undo"),
        Binding("ctrl+z", "undo", "Undo", show=False, id="undo_z"),
        Binding("ctrl+s", "save", "Save", id="save"),
        # Help and quit come before the route keys: on an 80-column terminal the footer is cut.
        Binding("question_mark", "help", "Help", key_display="?", id="help"),
        Binding("q", "quit", "Quit", id="quit"),
        Binding("s", "set_start", "Start", id="set_start"),
        Binding("g", "set_goal", "Goal", id="set_goal"),
        Binding("space", "run_pause", "Run", id="run_pause"),
        Binding("left_square_bracket", "clock_step(-15)", "-15 min", show=False, key_display="[", id="clock_back"),
        Binding("right_square_bracket", "clock_step(15)", "+15 min", show=False, key_display="]", id="clock_forward"),
        Binding("t", "jump_time", "Time", id="jump_time"),
        Binding("plus", "faster", "Faster", show=False, key_display="+", id="faster"),
        Binding("minus", "slower", "Slower", show=False, key_display="-", id="slower"),
        Binding("z", "zoom(1)", "Zoom in", show=False, id="zoom_in"),
        Binding("Z", "zoom(-1)", "Zoom out", show=False, id="zoom_out"),
        Binding("f", "fit", "Fit map", show=False, id="fit"),
        Binding("c", "next_closure", "Next closure", show=False, id="next_closure"),
        Binding("v", "toggle_scan", "Laser layer", show=False, id="toggle_scan"),
    ]

    def __init__(self, grid: OccupancyGrid, doc: ScheduleDocument, clock: SimClock, *, demo: bool = False,
                 robot: str = "turtlebot") -> None:
        super().__init__()
        self.grid = grid
        self.doc = doc
        self.clock = clock
        self.demo = demo
        self.robot = PRESETS[robot]
        self.base = grid.blocked()
        self.saved: tuple[Closure, ...] = doc.schedule.closures
        self.history: list[tuple[Closure, ...]] = []
        self.anchor: tuple[int, int] | None = None
        self.reshaping: str | None = None  # the closure whose box is being redrawn
        places = doc.schedule.places
        self.start = places.get("S")
        self.goal = places.get("G")
        self.cursor = self.start or (grid.width // 2, grid.height // 2)
        self.selected: str | None = None
        self.path = None
        self.route_error: str | None = None
        self.baseline: dict[tuple, float | None] = {}
        self.active_ids: tuple[str, ...] = ()
        self._plan_key: tuple | None = None
        self._forecast_key: tuple | None = None
        self._generation = 0
        self.sim = None
        self.robot_frame = None
        self.show_scan = False
        self._last_tick = time.monotonic()
        self.fit = 1

    # -- layout ---------------------------------------------------------------------------------

    def compose(self) -> ComposeResult:
        with Horizontal(id="main"):
            yield MapView(self.grid, id="map")
            with Vertical(id="side"):
                yield ClosureList(id="closures")
        yield Timeline(id="timeline")
        yield StatusBar(id="status")
        yield Footer(compact=True)

    @property
    def map_view(self) -> MapView:
        return self.query_one(MapView)

    @property
    def closures(self) -> tuple[Closure, ...]:
        return self.doc.schedule.closures

    @property
    def tz(self):
        return self.doc.schedule.tz

    @property
    def dirty(self) -> bool:
        return self.closures != self.saved

    def on_mount(self) -> None:
        self.map_view.focus()
        self.map_view.cursor = self.cursor
        self.active_ids = tuple(c.id for c in active_closures(self.closures, self.clock.now, self.tz))
        self.call_after_refresh(self.action_fit)
        self._started = False
        self.update_all()
        self.set_interval(1 / 20, self._tick, name="clock")
        # Plan once the first frame is on screen: loading the compiled planner takes a moment.
        self.call_after_refresh(self._start_planning)

    def _start_planning(self) -> None:
        self._started = True
        self.request_plan()
        self.update_timeline()

    # -- the picture ----------------------------------------------------------------------------

    def state_of(self, closure: Closure) -> str:
        if not closure.enabled:
            return "off"
        return "active" if closure.id in self.active_ids else "later"

    def _when(self, closure: Closure) -> str:
        if not closure.enabled:
            return "disabled"
        if not closure.windows:
            return "no window: never applies"
        now = self.clock.now
        interval = closure.next_interval(now, self.tz)
        if interval is None:
            return "no further windows"
        start, end = interval
        if start <= now:
            return f"closed until {self._clock_text(end)}"
        return f"closes {self._clock_text(start)}"

    def _clock_text(self, at: datetime) -> str:
        local, now = at.astimezone(self.tz), self.clock.now.astimezone(self.tz)
        if local.date() == now.date():
            return f"{local:%H:%M}"
        if local.date() == (now + timedelta(days=1)).date():
            return f"{local:%H:%M} tomorrow"
        return f"{local:%a %d %b %H:%M}"

    def update_all(self) -> None:
        self.update_map()
        self.update_list()
        self.update_timeline()
        self.update_status()
        self.request_plan()

    def update_map(self) -> None:
        selected = next((c.rect for c in self.closures if c.id == self.selected), None)
        box = Rect.from_corners(*self.anchor, *self.cursor) if self.anchor else None
        robot = None
        if self.robot_frame is not None:
            robot = (self.robot_frame.x, self.robot_frame.y, self.robot_frame.theta)
        path = self.robot_frame.path if self.robot_frame is not None and self.sim is not None else (
            self.path.cells if self.path is not None else None)
        self.map_view.layers = Layers(
            closures=tuple((c.rect, self.state_of(c)) for c in self.closures),
            selected=selected, path=path, start=self.start, goal=self.goal, robot=robot, box=box,
            scan=self.scan_points() if self.show_scan else None,
        )

    def scan_points(self):
        """Where the laser's beams hit, seen from the robot (or from the start when idle)."""
        from tvo_core.sensing.laser import scan

        if self.robot_frame is not None:
            px, py, theta = self.robot_frame.x, self.robot_frame.y, self.robot_frame.theta
        elif self.start is not None:
            px, py, theta = self.start[0] + 0.5, self.start[1] + 0.5, 0.0
        else:
            return None
        hits = scan(self.grid, *self.grid.pixel_to_map(px, py), theta).hits()
        return np.column_stack(self.grid.map_to_pixel(hits[:, 0], hits[:, 1]))

    def update_list(self) -> None:
        widget = self.query_one(ClosureList)
        widget.rows = tuple(
            Row(c.id, c.title, self.state_of(c), self._when(c), "; ".join(w.describe() for w in c.windows) or "no window")
            for c in self.closures
        )
        widget.selected = self.selected
        widget.dirty = self.dirty
        name = self.doc.path.name if self.doc.path else "new schedule"
        widget.title = f"Closures · {name}{' (demo)' if self.demo else ''}"

    def update_timeline(self) -> None:
        widget = self.query_one(Timeline)
        now = self.clock.now
        start = now.astimezone(self.tz).replace(minute=0, second=0, microsecond=0) - timedelta(hours=2)
        end = start + timedelta(hours=24)
        lanes = []
        span = (end - start).total_seconds()
        for c in self.closures:
            spans = tuple(((s - start).total_seconds() / span, (e - start).total_seconds() / span)
                          for s, e in c.occurrences(start, end, self.tz))
            lanes.append(Lane(c.id, spans, self.state_of(c)))
        widget.lanes = tuple(lanes)
        widget.start_hour = start.hour
        widget.now_frac = (now - start).total_seconds() / span
        self.request_forecast(start, end)

    def update_status(self) -> None:
        bar = self.query_one(StatusBar)
        x, y = self.cursor
        wx, wy = self.grid.cell_centre_world(x, y)
        local = self.clock.now.astimezone(self.tz)
        if self.size.width >= 100:
            bar.cursor = f"x {x} y {y} px · {wx:.2f} m, {wy:.2f} m"
            bar.clock = f"{local:%a %d %b %H:%M:%S} {self.clock.label()}"
        else:  # a small terminal: the same facts, shorter
            bar.cursor = f"{x},{y}"
            bar.clock = f"{local:%a %H:%M} {self.clock.label()}"
        bar.active = ", ".join(self.active_ids)
        if self.anchor is not None:
            box = Rect.from_corners(*self.anchor, *self.cursor)
            verb = f"REDRAW {self.reshaping}" if self.reshaping else "BOX"
            bar.mode = f"{verb} {box.width} x {box.height} px"
        elif self.sim is not None and self.robot_frame is not None:
            bar.mode = f"ROBOT {self.robot_frame.status} {self.robot_frame.speed:.2f} m/s"
        else:
            bar.mode = ""
        bar.route = self.route_text()

    def route_text(self) -> str:
        if self.start is None or self.goal is None:
            return "route: set start (s) and goal (g)"
        if self.route_error:
            return f"no route: {self.route_error}"
        if self.path is None:
            return "route: planning…"
        length = self.path.length
        text = f"{length:.0f} px ({length * self.grid.resolution:.1f} m)"
        base = self.baseline.get((self.start, self.goal))
        if base:
            text += f", {(length / base - 1) * 100:+.1f} %"
        return text

    # -- planning (workers) ---------------------------------------------------------------------

    def request_plan(self) -> None:
        if not getattr(self, "_started", True):
            return
        if self.start is None or self.goal is None:
            self.path, self.route_error = None, None
            return
        key = (self.start, self.goal, self.active_ids, self._generation)
        if key == self._plan_key:
            return
        self._plan_key = key
        active = [c for c in self.closures if c.id in self.active_ids]
        self._plan_worker(key, active)

    @work(thread=True, exclusive=True, group="plan")
    def _plan_worker(self, key: tuple, active: list[Closure]) -> None:
        start, goal = key[0], key[1]
        baseline = self.baseline.get((start, goal))
        if (start, goal) not in self.baseline:
            try:
                baseline = plan(self.base, start, goal).length
            except NoPathError:
                baseline = None
        try:
            path, error = plan_with(self.base, active, start, goal), None
        except NoPathError as exc:  # the same words as 'tvo plan': which end, which closures
            path, error = None, str(exc)
        self.post_message(PathReady(key, path, baseline, key[2], error))

    @on(PathReady)
    def _path_ready(self, message: PathReady) -> None:
        if message.key != self._plan_key:
            return
        self.baseline[(message.key[0], message.key[1])] = message.baseline
        self.path, self.route_error = message.path, message.error
        self.update_map()
        self.update_status()

    def request_forecast(self, start: datetime, end: datetime) -> None:
        if not getattr(self, "_started", True):
            return
        if self.start is None or self.goal is None:
            self.query_one(Timeline).forecast = ()
            return
        key = (self.start, self.goal, start, self._generation)
        if key == self._forecast_key:
            return
        self._forecast_key = key
        self._forecast_worker(key, start, end, self.closures)

    @work(thread=True, exclusive=True, group="forecast")
    def _forecast_worker(self, key: tuple, start: datetime, end: datetime, closures: tuple[Closure, ...]) -> None:
        span = (end - start).total_seconds()
        lengths: dict[tuple[str, ...], float | None] = {}
        points = []
        for segment in timeline(closures, start, end, self.tz):
            if segment.active not in lengths:
                on = [c for c in closures if c.id in segment.active]
                try:
                    lengths[segment.active] = plan(effective_blocked(self.base, on), key[0], key[1]).length
                except NoPathError:
                    lengths[segment.active] = None
            points.append(((segment.start - start).total_seconds() / span, lengths[segment.active]))
        self.post_message(ForecastReady(key, points))

    @on(ForecastReady)
    def _forecast_ready(self, message: ForecastReady) -> None:
        if message.key == self._forecast_key:
            self.query_one(Timeline).forecast = tuple(message.points)

    # -- the clock and the robot ----------------------------------------------------------------

    def _tick(self) -> None:
        now = time.monotonic()
        elapsed, self._last_tick = now - self._last_tick, now
        if not self.clock.running:
            return
        self.clock.advance(min(elapsed, 0.5))
        self._time_moved(notify=True)
        if self.sim is not None:
            self._advance_robot()
        self.update_status()

    def _time_moved(self, *, notify: bool) -> None:
        before = set(self.active_ids)
        self.active_ids = tuple(c.id for c in active_closures(self.closures, self.clock.now, self.tz))
        after = set(self.active_ids)
        if after != before:
            if notify:
                at = f"{self.clock.now.astimezone(self.tz):%H:%M}"
                for cid in sorted(after - before):
                    self.notify(f"'{cid}' is closed from {at}", title="Window opened")
                for cid in sorted(before - after):
                    self.notify(f"'{cid}' is open again from {at}", title="Window closed")
            self.update_map()
            self.update_list()
            self.request_plan()
        self.update_timeline()

    def _advance_robot(self) -> None:
        try:
            while self.robot_frame is None or self.robot_frame.at < self.clock.now:
                frame = next(self.sim)
                self.robot_frame = frame
                for event in frame.events:
                    if event.kind in ("replan", "blocked", "escape", "arrived", "resume", "stuck", "stopped"):
                        self.notify(event.detail, title=f"Robot: {event.kind}",
                                    severity="warning" if event.kind in ("blocked", "stuck", "stopped") else "information")
                if frame.status in ("arrived", "stopped"):
                    self.sim = None
                    break
        except StopIteration:
            self.sim = None
        self.update_map()

    # -- actions --------------------------------------------------------------------------------

    def check_action(self, action: str, parameters: tuple) -> bool | None:
        if action in ("edit", "delete", "toggle", "reshape"):
            return True if self.selected is not None and self.anchor is None else None
        if action == "confirm":
            return True if self.anchor is not None else None
        if action == "undo":
            return True if self.history else None
        return True

    def action_move_cursor(self, dx: int, dy: int) -> None:
        step = self.map_view.scale
        x = min(max(0, self.cursor[0] + dx * step), self.grid.width - 1)
        y = min(max(0, self.cursor[1] + dy * step), self.grid.height - 1)
        self._set_cursor((x, y))

    def _set_cursor(self, cell: tuple[int, int]) -> None:
        self.cursor = cell
        self.map_view.cursor = cell
        if self.anchor is None:
            under = [c for c in self.closures if c.rect.contains(*cell)]
            if under and under[-1].id != self.selected:
                self.selected = under[-1].id
                self.update_list()
                self.refresh_bindings()
        self.update_map()
        self.update_status()

    @on(MapView.Clicked)
    def _clicked(self, message: MapView.Clicked) -> None:
        self._set_cursor((message.x, message.y))

    @on(ClosureList.Selected)
    def _picked(self, message: ClosureList.Selected) -> None:
        self._select(message.closure_id, move=True)

    def _select(self, closure_id: str | None, *, move: bool = False) -> None:
        self.selected = closure_id
        closure = next((c for c in self.closures if c.id == closure_id), None)
        if move and closure is not None:
            r = closure.rect
            self.cursor = ((r.x1 + r.x2) // 2, (r.y1 + r.y2) // 2)
            self.map_view.cursor = self.cursor
        self.update_list()
        self.update_map()
        self.update_status()
        self.refresh_bindings()

    def action_toggle_scan(self) -> None:
        self.show_scan = not self.show_scan
        self.update_map()

    def action_next_closure(self) -> None:
        if not self.closures:
            return
        ids = [c.id for c in self.closures]
        index = (ids.index(self.selected) + 1) % len(ids) if self.selected in ids else 0
        self._select(ids[index], move=True)

    def zoom_levels(self) -> list[int]:
        """Scales from 1:1 up to the whole map: powers of two and the fitting scale."""
        fit = self.fit
        return sorted({1, fit} | {2 ** k for k in range(1, 16) if 2 ** k < fit})

    def action_zoom(self, direction: int) -> None:
        levels = self.zoom_levels()
        scale = self.map_view.scale
        if direction > 0:
            smaller = [s for s in levels if s < scale]
            scale = smaller[-1] if smaller else levels[0]
        else:
            larger = [s for s in levels if s > scale]
            scale = larger[0] if larger else levels[-1]
        self.map_view.scale = scale
        self.action_move_cursor(0, 0)

    def action_fit(self) -> None:
        view = self.map_view
        self.fit = fit_scale(self.grid, *view.scrollable_content_region.size)
        view.scale = self.fit

    def on_resize(self) -> None:
        self.update_status()
        was_fitted = self.map_view.scale == self.fit
        self.call_after_refresh(self.action_fit if was_fitted else lambda: None)

    def action_new_box(self) -> None:
        self.anchor = self.cursor
        self.selected = None
        self.update_map()
        self.update_status()
        self.update_list()
        self.refresh_bindings()

    def action_reshape(self) -> None:
        """Redraw the selected closure's box: the anchor is its top-left corner, the cursor
        goes to its bottom-right; move, then enter keeps the label and windows."""
        closure = self._selected()
        if closure is None:
            return
        self.reshaping = closure.id
        self.anchor = (closure.rect.x1, closure.rect.y1)
        self.cursor = (closure.rect.x2 - 1, closure.rect.y2 - 1)
        self.map_view.cursor = self.cursor
        self.update_map()
        self.update_status()
        self.refresh_bindings()

    def action_cancel(self) -> None:
        self.reshaping = None
        if self.anchor is not None:
            self.anchor = None
            self.update_map()
            self.update_status()
            self.refresh_bindings()

    def action_confirm(self) -> None:
        if self.anchor is None:
            return
        rect = Rect.from_corners(*self.anchor, *self.cursor).clipped(self.grid.width, self.grid.height)
        self.anchor = None
        self.refresh_bindings()
        if self.reshaping is not None:
            closure = next((c for c in self.closures if c.id == self.reshaping), None)
            self.reshaping = None
            if closure is not None:
                self._change(lambda: self.doc.put(dataclasses.replace(closure, rect=rect)))
                self._select(closure.id)
                self.notify(f"'{closure.id}' now covers {rect}", title="Box redrawn")
            return
        taken = {c.id for c in self.closures}
        self.app.push_screen(ClosureDialog(rect, self.tz, self.clock.now, taken), self._dialog_done)

    def _dialog_done(self, result: DialogResult | None) -> None:
        if result is None:
            self.update_map()
            self.update_status()
            return
        self._change(lambda: self.doc.put(result.closure))
        self._select(result.closure.id)
        self.notify(f"'{result.closure.id}': {'; '.join(w.describe() for w in result.closure.windows)}",
                    title="Closure saved (unsaved file)")

    def action_edit(self) -> None:
        closure = self._selected()
        if closure is None:
            return
        taken = {c.id for c in self.closures}
        self.app.push_screen(ClosureDialog(closure.rect, self.tz, self.clock.now, taken, existing=closure), self._dialog_done)

    def _selected(self) -> Closure | None:
        return next((c for c in self.closures if c.id == self.selected), None)

    def action_delete(self) -> None:
        closure = self._selected()
        if closure is None:
            return
        self._change(lambda: self.doc.remove(closure.id))
        self.selected = None
        self.notify(f"'{closure.id}' deleted (u undoes)", title="Closure deleted")
        self.update_all()
        self.refresh_bindings()

    def action_toggle(self) -> None:
        closure = self._selected()
        if closure is None:
            return
        self._change(lambda: self.doc.put(dataclasses.replace(closure, enabled=not closure.enabled)))

    def _change(self, edit) -> None:
        """Apply an edit to the document, remembering the state before it for undo."""
        self.history.append(self.closures)
        edit()
        self._closures_changed()

    def _closures_changed(self) -> None:
        self._generation += 1
        self.active_ids = tuple(c.id for c in active_closures(self.closures, self.clock.now, self.tz))
        if self.selected not in {c.id for c in self.closures}:
            self.selected = None
        self.update_all()
        self.refresh_bindings()

    def action_undo(self) -> None:
        if not self.history:
            return
        previous = self.history.pop()
        returning = {c.id for c in previous} - {c.id for c in self.closures}
        self.doc.set_closures(previous)
        if len(returning) == 1:  # a deleted closure comes back selected, as it left
            self.selected = returning.pop()
        self._closures_changed()
        self.notify("Undone", title="Undo")

    def action_set_start(self) -> None:
        self.start = self._snap(self.cursor)
        self.update_all()

    def action_set_goal(self) -> None:
        self.goal = self._snap(self.cursor)
        self.update_all()

    def _snap(self, cell: tuple[int, int]) -> tuple[int, int]:
        """A named place near the cursor, or the cursor itself."""
        reach = PLACE_SNAP * self.map_view.scale
        best = None
        for name, (px, py) in self.doc.schedule.places.items():
            d = math.hypot(px - cell[0], py - cell[1])
            if d <= reach and (best is None or d < best[0]):
                best = (d, (px, py), name)
        if best:
            self.notify(f"at place {best[2]}", title="Snapped")
            return best[1]
        return cell

    def action_clock_step(self, minutes: int) -> None:
        self.clock.step(minutes)
        self._time_moved(notify=False)
        self.update_status()

    def action_faster(self) -> None:
        self.clock.faster()
        self.update_status()

    def action_slower(self) -> None:
        self.clock.slower()
        self.update_status()

    def action_run_pause(self) -> None:
        self.clock.running = not self.clock.running
        self._last_tick = time.monotonic()
        if self.clock.running and self.sim is None and self.start and self.goal:
            try:
                self.sim = simulate(self.grid, self.closures, self.tz, self.clock.now, self.start, self.goal, self.robot)
                self.robot_frame = next(self.sim)
            except NoPathError as exc:
                self.sim = None
                self.notify(str(exc), title="Robot cannot start", severity="warning")
        self.update_map()
        self.update_status()

    def action_jump_time(self) -> None:
        def check(text: str) -> str | None:
            try:
                self._parse_time(text)
            except TvoError as exc:
                return str(exc)
            return None

        current = self.clock.now.astimezone(self.tz)
        self.app.push_screen(
            AskText("Jump to a time", f"{current:%H:%M}", check,
                    hint="HH:MM today, or an ISO time like 2026-12-14T12:00 (in the schedule's zone)"),
            self._jumped,
        )

    def _parse_time(self, text: str) -> datetime:
        text = text.strip()
        if len(text) <= 5 and ":" in text:
            from tvo_core.schedules.timeparse import localize, parse_clock

            today = self.clock.now.astimezone(self.tz).date()
            return localize(datetime.combine(today, parse_clock(text)), self.tz)
        return parse_instant(text, self.tz)

    def _jumped(self, text: str | None) -> None:
        if text is None:
            return
        self.clock.now = self._parse_time(text)
        self._time_moved(notify=False)
        self.update_status()

    def action_help(self) -> None:
        self.app.push_screen(HelpScreen(list(self.BINDINGS) + list(self.app.BINDINGS)))

    # -- saving and quitting --------------------------------------------------------------------

    def action_save(self, then=None) -> None:
        if self.demo or self.doc.path is None:
            name = self.doc.path.name if self.doc.path else "schedule.yaml"
            self.app.push_screen(
                AskText("Save schedule as", str(Path.cwd() / name), self._check_path,
                        hint="The bundled demo is never overwritten; choose where to keep your copy."),
                lambda value: value and self._save_to(Path(value).expanduser(), then=then),
            )
            return
        self._save_to(self.doc.path, then=then)

    def _check_path(self, text: str) -> str | None:
        if not text.strip():
            return "give a file name"
        path = Path(text).expanduser()
        if path.is_dir():
            return "that is a folder; add a file name"
        if path.suffix not in (".yaml", ".yml"):
            return "use a .yaml file name"
        return None

    def _save_to(self, path: Path, *, overwrite: bool = False, then=None) -> None:
        try:
            written = self.doc.save(path, overwrite=overwrite)
        except ConflictError as exc:
            self.app.push_screen(
                Choose("Not saved: the file changed on disk", [("overwrite", "Overwrite it"), ("saveas", "Save as…"), ("cancel", "Cancel")], str(exc)),
                lambda choice: self._conflict(choice, path, then),
            )
            return
        except (OSError, TvoError) as exc:
            self.notify(str(exc), title="Not saved", severity="error")
            return
        self.demo = False
        self.saved = self.closures
        self.update_list()
        self.notify(f"{written}", title="Saved")
        if then:
            then()

    def _conflict(self, choice: str | None, path: Path, then) -> None:
        if choice == "overwrite":
            self._save_to(path, overwrite=True, then=then)
        elif choice == "saveas":
            self.app.push_screen(AskText("Save schedule as", str(path.with_name(path.stem + "-mine.yaml")), self._check_path),
                                 lambda value: value and self._save_to(Path(value).expanduser(), then=then))

    def action_quit(self) -> None:
        if not self.dirty:
            self.app.exit()
            return
        self.app.push_screen(
            Choose("Save changes before quitting?", [("save", "Save"), ("discard", "Quit without saving"), ("cancel", "Cancel")],
                   f"{len(self.history)} unsaved change(s) to the closures."),
            self._quit_choice,
        )

    def _quit_choice(self, choice: str | None) -> None:
        if choice == "save":
            self.action_save(then=self.app.exit)
        elif choice == "discard":
            self.app.exit()

"""The operator console: the map, the closures, the timeline and the route, by keyboard.

This screen routes. The editing state lives in :class:`~tvo_tui.editing.EditSession` (no
Textual), the map view owns the cursor, the zoom and the box being drawn, and planning, the
forecast and the robot run in worker threads. Attributes go down to the widgets; messages come
up from them and from the workers.
"""

from __future__ import annotations

import time
from datetime import datetime, timedelta
from typing import ClassVar

import numpy as np
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import Footer

from tvo_core.errors import TvoError
from tvo_core.maps.grid import OccupancyGrid
from tvo_core.planning.footprint import BodyGrid
from tvo_core.planning.planner import Path as Route
from tvo_core.robot.model import PRESETS
from tvo_core.schedules.schedule_file import ScheduleDocument
from tvo_core.schedules.timeparse import parse_when

from .. import keys
from ..clock import SimClock
from ..editing import Change, EditSession
from ..formatting import route_text, windows_text
from ..presenting import change_news, closure_rows, day_lanes, map_overlay, mode_text, robot_news, status_line
from ..widgets.closure_list import ClosureList
from ..widgets.map_view import MapView
from ..widgets.robot_driver import RobotDriver
from ..widgets.route_planner import RoutePlanner
from ..widgets.serve_status import ServeStatus
from ..widgets.status_bar import StatusBar
from ..widgets.timeline import Timeline
from .closure_dialog import ClosureDialog, DialogResult
from .help import HelpScreen
from .prompts import AskText
from .saving import SaveFlow

PLACE_SNAP = 3  # squares: s/g near a named place pick the place


class ConsoleScreen(Screen):
    """The main screen."""

    BINDINGS: ClassVar[list[BindingType]] = [*keys.CONSOLE]

    def __init__(
        self,
        grid: OccupancyGrid,
        doc: ScheduleDocument,
        clock: SimClock,
        *,
        demo: bool = False,
        robot: str = "turtlebot",
    ) -> None:
        super().__init__()
        self.grid = grid
        self.session = EditSession(doc, clock, demo=demo)
        self.robot = PRESETS[robot]
        self.body = BodyGrid(grid, self.robot.planning_radius)  # one footprint for route, forecast and robot
        self._started = False
        self._gaps_told: set[str] = set()
        self.show_scan = False
        self.saving = SaveFlow(self, self.session, self.update_list)
        self._last_tick = time.monotonic()

    @property
    def clock(self) -> SimClock:
        return self.session.clock

    @property
    def map_view(self) -> MapView:
        return self.query_one(MapView)

    @property
    def planner(self) -> RoutePlanner:
        return self.query_one(RoutePlanner)

    @property
    def driver(self) -> RobotDriver:
        return self.query_one(RobotDriver)

    @property
    def robot_frame(self):  # noqa: ANN201 - the frame the robot is at, for the map and the tests
        return self.driver.frame

    def compose(self) -> ComposeResult:
        with Horizontal(id="main"):
            yield MapView(self.grid, id="map")
            with Vertical(id="side"):
                yield ClosureList(id="closures")
                yield ServeStatus(id="serve")
        yield Timeline(id="timeline")
        yield StatusBar(id="status")
        yield Footer(compact=True)
        yield RobotDriver(self.grid, self.robot)
        yield RoutePlanner(self.body)

    def on_mount(self) -> None:
        view = self.map_view
        view.focus()
        view.cursor = self.session.start or (self.grid.width // 2, self.grid.height // 2)
        self.update_all()
        self.set_interval(1 / 20, self._tick, name="clock")
        self.query_one(ServeStatus).tz = self.session.tz
        self.watch_service()
        self.set_interval(2.0, self.watch_service, name="serve")
        # Plan once the first frame is on screen: loading the compiled planner takes a moment.
        self.call_after_refresh(self._start_planning)

    def watch_service(self) -> None:
        """Look for a ``tvo serve`` applying this file (its state.json), every couple of seconds."""
        from tvo_core.ros.service import find_service

        path, panel = self.session.doc.path, self.query_one(ServeStatus)
        panel.display = path is not None and not self.session.demo  # the shipped demo is never served
        if panel.display and path is not None:
            panel.found = find_service(path)

    def _start_planning(self) -> None:
        self._started = True
        self.update_all()

    # -- attributes down ------------------------------------------------------------------------

    def update_all(self) -> None:
        self.update_map()
        self.update_list()
        self.update_timeline()
        self.update_status()
        self.request_plan()

    def update_map(self) -> None:
        frame = self.robot_frame
        path = frame.path if frame is not None and self.driver.driving else (self.path.cells if self.path else None)
        scan = self.scan_points() if self.show_scan else None
        self.map_view.overlay = map_overlay(self.session, path, frame, scan, self.robot.radius / self.grid.resolution)

    def scan_points(self) -> np.ndarray | None:
        """Where the laser's beams hit, seen from the robot (or from the start when idle)."""
        from tvo_core.sensing.laser import hits_in_pixels

        frame, start = self.robot_frame, self.session.start
        if frame is not None:
            return hits_in_pixels(self.grid, frame.x, frame.y, frame.theta)
        return hits_in_pixels(self.grid, start[0] + 0.5, start[1] + 0.5, 0.0) if start is not None else None

    def update_list(self) -> None:
        widget = self.query_one(ClosureList)
        widget.rows, widget.hidden, widget.title = closure_rows(self.session, self.clock.now)
        widget.selected, widget.dirty = self.session.selected, self.session.dirty

    def _day_shown(self) -> tuple[datetime, datetime]:
        """The timeline's span: from two hours before now (on the hour), for 24 hours."""
        start = self.session.day_start(self.clock.now)
        return start, start + timedelta(hours=24)

    def update_timeline(self) -> None:
        widget, s = self.query_one(Timeline), self.session
        start, end = self._day_shown()
        widget.lanes = day_lanes(s, start, end)
        widget.start_hour = start.hour
        widget.now_frac = (self.clock.now - start).total_seconds() / (end - start).total_seconds()
        if self._started:
            ends = (s.start, s.goal) if s.start is not None and s.goal is not None else None
            widget.request_forecast((ends, start, s.generation), self.body, s.closures, ends, start, end, s.tz)

    def update_status(self) -> None:
        view, s = self.map_view, self.session
        mode = mode_text(s, view.box, self.robot_frame, self.driver.driving)
        robot = f"{self.robot.name} r {self.robot.radius:.3f} m"
        world = self.grid.cell_centre_world(*view.cursor)
        self.query_one(StatusBar).status = status_line(s, view.cursor, world, mode, self.route_text(), robot)

    @property
    def path(self) -> Route | None:
        return self.planner.path

    def route_text(self) -> str:
        s, planner = self.session, self.planner
        return route_text(
            planner.path,
            planner.error,
            planner.baseline_for(s.start, s.goal),
            self.grid.resolution,
            ends_set=s.start is not None and s.goal is not None,
        )

    # -- workers: the route, the day's forecast, the robot ---------------------------------------

    def request_plan(self) -> None:
        s = self.session
        if self._started:
            self.planner.request((s.start, s.goal, s.active_ids, s.generation), s.start, s.goal, s.active_closures())

    @on(RoutePlanner.Ready)
    def _route_ready(self, message: RoutePlanner.Ready) -> None:
        told = {str(g) for g in message.gaps}
        for gap in message.gaps:
            if str(gap) not in self._gaps_told:  # once per leak, not on every replan
                self.notify(
                    f"{gap}. Press w to stretch it to the walls.",
                    title="The closure leaks",
                    severity="warning",
                    markup=False,
                )
        self._gaps_told = told
        self.refresh_bindings()
        self.update_map()
        self.update_status()

    def _tick(self) -> None:
        now = time.monotonic()
        elapsed, self._last_tick = now - self._last_tick, now
        if not self.clock.running:
            return
        self.clock.advance(min(elapsed, 0.5))
        self._time_moved(notify=True)
        self.driver.drive_to(self.clock.now)
        self.update_status()

    @on(RobotDriver.Moved)
    def _robot_moved(self, message: RobotDriver.Moved) -> None:
        for text, title, severity in robot_news(message.frames):
            self.notify(text, title=title, severity=severity, markup=False)  # type: ignore[arg-type]
        self.update_map()
        self.update_status()

    @on(RobotDriver.Failed)
    def _robot_failed(self, message: RobotDriver.Failed) -> None:
        self.notify(message.reason, title="Robot cannot start", severity="warning", markup=False)

    def _time_moved(self, *, notify: bool) -> None:
        change = self.session.time_moved()
        if change:
            if notify:
                self._announce(change)
            self.update_map()
            self.update_list()
            self.request_plan()
        self.update_timeline()

    def _announce(self, change: Change) -> None:
        for text, title, _ in change_news(change, self.session.tz):
            self.notify(text, title=title, markup=False)

    # -- messages up from the widgets -----------------------------------------------------------

    @on(MapView.CursorMoved)
    def _cursor_moved(self, message: MapView.CursorMoved) -> None:
        s = self.session
        if message.box is not None:
            if s.reshaping is None and s.selected is not None:
                s.select(None)
                self._selection_changed()
        elif s.select_under((message.x, message.y)):
            self._selection_changed()
        self.update_status()

    @on(MapView.BoxDrawn)
    def _box_drawn(self, message: MapView.BoxDrawn) -> None:
        s = self.session
        self.update_status()
        if s.reshaping is not None:
            cid, s.reshaping = s.reshaping, None
            s.reshape(cid, message.rect)
            self._edited()
            self.notify(f"'{cid}' now covers {message.rect}", title="Box redrawn", markup=False)
            return
        taken = {c.id for c in s.closures}
        self.app.push_screen(ClosureDialog(message.rect, s.tz, self.clock.now, taken), self._dialog_done)

    @on(MapView.BoxCancelled)
    def _box_cancelled(self) -> None:
        self.session.reshaping = None
        self.update_status()

    @on(ClosureList.Selected)
    def _picked(self, message: ClosureList.Selected) -> None:
        self.session.select(message.closure_id)
        self._go_to_selected()

    def _selection_changed(self) -> None:
        self.update_list()
        self.update_map()
        self.refresh_bindings()

    def _go_to_selected(self) -> None:
        closure = self.session.selected_closure
        if closure is not None:
            r = closure.rect
            self.map_view.cursor = ((r.x1 + r.x2) // 2, (r.y1 + r.y2) // 2)
        self._selection_changed()
        self.update_status()

    def _edited(self) -> None:
        self.update_all()
        self.refresh_bindings()

    def _dialog_done(self, result: DialogResult | None) -> None:
        if result is None:
            return
        self.session.put(result.closure)
        self._edited()
        self.notify(
            f"'{result.closure.id}': {windows_text(result.closure)}",
            markup=False,
            title="Closure changed (not saved yet)",
        )

    # -- actions --------------------------------------------------------------------------------

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action in ("edit", "delete", "toggle_enabled", "reshape"):
            return True if self.session.selected is not None and self.map_view.box_anchor is None else None
        if action == "undo":
            return True if self.session.history else None
        if action == "seal":  # shown only when the route slips past a closure
            return bool(self.planner.gaps)
        return True

    def action_toggle_scan(self) -> None:
        self.show_scan = not self.show_scan
        self.update_map()

    def action_next_closure(self) -> None:
        if self.session.select_next() is not None:
            self._go_to_selected()

    def action_reshape(self) -> None:
        """Redraw the selected closure's box from its top-left corner; its label and windows stay."""
        closure = self.session.selected_closure
        if closure is not None:
            self.session.reshaping = closure.id
            self.map_view.begin_box((closure.rect.x1, closure.rect.y1), (closure.rect.x2 - 1, closure.rect.y2 - 1))

    def action_seal(self) -> None:
        """Stretch the leaking closure (the selected one, else the first that leaks) to the walls."""
        from tvo_core.planning.gaps import seal

        gaps = self.planner.gaps
        if not gaps:
            return
        chosen = next((g for g in gaps if g.closure == self.session.selected), gaps[0])
        closure = self.session.closure(chosen.closure)
        if closure is not None:
            rect = seal(self.body.walls(), closure, self.grid.resolution)
            self.session.reshape(closure.id, rect)
            self._edited()
            self.notify(f"'{closure.id}' now reaches the walls: {rect}", title="Gap sealed", markup=False)

    def action_edit(self) -> None:
        closure = self.session.selected_closure
        if closure is not None:
            taken = {c.id for c in self.session.closures}
            self.app.push_screen(
                ClosureDialog(closure.rect, self.session.tz, self.clock.now, taken, existing=closure), self._dialog_done
            )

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
        if self.session.undo():
            self._edited()
            self.notify("Undone", title="Undo")

    def action_set_end(self, which: str) -> None:
        cell, place = self.session.snap(self.map_view.cursor, PLACE_SNAP * self.map_view.scale)
        if place is not None:
            self.notify(f"at place {place}", title="Snapped", markup=False)
        self.set_end(which, cell)

    def set_end(self, which: str, cell: tuple[int, int]) -> None:
        """Put the route's ``start`` or ``goal`` on ``cell``."""
        setattr(self.session, which, cell)
        self.update_all()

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
        s = self.session
        self.clock.running = not self.clock.running
        self._last_tick = time.monotonic()
        if self.clock.running and s.start and s.goal:
            self.driver.depart(s.closures, s.tz, self.clock.now, s.start, s.goal)
        self.update_status()

    def action_jump_time(self) -> None:
        tz = self.session.tz

        def check(text: str) -> str | None:
            try:
                parse_when(text, tz, self.clock.now)
            except TvoError as exc:
                return str(exc)
            return None

        self.app.push_screen(
            AskText(
                "Jump to a time",
                f"{self.clock.now.astimezone(tz):%H:%M}",
                check,
                hint="HH:MM today, or an ISO time like 2026-12-14T12:00 (schedule's zone)",
            ),
            self._jumped,
        )

    def _jumped(self, text: str | None) -> None:
        if text is not None:
            self.clock.now = parse_when(text, self.session.tz, self.clock.now)
            self._time_moved(notify=False)
            self.update_status()

    def action_help(self) -> None:
        app_keys = [b for b in self.app.BINDINGS if isinstance(b, Binding)]
        self.app.push_screen(HelpScreen([*keys.MAP, *keys.CONSOLE, *app_keys]))

    # -- saving and quitting --------------------------------------------------------------------

    def action_save(self) -> None:
        self.saving.save()

    def action_quit(self) -> None:
        self.saving.quit()

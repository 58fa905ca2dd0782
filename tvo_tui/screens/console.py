"""The operator console: the map, the closures, the timeline and the route, by keyboard.

This screen routes. The editing state lives in :class:`~tvo_tui.editing.EditSession` (no
Textual), the map view owns the cursor, the zoom and the box being drawn, and planning, the
forecast and the robot run in worker threads. Attributes go down to the widgets; messages come
up from them and from the workers.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from datetime import datetime, timedelta
from pathlib import Path
from typing import Any

import numpy as np
from textual import on, work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import Footer

from tvo_core.errors import ConflictError, NoPathError, TvoError
from tvo_core.maps.grid import OccupancyGrid
from tvo_core.planning.forecast import forecast
from tvo_core.planning.planner import Path as Route
from tvo_core.planning.planner import plan
from tvo_core.planning.with_closures import plan_with
from tvo_core.robot.model import PRESETS
from tvo_core.robot.simulate import Frame, simulate
from tvo_core.schedules.schedule_file import ScheduleDocument
from tvo_core.schedules.timeparse import parse_when

from ..clock import SimClock
from ..editing import Change, EditSession
from ..formatting import route_text, when_text, windows_text
from ..messages import ForecastReady, PathReady, RobotFailed, RobotMoved
from ..widgets.closure_list import ClosureList, Row
from ..widgets.map_view import MapView, Overlay
from ..widgets.status_bar import StatusBar
from ..widgets.timeline import Lane, Timeline
from .closure_dialog import ClosureDialog, DialogResult
from .help import HelpScreen
from .prompts import AskText, Choose

PLACE_SNAP = 3  # squares: s/g near a named place pick the place
ROBOT_NEWS = ("replan", "blocked", "escape", "arrived", "resume", "stuck", "stopped")


class ConsoleScreen(Screen):
    """The main screen."""

    BINDINGS = [
        Binding("e", "edit", "Edit", id="edit"),
        Binding("r", "reshape", "Redraw box", show=False, id="reshape"),
        Binding("d", "delete", "Del", id="delete"),
        Binding("x", "toggle_enabled", "On/off", id="toggle_enabled"),
        Binding("u", "undo", "Undo", id="undo"),
        Binding("ctrl+z", "undo", "Undo", show=False, id="undo_z"),
        Binding("ctrl+s", "save", "Save", id="save"),
        # Help and quit come before the route keys: on an 80-column terminal the footer is cut.
        Binding("question_mark", "help", "Help", key_display="?", id="help"),
        Binding("q", "quit", "Quit", id="quit"),
        Binding("s", "set_end('start')", "Start", id="set_start"),
        Binding("g", "set_end('goal')", "Goal", id="set_goal"),
        Binding("space", "run_pause", "Run", id="run_pause"),
        Binding("left_square_bracket", "clock_step(-15)", "-15 min", show=False, key_display="[", id="clock_back"),
        Binding("right_square_bracket", "clock_step(15)", "+15 min", show=False, key_display="]", id="clock_forward"),
        Binding("t", "jump_time", "Time", id="jump_time"),
        Binding("plus", "faster", "Faster", show=False, key_display="+", id="faster"),
        Binding("minus", "slower", "Slower", show=False, key_display="-", id="slower"),
        Binding("c", "next_closure", "Next closure", show=False, id="next_closure"),
        Binding("v", "toggle_scan", "Laser layer", show=False, id="toggle_scan"),
    ]

    def __init__(self, grid: OccupancyGrid, doc: ScheduleDocument, clock: SimClock, *, demo: bool = False,
                 robot: str = "turtlebot") -> None:
        super().__init__()
        self.grid = grid
        self.session = EditSession(doc, clock, demo=demo)
        self.robot = PRESETS[robot]
        self.base = grid.blocked()
        self.path: Route | None = None
        self.route_error: str | None = None
        self.baseline: dict[tuple[Any, Any], float | None] = {}
        self._plan_key: tuple[Any, ...] | None = None
        self._forecast_key: tuple[Any, ...] | None = None
        self._started = False
        self.sim: Any = None  # the robot's simulation, a generator of frames, touched only by its worker
        self.robot_frame: Frame | None = None
        self._robot_busy = False
        self.show_scan = False
        self._last_tick = time.monotonic()

    @property
    def clock(self) -> SimClock:
        return self.session.clock

    @property
    def map_view(self) -> MapView:
        return self.query_one(MapView)

    def compose(self) -> ComposeResult:
        with Horizontal(id="main"):
            yield MapView(self.grid, id="map")
            with Vertical(id="side"):
                yield ClosureList(id="closures")
        yield Timeline(id="timeline")
        yield StatusBar(id="status")
        yield Footer(compact=True)

    def on_mount(self) -> None:
        view = self.map_view
        view.focus()
        view.cursor = self.session.start or (self.grid.width // 2, self.grid.height // 2)
        self.update_all()
        self.set_interval(1 / 20, self._tick, name="clock")
        # Plan once the first frame is on screen: loading the compiled planner takes a moment.
        self.call_after_refresh(self._start_planning)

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
        s = self.session
        selected = s.selected_closure
        frame = self.robot_frame
        path = frame.path if frame is not None and self.sim is not None else (self.path.cells if self.path else None)
        self.map_view.overlay = Overlay(
            closures=tuple((c.rect, s.state_of(c)) for c in s.closures),
            selected=selected.rect if selected else None, path=path, start=s.start, goal=s.goal,
            robot=(frame.x, frame.y, frame.theta) if frame is not None else None,
            scan=self.scan_points() if self.show_scan else None,
        )

    def scan_points(self) -> np.ndarray | None:
        """Where the laser's beams hit, seen from the robot (or from the start when idle)."""
        from tvo_core.sensing.laser import scan

        if self.robot_frame is not None:
            px, py, theta = self.robot_frame.x, self.robot_frame.y, self.robot_frame.theta
        elif self.session.start is not None:
            px, py, theta = self.session.start[0] + 0.5, self.session.start[1] + 0.5, 0.0
        else:
            return None
        hits = scan(self.grid, *self.grid.pixel_to_map(px, py), theta).hits()
        return np.column_stack(self.grid.map_to_pixel(hits[:, 0], hits[:, 1]))

    def update_list(self) -> None:
        s, widget = self.session, self.query_one(ClosureList)
        now = self.clock.now
        widget.rows = tuple(Row(c.id, c.title, s.state_of(c), when_text(c, now, s.tz), windows_text(c))
                            for c in s.closures)
        widget.selected = s.selected
        widget.dirty = s.dirty
        name = s.doc.path.name if s.doc.path else "new schedule"
        widget.title = f"Closures · {name}{' (demo)' if s.demo else ''}"

    def _day_shown(self) -> tuple[datetime, datetime]:
        """The timeline's span: from two hours before now (on the hour), for 24 hours."""
        start = self.clock.now.astimezone(self.session.tz).replace(minute=0, second=0, microsecond=0)
        start -= timedelta(hours=2)
        return start, start + timedelta(hours=24)

    def update_timeline(self) -> None:
        widget, s = self.query_one(Timeline), self.session
        start, end = self._day_shown()
        span = (end - start).total_seconds()
        widget.lanes = tuple(
            Lane(c.id, tuple(((a - start).total_seconds() / span, (b - start).total_seconds() / span)
                             for a, b in c.occurrences(start, end, s.tz)), s.state_of(c))
            for c in s.closures
        )
        widget.start_hour = start.hour
        widget.now_frac = (self.clock.now - start).total_seconds() / span
        self.request_forecast(start, end)

    def update_status(self) -> None:
        bar, s = self.query_one(StatusBar), self.session
        x, y = self.map_view.cursor
        wx, wy = self.grid.cell_centre_world(x, y)
        local = self.clock.now.astimezone(s.tz)
        if self.size.width >= 100:
            bar.cursor = f"x {x} y {y} px · {wx:.2f} m, {wy:.2f} m"
            bar.clock = f"{local:%a %d %b %H:%M:%S} {self.clock.label()}"
        else:  # a small terminal: the same facts, shorter
            bar.cursor = f"{x},{y}"
            bar.clock = f"{local:%a %H:%M} {self.clock.label()}"
        bar.active = ", ".join(s.active_ids)
        box = self.map_view.box
        if box is not None:
            verb = f"REDRAW {s.reshaping}" if s.reshaping else "BOX"
            bar.mode = f"{verb} {box.width} x {box.height} px"
        elif self.sim is not None and self.robot_frame is not None:
            bar.mode = f"ROBOT {self.robot_frame.status} {self.robot_frame.speed:.2f} m/s"
        else:
            bar.mode = ""
        bar.route = self.route_text()

    def route_text(self) -> str:
        s = self.session
        return route_text(self.path, self.route_error, self.baseline.get((s.start, s.goal)), self.grid.resolution,
                          ends_set=s.start is not None and s.goal is not None)

    # -- workers: the route, the day's forecast, the robot ---------------------------------------

    def request_plan(self) -> None:
        s = self.session
        if not self._started:
            return
        if s.start is None or s.goal is None:
            self.path, self.route_error = None, None
            return
        key = (s.start, s.goal, s.active_ids, s.generation)
        if key != self._plan_key:
            self._plan_key = key
            self._plan_worker(key, s.start, s.goal, s.active_closures())

    @work(thread=True, exclusive=True, group="plan")
    def _plan_worker(self, key: tuple[Any, ...], start: tuple[int, int], goal: tuple[int, int], active: list) -> None:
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
        self.post_message(PathReady(key, path, baseline, error))

    @on(PathReady)
    def _path_ready(self, message: PathReady) -> None:
        if message.key != self._plan_key:
            return
        s = self.session
        self.baseline[(s.start, s.goal)] = message.baseline
        self.path, self.route_error = message.path, message.error
        self.update_map()
        self.update_status()

    def request_forecast(self, start: datetime, end: datetime) -> None:
        s = self.session
        if not self._started:
            return
        if s.start is None or s.goal is None:
            self.query_one(Timeline).forecast = ()
            return
        key = (s.start, s.goal, start, s.generation)
        if key != self._forecast_key:
            self._forecast_key = key
            self._forecast_worker(key, s.start, s.goal, start, end, s.closures)

    @work(thread=True, exclusive=True, group="forecast")
    def _forecast_worker(self, key: tuple[Any, ...], a: tuple[int, int], b: tuple[int, int],
                         start: datetime, end: datetime, closures: tuple) -> None:
        self.post_message(ForecastReady(key, forecast(self.base, closures, a, b, start, end, self.session.tz)))

    @on(ForecastReady)
    def _forecast_ready(self, message: ForecastReady) -> None:
        if message.key != self._forecast_key:
            return
        start, end = self._day_shown()
        span = (end - start).total_seconds()
        self.query_one(Timeline).forecast = tuple(
            ((st.start - start).total_seconds() / span, st.length) for st in message.stretches)

    def _tick(self) -> None:
        now = time.monotonic()
        elapsed, self._last_tick = now - self._last_tick, now
        if not self.clock.running:
            return
        self.clock.advance(min(elapsed, 0.5))
        self._time_moved(notify=True)
        if self.sim is not None and not self._robot_busy:
            self._robot_busy = True
            self._drive_worker(self.clock.now)
        self.update_status()

    @work(thread=True, exclusive=True, group="robot")
    def _drive_worker(self, until: datetime) -> None:
        """Step the simulation up to ``until``; the first call also sets off (and plans)."""
        frames: list[Frame] = []
        try:
            if self.sim is None:
                return
            while not frames or (frames[-1].at < until and frames[-1].status not in ("arrived", "stopped")):
                frames.append(next(self.sim))
        except StopIteration:
            pass
        self.post_message(RobotMoved(frames))

    @work(thread=True, exclusive=True, group="robot")
    def _depart_worker(self, session_closures: tuple, start: tuple[int, int], goal: tuple[int, int],
                       at: datetime) -> None:
        try:
            self.sim = simulate(self.grid, session_closures, self.session.tz, at, start, goal, self.robot)
            frames = [next(self.sim)]
        except NoPathError as exc:
            self.sim = None
            self.post_message(RobotFailed(str(exc)))
            return
        self.post_message(RobotMoved(frames))

    @on(RobotMoved)
    def _robot_moved(self, message: RobotMoved) -> None:
        self._robot_busy = False
        for frame in message.frames:
            for event in frame.events:
                if event.kind in ROBOT_NEWS:
                    warn = event.kind in ("blocked", "stuck", "stopped")
                    self.notify(event.detail, title=f"Robot: {event.kind}", markup=False,
                                severity="warning" if warn else "information")
        if message.frames:
            self.robot_frame = message.frames[-1]
            if self.robot_frame.status in ("arrived", "stopped"):
                self.sim = None
        self.update_map()
        self.update_status()

    @on(RobotFailed)
    def _robot_failed(self, message: RobotFailed) -> None:
        self._robot_busy = False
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
        at = f"{change.at.astimezone(self.session.tz):%H:%M}"
        for cid in change.opened:
            self.notify(f"'{cid}' is closed from {at}", title="Window opened", markup=False)
        for cid in change.closed:
            self.notify(f"'{cid}' is open again from {at}", title="Window closed", markup=False)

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
        self.notify(f"'{result.closure.id}': {windows_text(result.closure)}", markup=False,
                    title="Closure changed (not saved yet)")

    # -- actions --------------------------------------------------------------------------------

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action in ("edit", "delete", "toggle_enabled", "reshape"):
            return True if self.session.selected is not None and self.map_view.box_anchor is None else None
        if action == "undo":
            return True if self.session.history else None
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

    def action_edit(self) -> None:
        closure = self.session.selected_closure
        if closure is not None:
            taken = {c.id for c in self.session.closures}
            self.app.push_screen(ClosureDialog(closure.rect, self.session.tz, self.clock.now, taken, existing=closure),
                                 self._dialog_done)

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
        if self.clock.running and self.sim is None and s.start and s.goal and not self._robot_busy:
            self._robot_busy = True
            self._depart_worker(s.closures, s.start, s.goal, self.clock.now)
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
            AskText("Jump to a time", f"{self.clock.now.astimezone(tz):%H:%M}", check,
                    hint="HH:MM today, or an ISO time like 2026-12-14T12:00 (schedule's zone)"),
            self._jumped,
        )

    def _jumped(self, text: str | None) -> None:
        if text is not None:
            self.clock.now = parse_when(text, self.session.tz, self.clock.now)
            self._time_moved(notify=False)
            self.update_status()

    def action_help(self) -> None:
        self.app.push_screen(HelpScreen([*MapView.BINDINGS, *self.BINDINGS, *self.app.BINDINGS]))

    # -- saving and quitting --------------------------------------------------------------------

    def action_save(self, then: Callable[[], object] | None = None) -> None:
        s = self.session
        if s.demo or s.doc.path is None:
            name = s.doc.path.name if s.doc.path else "schedule.yaml"
            self.app.push_screen(
                AskText("Save schedule as", str(Path.cwd() / name), _check_path,
                        hint="The bundled demo is never overwritten; choose where to keep your copy."),
                lambda value: value and self._save_to(Path(value).expanduser(), then=then),
            )
            return
        self._save_to(s.doc.path, then=then)

    def _save_to(self, path: Path, *, overwrite: bool = False, then: Callable[[], object] | None = None) -> None:
        try:
            written = self.session.doc.save(path, overwrite=overwrite)
        except ConflictError as exc:
            choices = [("overwrite", "Overwrite it"), ("saveas", "Save as…"), ("cancel", "Cancel")]
            self.app.push_screen(Choose("Not saved: the file changed on disk", choices, str(exc)),
                                 lambda choice: self._conflict(choice, path, then))
            return
        except (OSError, TvoError) as exc:
            self.notify(str(exc), title="Not saved", severity="error", markup=False)
            return
        self.session.mark_saved()
        self.update_list()
        self.notify(f"{written}", title="Saved", markup=False)
        if then:
            then()

    def _conflict(self, choice: str | None, path: Path, then: Callable[[], object] | None) -> None:
        if choice == "overwrite":
            self._save_to(path, overwrite=True, then=then)
        elif choice == "saveas":
            self.app.push_screen(AskText("Save schedule as", str(path.with_name(path.stem + "-mine.yaml")), _check_path),
                                 lambda value: value and self._save_to(Path(value).expanduser(), then=then))

    def action_quit(self) -> None:
        if not self.session.dirty:
            self.app.exit()
            return
        choices = [("save", "Save"), ("discard", "Quit without saving"), ("cancel", "Cancel")]
        self.app.push_screen(Choose("Save changes before quitting?", choices,
                                    f"{len(self.session.history)} unsaved change(s) to the closures."),
                             self._quit_choice)

    def _quit_choice(self, choice: str | None) -> None:
        if choice == "save":
            self.action_save(then=self.app.exit)
        elif choice == "discard":
            self.app.exit()


def _check_path(text: str) -> str | None:
    if not text.strip():
        return "give a file name"
    path = Path(text).expanduser()
    if path.is_dir():
        return "that is a folder; add a file name"
    if path.suffix not in (".yaml", ".yml"):
        return "use a .yaml file name"
    return None

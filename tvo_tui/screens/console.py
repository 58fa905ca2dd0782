"""The operator console: the map, the closures, the timeline and the route, by keyboard.

This screen routes. The editing state lives in :class:`~tvo_tui.editing.EditSession` (no
Textual), the map view owns the cursor, the zoom and the box being drawn, and planning, the
forecast and the robot run in worker threads. Attributes go down to the widgets; messages come
up from them and from the workers.
"""

from __future__ import annotations

import time
from datetime import timedelta
from typing import ClassVar

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, Vertical

from tvo_core.maps.grid import OccupancyGrid
from tvo_core.planning.footprint import BodyGrid
from tvo_core.robot.model import PRESETS
from tvo_core.schedules.document import ScheduleDocument

from .. import keys
from ..clock import SimClock
from ..editing import EditSession
from ..widgets.closure_list import ClosureList
from ..widgets.crowd_walker import CrowdWalker
from ..widgets.day_forecaster import DayForecaster
from ..widgets.footer import FittingFooter
from ..widgets.impact_panel import ImpactPanel
from ..widgets.map_view import MapView
from ..widgets.place_list import PlaceList
from ..widgets.robot_driver import RobotDriver
from ..widgets.route_planner import RoutePlanner
from ..widgets.serve_status import ServeStatus
from ..widgets.status_bar import StatusBar
from ..widgets.timeline import Timeline
from .agenda import AgendaScreen
from .clock_keys import ClockKeys
from .closure_keys import ClosureKeys
from .crowd_test import CrowdTestScreen
from .help import HelpScreen
from .prompts import AskText
from .saving import SaveFlow

PLACE_SNAP = 3  # squares: s/g near a named place pick the place
AGENDA_DAYS = 7  # the agenda's days (A), from the clock's today
#: The crowd test (C): departures from when a crowd next walks, this far apart, each with this
#: many crowds drawn: a few pairs of trips, tens of seconds in a worker (tvo crowd runs more).
CROWD_TEST_DEPARTURES, CROWD_TEST_EVERY, CROWD_TEST_SEEDS = 3, timedelta(minutes=20), 2
PLACE_HINT = (
    "Letters, digits, - _ . On a place: a new name renames it, empty removes it. A name in use moves that place here."
)


def check_place_name(text: str) -> str | None:
    from tvo_core.schedules.schedule import PLACE_NAME_PATTERN

    return (
        None
        if PLACE_NAME_PATTERN.match(text.strip())
        else "a name of letters, digits, '-', '_' or '.', words one space apart (Mail room)"
    )


class ConsoleScreen(ClosureKeys, ClockKeys):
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
        self.body = BodyGrid.shared(grid, self.robot.planning_radius)  # one footprint for route, forecast and robot
        self._started = False
        self._routed = False  # the first route has come back (see update_timeline)
        self._gaps_told: set[str] = set()
        self.show_scan = False
        self.saving = SaveFlow(self, self.session, self.update_list)
        self._last_tick = time.monotonic()

    def compose(self) -> ComposeResult:
        with Horizontal(id="main"):
            yield MapView(self.grid, id="map")
            with Vertical(id="side"):
                yield ClosureList(id="closures")
                yield ImpactPanel(id="drawing-impact", now=True)
                yield PlaceList(id="places")
                yield ServeStatus(id="serve")
        yield Timeline(id="timeline")
        yield StatusBar(id="status")
        yield FittingFooter(compact=True)
        yield RobotDriver(self.grid, self.robot)
        yield CrowdWalker(self.grid)
        yield DayForecaster()
        yield RoutePlanner(self.body, self.robot.max_speed)

    def on_mount(self) -> None:
        view = self.map_view
        view.focus()
        view.cursor = self.session.start or (self.grid.width // 2, self.grid.height // 2)
        self.update_all()
        self.set_interval(1 / 20, self._tick, name="clock")
        self.serve_status.tz = self.session.tz
        self.watch_service()
        # Load the compiled planner and inflate the map for the body, side by side, while the
        # first frame is drawn (numba's loading is mostly LLVM, which runs without the GIL).
        self.run_worker(self._load_planner, thread=True, group="prepare", exit_on_error=False)
        self.run_worker(self.body.base, thread=True, group="prepare", exit_on_error=False)
        self.call_after_refresh(self._start_planning)
        self.follow_crowds()

    @property
    def serve_status(self) -> ServeStatus:
        return self.query_one(ServeStatus)

    def watch_service(self) -> None:
        """Point the service panel at the open file (once saved; the shipped demo is never served)."""
        self.serve_status.path = None if self.session.demo else self.session.doc.path

    @staticmethod
    def _load_planner() -> None:
        from tvo_core.planning.planner import warm_up

        warm_up()  # behind a lock: the planning workers that start meanwhile wait for it, once

    def _start_planning(self) -> None:
        self._started = True
        self.update_all()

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
        if not self._routed:
            self._routed = True
            self.update_timeline()

    # -- actions --------------------------------------------------------------------------------

    def action_toggle_scan(self) -> None:
        self.show_scan = not self.show_scan
        self.update_map()

    def action_set_end(self, which: str) -> None:
        cell, place = self.session.snap(self.map_view.cursor, PLACE_SNAP * self.map_view.scale)
        if place is not None:
            self.notify(f"at place {place}", title="Snapped", markup=False)
        self.set_end(which, cell)

    def action_go_to(self) -> None:
        """Move the cursor to a typed point: ``X,Y`` pixels, ``Xm,Ym`` metres or a place. Drawing,
        it places the box's corner or the polygon's next vertex there: corners by typing."""
        from tvo_core.errors import PointError
        from tvo_core.planning.points import parse_point

        places = self.session.places

        def cell_of(text: str) -> tuple[int, int] | str:
            try:
                x, y = parse_point(text, self.grid, places, "the point")
            except PointError as exc:
                return str(exc)
            if not (0 <= x < self.grid.width and 0 <= y < self.grid.height):
                return f"({x}, {y}) is off the map ({self.grid.width} x {self.grid.height} pixels)"
            return x, y

        def check(text: str) -> str | None:
            found = cell_of(text) if text.strip() else None
            return found if isinstance(found, str) else None

        def chosen(text: str | None) -> None:
            found = cell_of(text) if text and text.strip() else None
            if isinstance(found, tuple):
                self.map_view.move_to(found)

        hint = "X,Y in pixels (576,1161), Xm,Ym in metres (23.8m,4.3m) or a place name"
        self.app.push_screen(AskText("Go to", "", check, hint=hint), chosen)

    def action_place(self) -> None:
        """Name a place at the cursor (a name already used moves that place here)."""
        cursor = self.map_view.cursor
        _, near = self.session.snap(cursor, PLACE_SNAP * self.map_view.scale)

        def named(name: str | None) -> None:
            if name is not None and not name.strip() and near is not None:  # an empty name removes it
                self.session.remove_place(near)
                self.update_all()
                self.notify(f"{near} removed", title="Place", markup=False)
                return
            name = (name or "").strip()
            if name and near is not None and name not in self.session.places:  # a new name for it
                self.session.rename_place(near, name)
                self.update_all()
                self.notify(f"{near} is now {name}", title="Place", markup=False)
            elif name and name != near:
                moved = name in self.session.places
                self.session.put_place(name, cursor)
                self.update_all()
                self.notify(f"{name} {'moved to' if moved else 'is at'} {cursor}", title="Place", markup=False)

        check = check_place_name if near is None else (lambda text: check_place_name(text) if text.strip() else None)
        prompt = AskText(f"Name the place at {cursor}", near or "", check, hint=PLACE_HINT)
        self.app.push_screen(prompt, named)

    def set_end(self, which: str, cell: tuple[int, int]) -> None:
        """Put the route's ``start`` or ``goal`` on ``cell`` (the place S or G, kept with the schedule)."""
        self.session.set_end(which, cell)
        self.update_all()

    def action_agenda(self) -> None:
        """The next seven days from the clock's today, of the closures as they are now (edits too)."""
        from tvo_core.schedules.agenda import agenda

        s = self.session
        today = self.clock.now.astimezone(s.tz).date()
        days = agenda(s.closures, today, AGENDA_DAYS, s.tz)
        self.app.push_screen(AgendaScreen(days, s.doc.schedule.timezone))

    def action_crowd_test(self) -> None:
        """``tvo crowd`` for the selected closure: trips with it and with the passage open, among
        the schedule's crowds from when they next walk, as a chart (closed against open)."""
        from tvo_core.schedules.crowd import next_walking

        s = self.session
        closure = s.selected_closure
        if not s.crowds:
            self.notify("This schedule has no crowds: add 'crowds:' (people walking between two places).", markup=False)
            return
        if closure is None:
            self.notify("Select the closure to test first (c goes from one to the next).", markup=False)
            return
        if s.start is None or s.goal is None:
            self.notify("Set the route's start and goal first (s, g).", markup=False)
            return
        first = next_walking(s.crowds, self.clock.now, s.tz)
        if first is None:
            self.notify("No crowd's window ever opens: nobody to drive among.", markup=False)
            return
        departures = [first + k * CROWD_TEST_EVERY for k in range(CROWD_TEST_DEPARTURES)]
        seeds = range(1, CROWD_TEST_SEEDS + 1)
        robot = self.driver.robot
        self.app.push_screen(
            CrowdTestScreen(self.grid, closure, s.crowds, s.tz, s.start, s.goal, robot, departures, seeds)
        )

    def action_help(self) -> None:
        app_keys = [b for b in self.app.BINDINGS if isinstance(b, Binding)]
        self.app.push_screen(HelpScreen([*keys.MAP, *keys.CONSOLE, *app_keys]))

    # -- saving and quitting --------------------------------------------------------------------

    def action_save(self) -> None:
        self.saving.save()

    def action_quit(self) -> None:
        self.saving.quit()

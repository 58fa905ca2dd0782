"""What the console shows, and how the session reaches its widgets: a Screen of its own.

The base of the console screen's two halves, :mod:`.closure_keys` and :mod:`.clock_keys`, each
of which declares only its own keys and handlers; :class:`~.console.ConsoleScreen` puts them
together with the layout and the actions that belong to neither. Every ``update_*`` here is
"attributes down": it reads the session and sets what a widget shows.
"""

from __future__ import annotations

from datetime import datetime, timedelta

from textual import on
from textual.screen import Screen

from tvo_core.maps.grid import OccupancyGrid
from tvo_core.planning.footprint import BodyGrid
from tvo_core.planning.planner import Path as Route
from tvo_core.robot.model import RobotModel
from tvo_core.robot.simulate import Frame

from ..clock import SimClock
from ..editing import EditSession
from ..presenting import closure_rows, day_lanes, map_overlay, mode_text, scan_from, status_line
from ..widgets.closure_list import ClosureList
from ..widgets.crowd_walker import CrowdWalker
from ..widgets.day_forecaster import DayForecaster
from ..widgets.map_view import MapView
from ..widgets.place_list import PlaceList
from ..widgets.robot_driver import RobotDriver
from ..widgets.route_planner import RoutePlanner
from ..widgets.status_bar import StatusBar
from ..widgets.timeline import Timeline


class ConsoleView(Screen[None]):
    """The session, the widgets by their roles, and the updates that feed them."""

    grid: OccupancyGrid
    body: BodyGrid
    robot: RobotModel
    session: EditSession
    show_scan: bool = False
    _started: bool = False  # planning has begun (after the first frame)
    _routed: bool = False  # the first route has come back (see update_timeline)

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
    def walker(self) -> CrowdWalker:
        return self.query_one(CrowdWalker)

    def among_people(self) -> bool:
        """The robot is on a trip among a crowd (its frames carry the people)."""
        frame = self.driver.frame
        return self.driver.driving and frame is not None and frame.people is not None

    def follow_crowds(self) -> None:
        """Keep the crowds walking with the clock, unless the robot's trip has them."""
        if not self.among_people():
            s = self.session
            self.walker.follow(s.crowds, s.tz, self.clock.now)

    def on_crowd_walker_walked(self, message: CrowdWalker.Walked) -> None:
        if not self.among_people():
            self.update_map()

    @property
    def robot_frame(self) -> Frame | None:
        """The frame the robot is at (for the map, the status and the tests)."""
        return self.driver.frame

    def space_pauses(self) -> bool:
        """What space does now: pause a running clock that has nothing left to start, else run.

        With the clock live and the robot idle at a start and goal, space sets the robot off
        (it never pauses first), so the footer's word and the key always agree.
        """
        s = self.session
        idle = bool(s.start and s.goal) and not (self.driver.driving or self.driver.preparing)
        return self.clock.running and not idle

    def update_all(self) -> None:
        self.update_map()
        self.update_list()
        self.update_timeline()
        self.update_status()
        self.request_plan()

    def update_map(self) -> None:
        frame = self.robot_frame
        path = frame.path if frame is not None and self.driver.driving else (self.path.cells if self.path else None)
        scan = scan_from(self.grid, frame, self.session.start) if self.show_scan else None
        people = frame.people if self.among_people() and frame is not None else self.walker.people
        radius = self.robot.radius / self.grid.resolution
        self.map_view.overlay = map_overlay(self.session, path, frame, scan, radius, people)

    def update_list(self) -> None:
        widget = self.query_one(ClosureList)
        widget.rows, widget.hidden, widget.title = closure_rows(self.session, self.clock.now)
        widget.selected, widget.dirty = self.session.selected, self.session.dirty
        self.query_one(PlaceList).places = tuple((n, x, y) for n, (x, y) in self.session.places.items())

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
        # The day's forecast and site wait for the first route: on two cores they would slow it.
        if self._started and (self._routed or s.start is None or s.goal is None):
            ends = (s.start, s.goal) if s.start is not None and s.goal is not None else None
            days = self.query_one(DayForecaster)
            days.request_forecast((ends, s.generation), self.body, s.closures, ends, start, end, s.tz)
            days.request_site(
                (s.generation, tuple(s.places.items())), self.body, s.places, s.closures, start, end, s.tz
            )

    @on(DayForecaster.ForecastReady)
    def _day_route_ready(self, message: DayForecaster.ForecastReady) -> None:
        self.query_one(Timeline).forecast = DayForecaster.fractions(message)

    @on(DayForecaster.SiteReady)
    def _day_site_ready(self, message: DayForecaster.SiteReady) -> None:
        self.query_one(Timeline).cut_off = message.spans

    def update_status(self) -> None:
        view, s = self.map_view, self.session
        drawn = view.box or view.sketch or view.moved
        res = self.grid.resolution
        driver = self.driver
        moving = view.moving is not None
        mode = mode_text(s, drawn, self.robot_frame, driver.driving, res, moving=moving, preparing=driver.preparing)
        robot = f"{self.robot.name} r {self.robot.radius:.3f} m"
        world = self.grid.cell_centre_world(*view.cursor)
        self.query_one(StatusBar).status = status_line(s, view.cursor, world, mode, self.route_text(), robot)

    @property
    def path(self) -> Route | None:
        return self.planner.path

    def route_text(self) -> str:
        return self.planner.describe(self.session.start, self.session.goal)

    def request_plan(self) -> None:
        s = self.session
        if self._started:
            self.planner.request((s.start, s.goal, s.active_ids, s.generation), s.start, s.goal, s.active_closures())

"""What both halves of the console's routing read: the session, the widgets by their roles,
and the ``update_*`` methods the console screen provides (it overrides these stand-ins).

The base of :mod:`.closure_keys` and :mod:`.clock_keys`, so each declares only its own keys.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from tvo_core.maps.grid import OccupancyGrid
from tvo_core.planning.footprint import BodyGrid

from ..clock import SimClock
from ..editing import EditSession
from ..widgets.map_view import MapView
from ..widgets.robot_driver import RobotDriver
from ..widgets.route_planner import RoutePlanner

if TYPE_CHECKING:
    from textual.screen import Screen as _Screen
else:
    _Screen = object


class ConsoleParts(_Screen):
    grid: OccupancyGrid
    body: BodyGrid
    session: EditSession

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

    def space_pauses(self) -> bool:
        """What space does now: pause a running clock that has nothing left to start, else run.

        With the clock live and the robot idle at a start and goal, space sets the robot off
        (it never pauses first), so the footer's word and the key always agree.
        """
        s = self.session
        idle = bool(s.start and s.goal) and not (self.driver.driving or self.driver.preparing)
        return self.clock.running and not idle

    def update_all(self) -> None:
        raise NotImplementedError

    def update_list(self) -> None:
        raise NotImplementedError

    def update_map(self) -> None:
        raise NotImplementedError

    def update_status(self) -> None:
        raise NotImplementedError

    def update_timeline(self) -> None:
        raise NotImplementedError

    def request_plan(self) -> None:
        raise NotImplementedError

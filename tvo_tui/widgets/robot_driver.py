"""The simulated robot, driven off the event loop: it sets off, then keeps up with the clock.

A widget with nothing to draw: it owns the mission (a generator of frames from the core's
simulation) and the worker thread that advances it, so planning and replanning never stall the
console. It reports each batch of frames with ``Moved`` and a failure to set off with ``Failed``.
When a crowd of the schedule is walking as it sets off, the trip is the one ``tvo crowd``
measures (:func:`tvo_core.crowds.live.among_people`): people in every frame, the robot slowing
and stopping for them; the map as the crowds walk it is worked out once and kept.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from datetime import datetime, tzinfo

from textual import work
from textual.message import Message
from textual.widget import Widget

from tvo_core.errors import NoPathError
from tvo_core.maps.grid import OccupancyGrid
from tvo_core.robot.model import RobotModel
from tvo_core.robot.simulate import Frame, simulate
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.crowd import Crowd

DONE = ("arrived", "stopped")


class RobotDriver(Widget):
    """Call :meth:`depart`, then :meth:`drive_to` as the clock runs; read ``frame``."""

    DEFAULT_CSS = "RobotDriver { display: none; }"

    @dataclass
    class Moved(Message):
        """The frames the robot stepped through, in order (the last is where it is)."""

        frames: list[Frame]

    @dataclass
    class Failed(Message):
        reason: str

    def __init__(self, grid: OccupancyGrid, robot: RobotModel, **kwargs: object) -> None:
        super().__init__(**kwargs)  # type: ignore[arg-type]
        self.grid = grid
        self.robot = robot
        self.frame: Frame | None = None
        self._mission: Iterator[Frame] | None = None
        self._busy = False

    @property
    def preparing(self) -> bool:
        """Setting off: planning the first route (on a fresh install the kernels compile first)."""
        return self._busy and self._mission is None

    @property
    def driving(self) -> bool:
        """A mission is under way (it may be waiting for a closure to lift)."""
        return self._mission is not None

    def depart(
        self,
        closures: Sequence[Closure],
        tz: tzinfo,
        at: datetime,
        start: tuple[int, int],
        goal: tuple[int, int],
        crowds: Sequence[Crowd] = (),
    ) -> None:
        if not self._busy and self._mission is None:
            self._busy = True
            self._depart(tuple(closures), tz, at, start, goal, tuple(crowds))

    def drive_to(self, until: datetime) -> None:
        """Advance the mission up to ``until`` in the background; ignored while a step runs."""
        if not self._busy and self._mission is not None:
            self._busy = True
            self._drive(until)

    @work(thread=True, exclusive=True, group="robot")
    def _depart(
        self,
        closures: tuple[Closure, ...],
        tz: tzinfo,
        at: datetime,
        start: tuple[int, int],
        goal: tuple[int, int],
        crowds: tuple[Crowd, ...],
    ) -> None:
        from tvo_core.crowds.live import among_people, crowds_open  # numba, skfmm: on first use
        from tvo_core.crowds.walkers import walking_site

        try:
            if crowds_open(crowds, at, tz):
                site = walking_site(self.grid, crowds)  # worked out once, then kept
                mission = among_people(self.grid, closures, tz, at, start, goal, self.robot, crowds, site=site)
            else:
                mission = simulate(self.grid, closures, tz, at, start, goal, self.robot)
            first = next(mission)
        except NoPathError as exc:
            self.post_message(self.Failed(str(exc)))
            return
        self._mission = mission
        self.post_message(self.Moved([first]))

    @work(thread=True, exclusive=True, group="robot")
    def _drive(self, until: datetime) -> None:
        frames: list[Frame] = []
        mission = self._mission
        if mission is not None:
            for frame in mission:
                frames.append(frame)
                if frame.at >= until or frame.status in DONE:
                    break
        self.post_message(self.Moved(frames))

    def on_robot_driver_moved(self, message: Moved) -> None:
        self._busy = False
        if message.frames:
            self.frame = message.frames[-1]
            if self.frame.status in DONE:
                self._mission = None

    def on_robot_driver_failed(self, message: Failed) -> None:
        self._busy = False

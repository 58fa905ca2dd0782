"""The schedule's crowds walking while their windows are open, kept up with the clock off the
event loop (as the robot is): a widget with nothing to draw that posts ``Walked`` with where
the people are. The console draws them on the map when the robot is not driving among them
(then the robot's own trip has its people)."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from datetime import datetime, timedelta, tzinfo

import numpy as np
from textual import work
from textual.message import Message
from textual.widget import Widget

from tvo_core.maps.grid import OccupancyGrid
from tvo_core.schedules.crowd import Crowd

#: A clock that jumps (t, [ ]) or runs ahead further than this starts the walk afresh at the new
#: time (warmed up), rather than walking every step in between.
FRESH_AFTER = timedelta(minutes=5)


class CrowdWalker(Widget):
    """Call :meth:`follow` with the clock's time; read ``people`` (pixels, or None: nobody walks)."""

    DEFAULT_CSS = "CrowdWalker { display: none; }"

    @dataclass
    class Walked(Message):
        people: np.ndarray | None

    def __init__(self, grid: OccupancyGrid, **kwargs: object) -> None:
        super().__init__(**kwargs)  # type: ignore[arg-type]
        self.grid = grid
        self.people: np.ndarray | None = None
        self._walk: Iterator[tuple[datetime, np.ndarray]] | None = None
        self._at: datetime | None = None  # the walk's own time
        self._crowds: tuple[Crowd, ...] = ()
        self._busy = False
        self._wanted: tuple[tuple[Crowd, ...], tzinfo, datetime] | None = None  # asked while busy

    def follow(self, crowds: Sequence[Crowd], tz: tzinfo, now: datetime) -> None:
        """Bring the people to ``now``: nobody if no crowd walks then; ignored while a step runs."""
        from tvo_core.crowds.live import crowds_open

        crowds = tuple(crowds)
        self._wanted = (crowds, tz, now)
        if self._busy:
            return  # asked again when the step in hand is done
        self._wanted = None
        if not crowds_open(crowds, now, tz):
            self._walk = self._at = None
            if self.people is not None:
                self.people = None
                self.post_message(self.Walked(None))
            return
        at = self._at
        following = at is not None and crowds == self._crowds and at - timedelta(seconds=1) <= now <= at + FRESH_AFTER
        self._busy = True
        self._step(crowds, tz, now, fresh=not following)

    @work(thread=True, exclusive=True, group="crowd")
    def _step(self, crowds: tuple[Crowd, ...], tz: tzinfo, now: datetime, fresh: bool) -> None:
        from tvo_core.crowds.live import people_walking
        from tvo_core.crowds.walkers import walking_site

        if fresh:
            site = walking_site(self.grid, crowds)  # worked out once, then kept
            self._walk, self._crowds = people_walking(self.grid, crowds, tz, now, site=site), crowds
        walk = self._walk
        assert walk is not None
        at, people = next(walk)
        while at < now:
            at, people = next(walk)
        self._at = at
        self.post_message(self.Walked(people.copy()))

    def on_crowd_walker_walked(self, message: Walked) -> None:
        self._busy = False
        self.people = message.people
        wanted, self._wanted = self._wanted, None
        if wanted is not None:  # the clock moved on while it walked (a key held, a jump)
            self.follow(*wanted)

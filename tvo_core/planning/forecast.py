"""The route over a span of time: its length for each stretch during which one set of closures applies.

Each distinct active set is answered once, however often it recurs in the span, and most are
answered without a search. A set whose closures (grown for the robot, and their neighbours, since
a diagonal step squeezes past a corner) miss a route already found for a smaller set has that
route's length: adding obstacles off a shortest route leaves it shortest. The route with no
closures is the first such reference; a set that does meet it is searched, and its route becomes
a reference for the sets that contain it. Exact, and tested against planning every set.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import datetime, tzinfo

import numpy as np

from ..errors import NoPathError
from ..schedules.closure import Closure
from ..schedules.timeline import timeline
from . import _compiled
from .footprint import closed_near, grown_window
from .planner import GuidedPlanner, Point
from .slow_zones import Pace, travel_time
from .with_closures import plan_with


@dataclass(frozen=True)
class Stretch:
    """``[start, end)`` with the closures ``active`` then, and the route's length (None: no
    route, with the closures to ``blocking``, as ``tvo plan`` would say)."""

    start: datetime
    end: datetime
    active: tuple[str, ...]
    length: float | None
    blocking: tuple[str, ...] = ()
    searched: bool = True  # False: answered from a route found before, without a search
    time_s: float | None = None  # seconds along it, when forecast for a robot's pace


@dataclass(frozen=True)
class _Answer:
    length: float | None
    blocking: tuple[str, ...]
    route: np.ndarray | None  # flat cell ids of the route found, when there is one
    time_s: float | None = None


_GUIDE_AFTER = 3  # searches planned afresh before the forecast builds its guide (:meth:`Forecaster._guided`)


class Forecaster:
    """The route from ``start`` to ``goal`` on ``base`` for any set of ``closures`` (ids),
    remembered per set; ``grow`` and ``pace`` as for :func:`.with_closures.plan_with`.

    A slow zone off a route leaves it the route of least time as a closure off it leaves it the
    shortest (it only makes other routes slower), so the same reuse holds for both."""

    def __init__(
        self,
        base: np.ndarray,
        closures: Sequence[Closure],
        start: Point,
        goal: Point,
        *,
        grow: float = 0.0,
        pace: Pace | None = None,
    ) -> None:
        self.base, self.start, self.goal, self.grow, self.pace = base, start, goal, grow, pace
        self.closures = {c.id: c for c in closures}
        self._answers: dict[frozenset[str], _Answer] = {}
        self._near: dict[str, tuple[slice, slice, np.ndarray]] = {}
        self._touches: dict[tuple[int, str], bool] = {}
        self._patches: dict[str, tuple[slice, slice, np.ndarray]] = {}
        # The base as uint8 (closures patched in for a search) and the search guided by it.
        self._guide: tuple[np.ndarray, GuidedPlanner] | None = None
        self.searches = 0

    def _window(self, cid: str) -> tuple[slice, slice, np.ndarray]:
        """The cells newly closed by ``cid`` (grown for the robot) and their neighbours, in the
        box that holds them."""
        if cid not in self._near:
            self._near[cid] = closed_near(self.base.shape, self.closures[cid].shape, self.grow, self.base)
        return self._near[cid]

    def _meets(self, found: _Answer, cid: str) -> bool:
        """Does closing ``cid`` touch the route of ``found``?"""
        assert found.route is not None
        key = (id(found), cid)
        if key not in self._touches:
            rows, cols, mask = self._window(cid)
            x0, y0 = cols.start, rows.start
            h, w = mask.shape
            xs, ys = found.route % self.base.shape[1] - x0, found.route // self.base.shape[1] - y0
            inside = (xs >= 0) & (xs < w) & (ys >= 0) & (ys < h)
            self._touches[key] = bool(mask[ys[inside], xs[inside]].any())
        return self._touches[key]

    def answer(self, active: Sequence[str]) -> _Answer:
        """The route's answer for ``active`` (``searches`` counts the sets that needed a search)."""
        ids = frozenset(active)
        if ids in self._answers:
            return self._answers[ids]
        if ids:
            self.answer(())  # the route with nothing closed is the first reference
            known = sorted((k for k in self._answers if k < ids), key=len, reverse=True)
            for k in known:
                found = self._answers[k]
                if found.route is None:
                    if found.length is None and not k:
                        self._answers[ids] = found  # no route even with nothing closed
                        return found
                    continue
                if not any(self._meets(found, cid) for cid in ids - k):
                    self._answers[ids] = found
                    return found
        self.searches += 1
        on = [self.closures[c] for c in sorted(ids)]
        # The guide costs one distance field: worth it only once several sets have needed a search.
        guided = ids and self.searches > _GUIDE_AFTER and not any(c.limit is not None for c in on)
        searched = self._guided(on) if guided else None
        if searched is None:
            try:
                path = plan_with(self.base, on, self.start, self.goal, grow=self.grow, pace=self.pace)
                searched = _Answer(path.length, (), self._flat(path.cells), path.time_s)
            except NoPathError as exc:
                searched = _Answer(None, tuple(exc.blocking), None)
        self._answers[ids] = searched
        return searched

    def _flat(self, cells: np.ndarray) -> np.ndarray:
        return np.asarray(cells[:, 1].astype(np.int64) * self.base.shape[1] + cells[:, 0])

    def _guided(self, on: list[Closure]) -> _Answer | None:
        """The route with ``on`` (keepouts) closed, searched by A* guided by the exact distance
        to the goal with nothing closed (:mod:`._guided`): the closures are patched into one
        working grid and taken out again. None when the search finds no route or an end is
        closed, so that :func:`.with_closures.plan_with` says why and names the closures."""
        if self._guide is None:
            work = np.ascontiguousarray(self.base, dtype=np.uint8)
            no_seeds = np.zeros((0, 2), np.int64)
            self._guide = work, GuidedPlanner(_compiled.kernel("distance_field")(work, *self.goal, no_seeds), self.goal)
        work, guided = self._guide
        patches = [self._patch(c) for c in on]
        try:
            for rows, cols, mask in patches:
                work[rows, cols] |= mask
            (sx, sy), (gx, gy) = self.start, self.goal
            if work[sy, sx] or work[gy, gx]:
                return None
            found = guided.plan(work, self.start)
        finally:
            for rows, cols, _ in patches:
                work[rows, cols] = self.base[rows, cols]
        if found is None:
            return None
        time_s = travel_time(found.cells, None, self.pace) if self.pace is not None else None
        return _Answer(found.length, (), self._flat(found.cells), time_s)

    def _patch(self, closure: Closure) -> tuple[slice, slice, np.ndarray]:
        """The cells ``closure`` closes (grown for the robot), in the box that holds them."""
        if closure.id not in self._patches:
            self._patches[closure.id] = grown_window(self.base.shape, closure.shape, self.grow)
        return self._patches[closure.id]

    def over(
        self, t0: datetime, t1: datetime, tz: tzinfo, *, stop: Callable[[], bool] = lambda: False
    ) -> list[Stretch] | None:
        """One :class:`Stretch` per segment of ``[t0, t1)``; sets met before are not searched
        again, so a window moved by an hour costs only its new sets. None when ``stop()`` says
        the answer is no longer wanted (checked between sets)."""
        out = []
        for segment in timeline(list(self.closures.values()), t0, t1, tz):
            if stop():
                return None
            before = self.searches  # the route with nothing closed may be searched on the way
            found = self.answer(segment.active)
            searched = self.searches > before
            out.append(
                Stretch(
                    segment.start, segment.end, segment.active, found.length, found.blocking, searched, found.time_s
                )
            )
        return out


def forecast(
    base: np.ndarray,
    closures: Sequence[Closure],
    start: Point,
    goal: Point,
    t0: datetime,
    t1: datetime,
    tz: tzinfo,
    *,
    grow: float = 0.0,
    pace: Pace | None = None,
) -> list[Stretch]:
    """The route from ``start`` to ``goal`` over ``[t0, t1)``, one :class:`Stretch` per segment;
    ``base``, ``grow`` and ``pace`` as for :func:`.with_closures.plan_with`."""
    stretches = Forecaster(base, closures, start, goal, grow=grow, pace=pace).over(t0, t1, tz)
    assert stretches is not None
    return stretches

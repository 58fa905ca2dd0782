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
from .footprint import closed_near
from .planner import Point
from .slow_zones import Pace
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
        try:
            path = plan_with(self.base, on, self.start, self.goal, grow=self.grow, pace=self.pace)
            w = self.base.shape[1]
            route = path.cells[:, 1].astype(np.int64) * w + path.cells[:, 0]
            found = _Answer(path.length, (), route, path.time_s)
        except NoPathError as exc:
            found = _Answer(None, tuple(exc.blocking), None)
        self._answers[ids] = found
        return found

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

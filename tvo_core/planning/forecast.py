"""The route over a span of time: its length for each stretch during which one set of closures applies.

Each distinct active set is answered once, however often it recurs in the span, and most are
answered without a search. A set whose closures (grown for the robot, and their neighbours, since
a diagonal step squeezes past a corner) miss a route already found for a smaller set has that
route's length: adding obstacles off a shortest route leaves it shortest. The route with no
closures is the first such reference. Otherwise the longest route of a smaller set is a floor
(closing more never shortens a route), and a route as long as the floor that the set leaves open
is shortest for it: any route found before, or the floor's own route mended around the new
closures by detours as short (:mod:`.detours`). Only then is the set searched
(:mod:`._guided`), and its route becomes a reference too. Exact, and tested against planning
every set.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import datetime, tzinfo

import numpy as np

from ..errors import NoPathError
from ..schedules.closure import Closure
from ..schedules.timeline import timeline
from . import _compiled, detours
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


_GUIDE_AFTER = 1  # searches planned afresh before the forecast builds its guide (:meth:`Forecaster._guided`)


@contextmanager
def _closed(work: np.ndarray, base: np.ndarray, patches: list[np.ndarray]) -> Iterator[None]:
    """``work`` with the cells of ``patches`` (flat ids) closed, put back as on ``base`` after."""
    cells = np.concatenate([np.zeros(0, np.int64), *patches])
    try:
        work.reshape(-1)[cells] = 1
        yield
    finally:
        work.reshape(-1)[cells] = base.reshape(-1)[cells]


def _cells_in(rows: slice, cols: slice, mask: np.ndarray, width: int) -> np.ndarray:
    """The cells ``mask`` marks in its box (``rows``, ``cols``) of a map ``width`` wide, as flat ids."""
    ys, xs = np.nonzero(mask)
    return np.asarray((ys + rows.start) * width + xs + cols.start, dtype=np.int64)


def _length_key(length: float) -> float:
    return round(length, 6)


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
        # Sets of closures are also bits (one per closure), for quick subset and overlap tests.
        self._bit = {cid: 1 << i for i, cid in enumerate(self.closures)}
        self._answers: dict[frozenset[str], _Answer] = {}
        self._known: list[tuple[frozenset[str], int]] = []  # the answered sets and their bits
        self._by_length: dict[float, list[tuple[frozenset[str], int]]] = {}  # those with a route, by its length
        self._near: dict[str, tuple[slice, slice, np.ndarray]] = {}
        self._windows: tuple[np.ndarray, np.ndarray] | None = None  # every window's cells, and whose
        self._met_by: dict[int, int] = {}  # id of an answer: the closures (bits) its route meets
        self._on_route = np.zeros(0, bool)  # a route's cells marked, one per cell, all False between uses
        self._patches: dict[str, np.ndarray] = {}
        # The base as uint8 (closures patched in for a search) and the search guided by it.
        self._guide: tuple[np.ndarray, GuidedPlanner] | None = None
        self.searches = 0
        self.mended = 0  # of those, the sets answered by a route found before, mended (:mod:`.detours`)

    def _window(self, cid: str) -> tuple[slice, slice, np.ndarray]:
        """The cells newly closed by ``cid`` (grown for the robot) and their neighbours, in the
        box that holds them."""
        if cid not in self._near:
            self._near[cid] = closed_near(self.base.shape, self.closures[cid].shape, self.grow, self.base)
        return self._near[cid]

    def _bits(self, ids: Iterable[str]) -> int:
        return sum(self._bit[c] for c in ids)

    def _met(self, found: _Answer) -> int:
        """The closures (bits) whose windows (:meth:`_window`) the route of ``found`` passes:
        those whose closing may lengthen it."""
        assert found.route is not None
        if id(found) not in self._met_by:
            if self._windows is None:
                flat = []
                for cid in self.closures:
                    flat.append(_cells_in(*self._window(cid), self.base.shape[1]))
                owner = np.repeat(np.arange(len(flat)), [len(f) for f in flat])
                self._windows = np.concatenate([np.zeros(0, np.int64), *flat]), owner
                self._on_route = np.zeros(self.base.size, bool)
            cells, owner = self._windows
            self._on_route[found.route] = True
            hit = owner[self._on_route[cells]]
            self._on_route[found.route] = False
            self._met_by[id(found)] = sum(1 << int(i) for i in np.unique(hit))
        return self._met_by[id(found)]

    def answer(self, active: Sequence[str]) -> _Answer:
        """The route's answer for ``active`` (``searches`` counts the sets that no route found
        before answered: each searched, or mended, of which ``mended`` counts)."""
        ids = frozenset(active)
        if ids in self._answers:
            return self._answers[ids]
        floor = None
        if ids:
            self.answer(())  # the route with nothing closed is the first reference
            reused, floor = self._reused(ids)
            if reused is not None:
                self._remember(ids, reused)
                return reused
        self.searches += 1
        on = [self.closures[c] for c in sorted(ids)]
        # The guide costs one distance field: worth it once a second set needs a search.
        guided = ids and self.searches > _GUIDE_AFTER and not any(c.limit is not None for c in on)
        searched = self._guided(on, floor) if guided else None
        if searched is None:
            try:
                path = plan_with(self.base, on, self.start, self.goal, grow=self.grow, pace=self.pace)
                searched = _Answer(path.length, (), self._flat(path.cells), path.time_s)
            except NoPathError as exc:
                searched = _Answer(None, tuple(exc.blocking), None)
        self._remember(ids, searched)
        return searched

    def _remember(self, ids: frozenset[str], found: _Answer) -> None:
        self._answers[ids] = found
        self._known.append((ids, self._bits(ids)))
        if found.route is not None and found.length is not None:
            self._by_length.setdefault(_length_key(found.length), []).append(self._known[-1])

    def _reused(self, ids: frozenset[str]) -> tuple[_Answer | None, frozenset[str] | None]:
        """A route found before that is shortest for ``ids`` too, or None; and the smaller set
        with the longest route (its length a floor: closing more never shortens a route), when
        lengths decide. A route of a set ``k`` stays open with ``ids`` closed when it meets
        none of the closures ``ids`` adds to ``k``."""
        bits = self._bits(ids)
        known = sorted(((k, b) for k, b in self._known if b & ~bits == 0 and b != bits), key=lambda kb: -len(kb[0]))
        for k, b in known:
            found = self._answers[k]
            if found.route is None:
                if found.length is None and not k:
                    return found, None  # no route even with nothing closed
                continue
            if not self._met(found) & bits & ~b:
                return found, None
        if self.pace is not None or any(self.closures[c].limit is not None for c in ids):
            return None, None  # the route of least time: a length is no floor for it
        routed = [k for k, _ in known if self._answers[k].route is not None]
        if not routed:
            return None, None
        below = max(routed, key=lambda k: self._answers[k].length or 0.0)
        floor = self._answers[below].length
        assert floor is not None  # a route has a length
        # Any route as short as the floor that the closures of ``ids`` leave open is shortest.
        for k, b in self._by_length.get(_length_key(floor), ()):
            found = self._answers[k]
            if found.length is not None and abs(found.length - floor) <= 1e-9 and not self._met(found) & bits & ~b:
                return found, below
        return None, below

    def _flat(self, cells: np.ndarray) -> np.ndarray:
        return np.asarray(cells[:, 1].astype(np.int64) * self.base.shape[1] + cells[:, 0])

    def _guided(self, on: list[Closure], floor: frozenset[str] | None = None) -> _Answer | None:
        """The route with ``on`` (keepouts) closed: the route of ``floor`` (a smaller set) mended
        by detours that add nothing, when there are such (:mod:`.detours`), or else searched by
        A* guided by the exact distance to the goal with nothing closed (:mod:`._guided`). The
        closures are patched into one working grid and taken out again. None when the search
        finds no route or an end is closed, so that :func:`.with_closures.plan_with` says why and
        names the closures."""
        if self._guide is None:
            work = np.ascontiguousarray(self.base, dtype=np.uint8)
            no_seeds = np.zeros((0, 2), np.int64)
            self._guide = work, GuidedPlanner(_compiled.kernel("distance_field")(work, *self.goal, no_seeds), self.goal)
        work, guided = self._guide
        known = self._answers[floor] if floor is not None else None
        with _closed(work, self.base, [self._patch(c) for c in on]):
            (sx, sy), (gx, gy) = self.start, self.goal
            if work[sy, sx] or work[gy, gx]:
                return None
            if floor is not None and known is not None and known.route is not None:
                cuts = [self._window(c.id) for c in on if c.id not in floor]
                w = self.base.shape[1]
                mended = detours.mended(work, np.stack([known.route % w, known.route // w], axis=1), cuts)
                if mended is not None:  # each detour as long as its stretch: the floor's length
                    self.mended += 1
                    return _Answer(known.length, (), self._flat(mended))
            found = guided.plan(work, self.start)
        if found is None:
            return None
        time_s = travel_time(found.cells, None, self.pace) if self.pace is not None else None
        return _Answer(found.length, (), self._flat(found.cells), time_s)

    def _patch(self, closure: Closure) -> np.ndarray:
        """The cells ``closure`` closes (grown for the robot), as flat ids."""
        if closure.id not in self._patches:
            window = grown_window(self.base.shape, closure.shape, self.grow)
            self._patches[closure.id] = _cells_in(*window, self.base.shape[1])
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

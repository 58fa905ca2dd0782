"""The engine: which closures apply at an instant, the robot's map then, and when that changes.

The effective blocked grid at time t is the base map's blocked cells plus the rects of the
closures active at t. The base is never written to: lifting a closure cannot erase a wall under
it (the paper's removal step sets the cells back to free, which would), and lifting one of two
overlapping closures keeps the cells the other covers, because each grid is built afresh.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, timedelta, tzinfo
from typing import Callable, Iterable, Sequence

import numpy as np

from .errors import NoPathError
from .planner import Path, Point, check_endpoint, plan
from .schedule import Closure
from .timeparse import UTC


def active(closures: Iterable[Closure], at: datetime, tz: tzinfo) -> tuple[Closure, ...]:
    """The closures that apply at ``at``, in file order."""
    return tuple(c for c in closures if c.active_at(at, tz))


def effective_blocked(base: np.ndarray, closures: Iterable[Closure]) -> np.ndarray:
    """A new grid: ``base`` plus every rect in ``closures`` (clipped to the map)."""
    grid = base.copy()
    h, w = grid.shape
    for closure in closures:
        rect = closure.rect.clipped(w, h)
        if not rect.is_empty():
            grid[rect.slices()] = True
    return grid


def closure_mask(shape: tuple[int, int], closures: Iterable[Closure]) -> np.ndarray:
    """Just the closure cells (a Nav2 keepout mask)."""
    return effective_blocked(np.zeros(shape, dtype=bool), closures)


@dataclass(frozen=True)
class Segment:
    """A stretch of time ``[start, end)`` during which the same closures apply."""

    start: datetime
    end: datetime
    active: tuple[str, ...]


def timeline(closures: Sequence[Closure], t0: datetime, t1: datetime, tz: tzinfo) -> list[Segment]:
    """Contiguous segments covering ``[t0, t1)``, each with the ids active throughout it."""
    t0, t1 = t0.astimezone(UTC), t1.astimezone(UTC)
    if t1 <= t0:
        return []
    events: dict[datetime, list[tuple[int, int]]] = {}
    for index, closure in enumerate(closures):
        for start, end in closure.occurrences(t0, t1, tz):
            events.setdefault(start, []).append((index, +1))
            events.setdefault(end, []).append((index, -1))
    counts = [0] * len(closures)
    boundaries = sorted(set(events) | {t0, t1})
    segments: list[Segment] = []
    for left, right in zip(boundaries[:-1], boundaries[1:]):
        for index, delta in events.get(left, ()):
            counts[index] += delta
        ids = tuple(c.id for i, c in enumerate(closures) if counts[i] > 0)
        if segments and segments[-1].active == ids:
            segments[-1] = Segment(segments[-1].start, right, ids)
        else:
            segments.append(Segment(left, right, ids))
    return segments


#: How far ahead ``next_change`` looks before saying nothing will change (a leap-day cron
#: changes once in four years, so look a little further).
HORIZON = timedelta(days=366 * 8 + 2)


def next_change(closures: Sequence[Closure], after: datetime, tz: tzinfo,
                horizon: timedelta = HORIZON) -> datetime | None:
    """The first instant after ``after`` at which the set of active closures changes."""
    after = after.astimezone(UTC)
    span = timedelta(days=1)
    while True:
        span = min(span, horizon)
        segments = timeline(closures, after, after + span, tz)
        if len(segments) > 1:
            return segments[0].end
        if span >= horizon:
            return None
        span *= 8


@dataclass(frozen=True)
class TimedPlan:
    """A path planned at an instant, with the closures that applied."""

    path: Path
    active: tuple[str, ...]
    at: datetime


def _inside(closures: Iterable[Closure], point: Point) -> list[Closure]:
    return [c for c in closures if c.rect.contains(*point)]


def to_blame(active_set: Sequence[Closure], opens: Callable[[list[Closure]], bool]) -> list[str]:
    """The ids of the closures whose lifting alone would let ``opens`` (given the closures that
    stay) find a way again."""
    return [c.id for c in active_set if opens([o for o in active_set if o is not c])]


def connects(blocked: np.ndarray, start: Point, goal: Point) -> bool:
    try:
        plan(blocked, start, goal)
    except NoPathError:
        return False
    return True


def plan_with(base: np.ndarray, now_active: Sequence[Closure], start: Point, goal: Point) -> Path:
    """Plan on ``base`` with ``now_active`` closed; errors name the closures in the way."""
    check_endpoint(base, start, "start")
    check_endpoint(base, goal, "goal")
    for which, point in (("start", start), ("goal", goal)):
        covering = _inside(now_active, point)
        if covering:
            names = ", ".join(f"'{c.id}' ({c.title})" if c.label else f"'{c.id}'" for c in covering)
            raise NoPathError(
                f"{which} ({point[0]}, {point[1]}) is inside active closure {names}",
                blocking=tuple(c.id for c in covering),
            )
    try:
        return plan(effective_blocked(base, now_active), start, goal)
    except NoPathError as exc:
        if not now_active or not connects(base, start, goal):
            raise exc from None  # the map itself has no path; closures are not to blame
        culprits = to_blame(now_active, lambda others: connects(effective_blocked(base, others), start, goal))
        if culprits:
            names = ", ".join(f"'{c}'" for c in culprits)
            hint = f"lifting {'closure' if len(culprits) == 1 else 'any one of closures'} {names} would restore one"
        else:
            culprits = [c.id for c in now_active]
            hint = "only lifting several of the active closures together would restore one"
        raise NoPathError(f"no path from {start} to {goal} while closures are active: {hint}",
                          blocking=tuple(culprits)) from None


def plan_at(base: np.ndarray, closures: Sequence[Closure], at: datetime, start: Point, goal: Point,
            tz: tzinfo) -> TimedPlan:
    """Plan on the map as it is at ``at``; errors name the closures that are in the way."""
    now_active = active(closures, at, tz)
    return TimedPlan(plan_with(base, now_active, start, goal), tuple(c.id for c in now_active), at)

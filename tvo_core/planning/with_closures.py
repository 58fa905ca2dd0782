"""Planning on a schedule: the route at an instant, and which closures to blame when there is none."""

from __future__ import annotations

from dataclasses import dataclass, replace
from datetime import datetime, tzinfo
from typing import Callable, Iterable, Sequence

import numpy as np

from ..errors import NoPathError
from ..schedules.closure import Closure
from ..schedules.timeline import active
from .footprint import blocks, grown_mask
from .planner import Path, Point, check_endpoint, plan
from .slow_zones import Pace, plan_timed, speed_field, travel_time


@dataclass(frozen=True)
class TimedPlan:
    """A path planned at an instant, with the closures that applied."""

    path: Path
    active: tuple[str, ...]
    at: datetime


def _inside(closures: Iterable[Closure], point: Point, grow: float) -> list[Closure]:
    return [c for c in closures if blocks(c.shape, point, grow)]


def closed(base: np.ndarray, closures: Sequence[Closure], grow: float = 0.0) -> np.ndarray:
    """``base`` with ``closures`` closed, each grown by ``grow`` cells (the robot's radius): the
    robot's map at an instant, built afresh (``base`` itself when nothing is closed).

    ``base`` is never written to: lifting a closure cannot erase a wall under it (the paper's
    removal step sets the cells back to free, which would), and lifting one of two overlapping
    closures keeps the cells the other covers, because each grid is built anew. Slow zones close
    nothing (:mod:`.slow_zones`)."""
    shapes = [c.shape for c in closures if c.is_keepout]
    if not shapes:
        return base
    return np.asarray(base | grown_mask(base.shape, shapes, grow))


def keepouts(closures: Iterable[Closure]) -> list[Closure]:
    """The closures that close their cells (not slow zones)."""
    return [c for c in closures if c.is_keepout]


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


def plan_with(
    base: np.ndarray,
    now_active: Sequence[Closure],
    start: Point,
    goal: Point,
    *,
    grow: float = 0.0,
    pace: Pace | None = None,
) -> Path:
    """Plan on ``base`` with ``now_active`` closed; errors name the closures in the way.

    ``base`` is the map already inflated for the robot; ``grow`` (cells) grows the closures by the
    same radius, by the same rule (:mod:`.footprint`), so the robot's disc stays out of them too.
    With a ``pace`` the path's time is worked out, and active slow zones make it the route of
    least time (:mod:`.slow_zones`); without one they are ignored."""
    zones = [c for c in now_active if not c.is_keepout]
    now_active = keepouts(now_active)
    check_endpoint(base, start, "start")
    check_endpoint(base, goal, "goal")
    for which, point in (("start", start), ("goal", goal)):
        covering = _inside(now_active, point, grow)
        if covering:
            names = ", ".join(f"'{c.id}' ({c.title})" if c.label else f"'{c.id}'" for c in covering)
            where = "inside" if any(c.shape.contains(*point) for c in covering) else "too close to"
            raise NoPathError(
                f"{which} ({point[0]}, {point[1]}) is {where} active closure {names}",
                blocking=tuple(c.id for c in covering),
            )
    try:
        blocked = closed(base, now_active, grow)
        speeds = speed_field(base.shape, zones, grow, pace.top_speed) if pace is not None else None
        if pace is None:
            return plan(blocked, start, goal)
        if speeds is None:
            path = plan(blocked, start, goal)
            return replace(path, time_s=travel_time(path.cells, None, pace))
        return plan_timed(blocked, speeds, start, goal, pace)
    except NoPathError as exc:
        if not now_active or not connects(base, start, goal):
            raise exc from None  # the map itself has no path; closures are not to blame
        culprits = to_blame(now_active, lambda others: connects(closed(base, others, grow), start, goal))
        if culprits:
            names = ", ".join(f"'{c}'" for c in culprits)
            hint = f"lifting {'closure' if len(culprits) == 1 else 'any one of closures'} {names} would restore one"
        else:
            culprits = [c.id for c in now_active]
            hint = "only lifting several of the active closures together would restore one"
        raise NoPathError(
            f"no path from {start} to {goal} while closures are active: {hint}", blocking=tuple(culprits)
        ) from None


def plan_at(
    base: np.ndarray,
    closures: Sequence[Closure],
    at: datetime,
    start: Point,
    goal: Point,
    tz: tzinfo,
    *,
    grow: float = 0.0,
    pace: Pace | None = None,
) -> TimedPlan:
    """Plan on the map as it is at ``at``; errors name the closures that are in the way."""
    now_active = active(closures, at, tz)
    path = plan_with(base, now_active, start, goal, grow=grow, pace=pace)
    return TimedPlan(path, tuple(c.id for c in now_active), at)

"""Planning on a schedule: the route at an instant, and which closures to blame when there is none."""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, tzinfo
from typing import Callable, Iterable, Sequence

import numpy as np

from ..errors import NoPathError
from ..schedules.closure import Closure
from ..schedules.merge import effective_blocked
from ..schedules.timeline import active
from .planner import Path, Point, check_endpoint, plan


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
        raise NoPathError(
            f"no path from {start} to {goal} while closures are active: {hint}", blocking=tuple(culprits)
        ) from None


def plan_at(
    base: np.ndarray, closures: Sequence[Closure], at: datetime, start: Point, goal: Point, tz: tzinfo
) -> TimedPlan:
    """Plan on the map as it is at ``at``; errors name the closures that are in the way."""
    now_active = active(closures, at, tz)
    return TimedPlan(plan_with(base, now_active, start, goal), tuple(c.id for c in now_active), at)

"""The route over a span of time: its length for each stretch during which one set of closures applies.

Each distinct active set is planned once, however often it recurs in the span.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from datetime import datetime, tzinfo

import numpy as np

from ..errors import NoPathError
from ..schedules.closure import Closure
from ..schedules.timeline import timeline
from .planner import Point, plan
from .with_closures import closed


@dataclass(frozen=True)
class Stretch:
    """``[start, end)`` with the closures ``active`` then, and the route's length (None: no route)."""

    start: datetime
    end: datetime
    active: tuple[str, ...]
    length: float | None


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
) -> list[Stretch]:
    """The route from ``start`` to ``goal`` over ``[t0, t1)``, one :class:`Stretch` per segment;
    ``base`` and ``grow`` as for :func:`.with_closures.plan_with`."""
    lengths: dict[tuple[str, ...], float | None] = {}
    out = []
    for segment in timeline(closures, t0, t1, tz):
        if segment.active not in lengths:
            now_on = set(segment.active)
            on = [c for c in closures if c.id in now_on]
            try:
                lengths[segment.active] = plan(closed(base, on, grow), start, goal).length
            except NoPathError:
                lengths[segment.active] = None
        out.append(Stretch(segment.start, segment.end, segment.active, lengths[segment.active]))
    return out

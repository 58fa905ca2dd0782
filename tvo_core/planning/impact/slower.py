"""What slow zones cost the site's routes: for each pair of places, the route's time through the
active zones against the time of the shortest route at the top speed (with the same closures).

A pair whose shortest route meets no zone (its cells, grown for the body) keeps its time: driving
it at the top speed is the least time there is, so only the pairs whose route meets a zone are
searched again, by the route of least time (:mod:`..slow_zones`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ...errors import NoPathError
from ...schedules.closure import Closure
from ..planner import Point
from ..slow_zones import Pace, speed_field
from ..with_closures import keepouts, plan_with


@dataclass(frozen=True)
class SlowerPair:
    """The route from ``a`` to ``b``: ``base_s`` at the top speed (its shortest route), ``time_s``
    through the slow zones (the route of least time, which may go round them)."""

    a: str
    b: str
    base_s: float
    time_s: float


def slower_pairs(
    base: np.ndarray,
    places: dict[str, Point],
    pairs: Sequence[tuple[str, str]],
    active: Sequence[Closure],
    *,
    grow: float,
    pace: Pace,
) -> list[SlowerPair]:
    """The pairs that the slow zones among ``active`` make slower (keepouts among it closed for both
    times), in the order of ``pairs``."""
    zones = [c for c in active if c.limit is not None]
    speeds = speed_field(base.shape, zones, grow, pace.top_speed)
    if speeds is None:
        return []
    closed = keepouts(active)
    out = []
    for a, b in pairs:
        try:
            shortest = plan_with(base, closed, places[a], places[b], grow=grow, pace=pace)
        except NoPathError:
            continue  # no route at all: the impact's own findings say so
        cells = shortest.cells
        if not (speeds[cells[:, 1], cells[:, 0]] < pace.top_speed).any():
            continue
        quickest = plan_with(base, list(active), places[a], places[b], grow=grow, pace=pace)
        assert shortest.time_s is not None and quickest.time_s is not None
        if quickest.time_s > shortest.time_s + 1e-9:
            out.append(SlowerPair(a, b, shortest.time_s, quickest.time_s))
    return out

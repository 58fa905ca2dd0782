"""The way out of closures a robot stands in: one distance field on the compiled kernels.

The field runs over the cells the body may take (``walls`` blocks), from the robot's cell through
the closures; the cells outside every closure are its exits, settled but never stepped on from
(the kernel's ``STOP`` bit), so each exit's distance is that of a way that stays inside until it
leaves, and the search covers the closures, not the map. Of the exits within ``slack`` cells of
the nearest, the nearest in each of ``sectors`` directions is weighed: twice its way out plus
the way on to the goal, so the robot does not back out of a closure it could cross towards the
goal almost as quickly.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import NoPathError
from . import _compiled
from ._field_state import STOP
from .planner import Planner, Point, pad

#: A way out counts this many times its length against the way on from its exit.
ESCAPE_WEIGHT = 2.0


def escape_route(
    walls: np.ndarray, closed: np.ndarray, cell: Point, goal: Point, *, slack: float, sectors: int
) -> list[Point]:
    """The cells from ``cell`` (inside ``closed``: walls or closures) to the chosen exit (a cell
    free in ``closed``); [] when no exit can be reached."""
    h, w = walls.shape
    pw = w + 2
    exits = ~closed & ~walls
    state = pad(walls).ravel()  # the field's state: WALL is the planner's padding (see _field_state)
    state[np.pad(exits, 1).ravel()] |= STOP
    dist = np.full(state.size, np.inf)
    x0, y0 = cell
    _compiled.kernel("settle")(state, dist, pw, (y0 + 1) * pw + x0 + 1, 0)
    field = dist.reshape(h + 2, pw)[1 : h + 1, 1 : w + 1]
    reached = exits & np.isfinite(field)
    if not reached.any():
        return []
    ys, xs = np.nonzero(reached)
    ds = field[ys, xs]
    near = ds <= ds.min() + slack
    ys, xs, ds = ys[near], xs[near], ds[near]
    order = np.lexsort((ys, xs, ds))  # nearest first; then by x, then y
    by_direction: dict[int, tuple[float, Point]] = {}
    for i in order.tolist():
        ex, ey = int(xs[i]), int(ys[i])
        sector = int((math.atan2(ey - y0, ex - x0) + math.pi) / (2 * math.pi) * sectors)
        by_direction.setdefault(sector % sectors, (float(ds[i]), (ex, ey)))
    planner = Planner(closed)
    best: tuple[float, Point] | None = None
    for d, exit_cell in sorted(by_direction.values()):
        try:
            onward = planner.plan(exit_cell, goal).length
        except NoPathError:
            continue
        cost = ESCAPE_WEIGHT * d + onward
        if best is None or cost < best[0]:
            best = (cost, exit_cell)
    first = int(order[0])
    tx, ty = best[1] if best is not None else (int(xs[first]), int(ys[first]))
    # Back from the exit to the robot over the inside only: no other exit on the way.
    inside = np.where(exits, np.inf, field)
    inside[ty, tx] = field[ty, tx]
    route = _compiled.kernel("descend")(inside, np.ascontiguousarray(walls, dtype=np.uint8), tx, ty)
    return [(int(c % w), int(c // w)) for c in route[::-1].tolist()]

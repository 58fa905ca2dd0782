"""Closures that do not seal what they seem to: a gap beside the box that the route slips through.

An operator boxes a corridor "from wall to wall", but on a real map the box stops a pixel or
two short of a wall, and the robot fits through. For each side of a closure (north is up on the
map as drawn) this looks outward, column by column (or row by row), for the wall within
``reach``; the free cells between the box and that wall are the gap. A gap matters when the
route passes through it. Sealing the gap means stretching that side of the box to the wall.
Rects only: a polygon is drawn vertex by vertex to fit its passage, so its sides are not guesses.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..maps.geometry import Rect
from ..maps.polygon import Shape
from ..schedules.closure import Closure

#: How far beyond a closure to look for the wall it was meant to reach (metres).
REACH_M = 2.0


@dataclass(frozen=True)
class Gap:
    closure: str
    side: str  # north, south, west, east (as drawn: north is up)
    width_m: float
    sealed: Rect  # the closure's rect stretched to the wall on that side

    def __str__(self) -> str:
        return f"closure '{self.closure}' leaves a {self.width_m:.2f} m gap at its {self.side} end; the route passes through it"


Window = tuple[int, int, np.ndarray]  # x0, y0 and a mask of the cells from there


def _side(walls: np.ndarray, rect: Rect, side: str, reach: int) -> tuple[Window, int, Rect] | None:
    """(the gap's cells as a window, widest free run in cells, the sealed rect), or None when no wall
    lies within ``reach`` all along that side (open space: nothing there to seal against)."""
    h, w = walls.shape
    # Turn every side into "north": look at rows above the rect, columns x1..x2.
    if side == "north":
        band = walls[max(0, rect.y1 - reach) : rect.y1, rect.x1 : rect.x2][::-1]
    elif side == "south":
        band = walls[rect.y2 : min(h, rect.y2 + reach), rect.x1 : rect.x2]
    elif side == "west":
        band = walls[rect.y1 : rect.y2, max(0, rect.x1 - reach) : rect.x1].T[::-1]
    else:
        band = walls[rect.y1 : rect.y2, rect.x2 : min(w, rect.x2 + reach)].T
    if band.size == 0:
        return None
    hit = band.any(axis=0)
    if not hit.all():
        return None
    runs = np.argmax(band, axis=0)  # free cells between the rect and the wall, per column
    if runs.max() == 0:
        return None
    steps = np.arange(band.shape[0])[:, None]
    gap = steps < runs[None, :]  # in "band" coordinates
    # Stretched by the deepest run, the box meets the wall in every column (overlapping a wall
    # where it is nearer is harmless: the wall is there anyway). The gap's cells are kept as a
    # window of the map (its top-left corner and a mask), never as a map-sized array.
    deepest = int(runs.max())
    depth = band.shape[0]
    if side == "north":
        window = (rect.x1, rect.y1 - depth, gap[::-1])
        sealed = replace(rect, y1=rect.y1 - deepest)
    elif side == "south":
        window = (rect.x1, rect.y2, gap)
        sealed = replace(rect, y2=rect.y2 + deepest)
    elif side == "west":
        window = (rect.x1 - depth, rect.y1, gap[::-1].T)
        sealed = replace(rect, x1=rect.x1 - deepest)
    else:
        window = (rect.x2, rect.y1, gap.T)
        sealed = replace(rect, x2=rect.x2 + deepest)
    return window, deepest, sealed


def gaps_used(
    walls: np.ndarray,
    closures: list[Closure] | tuple[Closure, ...],
    path: np.ndarray,
    resolution: float,
    *,
    reach_m: float = REACH_M,
) -> list[Gap]:
    """The gaps beside ``closures`` that ``path`` ((N, 2) cells [x, y]) passes through."""
    reach = max(1, int(round(reach_m / resolution)))
    out: list[Gap] = []
    if not len(path):
        return out
    px, py = path[:, 0], path[:, 1]
    for closure in closures:
        r = closure.shape
        if not isinstance(r, Rect):
            continue  # a polygon is drawn to fit its passage: its sides are not read as a rect's
        if not ((px >= r.x1 - reach) & (px < r.x2 + reach) & (py >= r.y1 - reach) & (py < r.y2 + reach)).any():
            continue  # the route does not come near this closure
        for side in ("north", "south", "west", "east"):
            found = _side(walls, r, side, reach)
            if found is None:
                continue
            (x0, y0, mask), deepest, sealed = found
            h, w = mask.shape
            near = (px >= x0) & (px < x0 + w) & (py >= y0) & (py < y0 + h)
            if near.any() and mask[py[near] - y0, px[near] - x0].any():
                out.append(Gap(closure.id, side, deepest * resolution, sealed))
    return out


def seal(walls: np.ndarray, closure: Closure, resolution: float, *, reach_m: float = REACH_M) -> Shape:
    """``closure``'s rect stretched to the walls on every side that has a gap within reach."""
    reach = max(1, int(round(reach_m / resolution)))
    rect = closure.shape
    if not isinstance(rect, Rect):
        return rect
    for side in ("north", "south", "west", "east"):
        found = _side(walls, rect, side, reach)
        if found is not None:
            rect = found[2]
    return rect

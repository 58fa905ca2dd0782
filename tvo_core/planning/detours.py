"""A shortest route mended where new closures cut it, by detours as short as what they replace.

A grid has many shortest routes, so a small closure that cuts one often leaves a way around it
as short, found by a search in a small box. When every cut stretch has such a way, the mended
route is as long as the old one; and since closing more never shortens a route, it is then
shortest for the larger set too: the forecast needs no search over the whole map
(:mod:`.forecast`, most sets of a day on which closures cut the route).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from . import _compiled
from .planner import path_length

MARGIN = 12  # cells of route kept on each side of a closure, and of box around the detour


def mended(work: np.ndarray, route: np.ndarray, cuts: Sequence[tuple[slice, slice, np.ndarray]]) -> np.ndarray | None:
    """``route`` (cells, x y) on ``work`` (the grid with the new closures in, nonzero blocked),
    each stretch that meets a window of ``cuts`` (rows, columns, mask: the cells a closure may
    affect) replaced by the shortest way between the route's cells ``MARGIN`` before and after;
    None unless every such way is as short as the stretch it replaces (or nothing is cut)."""
    margin = MARGIN
    near = np.zeros(len(route), bool)
    for rows, cols, mask in cuts:
        h, w = mask.shape
        lx, ly = route[:, 0] - cols.start, route[:, 1] - rows.start
        inside = (lx >= 0) & (lx < w) & (ly >= 0) & (ly < h)
        near[inside] |= mask[ly[inside], lx[inside]]
    hits = np.flatnonzero(near)
    if not len(hits):
        return None
    breaks = np.flatnonzero(np.diff(hits) > 2 * margin)  # stretches this far apart are mended apart
    pieces, done = [], 0
    for first, last in zip(np.r_[hits[0], hits[breaks + 1]], np.r_[hits[breaks], hits[-1]]):
        a, b = max(int(first) - margin, done), min(int(last) + margin, len(route) - 1)
        way = _as_short(work, route[a : b + 1], margin)
        if way is None:
            return None
        pieces += [route[done:a], way]
        done = b + 1
    return np.concatenate([*pieces, route[done:]])


def _as_short(work: np.ndarray, stretch: np.ndarray, margin: int) -> np.ndarray | None:
    """The shortest way on ``work`` between the ends of ``stretch`` within ``margin`` cells of
    its box, when it is no longer than the stretch: distances from its end over the box, settled
    as far as its start, and a descent along them (two compiled calls, no planner to build)."""
    h, w = work.shape
    x0, y0 = max(int(stretch[:, 0].min()) - margin, 0), max(int(stretch[:, 1].min()) - margin, 0)
    x1, y1 = min(int(stretch[:, 0].max()) + margin + 1, w), min(int(stretch[:, 1].max()) + margin + 1, h)
    box = np.ascontiguousarray(work[y0:y1, x0:x1], dtype=np.uint8)
    (sx, sy), (gx, gy) = (int(v) for v in stretch[0] - (x0, y0)), (int(v) for v in stretch[-1] - (x0, y0))
    if box[sy, sx] or box[gy, gx]:
        return None
    to_end = _compiled.kernel("distance_field")(box, gx, gy, np.array([[sx, sy]], np.int64))
    if not to_end[sy, sx] <= path_length(stretch) + 1e-9:  # longer, or no way at all (inf)
        return None
    way = _compiled.kernel("descend")(to_end, box, sx, sy)
    return np.stack([way % box.shape[1] + x0, way // box.shape[1] + y0], axis=1) if len(way) else None

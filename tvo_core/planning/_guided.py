"""A* guided by an exact distance field to the goal, compiled by numba and runnable as plain Python.

The heuristic is the distance to the goal on a grid with *fewer* obstacles (the map with nothing
closed): never more than the distance left with closures added, and consistent, so the search is
exact. Where the closures leave the old route, the search follows it almost without a detour
from the field; only where they cut it does it spread, and only as far as the detour needs. The
forecast asks this for every set of closures that meets its route (:mod:`..forecast`). Cells the
field never reached (``inf``) cannot reach the goal and are never opened.

The open list is a ring of buckets by f, not a binary heap: with a consistent heuristic every
open entry lies within ``2 * sqrt(2)`` above the lowest (one step raises f by at most twice its
cost), so a ring spanning more than that holds them all, and taking or adding an entry costs no
sift through ``log n`` levels. Where the closures cut the route, most entries are superseded ones
that a heap pays a full sift to throw away (the forecast's hard day: 3.5 times faster, see
docs/performance.md). Within a bucket the order is last in, first out, so f may be out of order
by a bucket's width: a cell reached again more cheaply is opened again, and the search ends only
when no open entry can beat the goal's cost. Exact whatever the width and the ring's size (an
entry beyond the ring's reach is only taken early); the width decides how often a cell is opened
twice.

Once the goal is reached at cost g, an entry must come under g by more than the floating-point
noise in f to be worth taking: a grid's route lengths are a + b * sqrt(2) (whole a, b), and two
that differ differ by at least 1 / (2 g + 1) (as |a*a - 2*b*b| >= 1), far more than the noise on
any map that fits in memory. So entries within a quarter of that are ties, not searched: on the
forecast's hard day a quarter of a search's cells were such ties, their f a rounding below g.
"""

from __future__ import annotations

import numpy as np

from ..jit_cache import njit
from ._astar import _DX, _DY, FOUND, HEAP_FULL, NOT_FOUND, SQRT2, can_step

_PER_UNIT = 512.0  # buckets per unit of f
_RING = 2048  # buckets in the ring: 4 units of f, more than the 2 * sqrt(2) the entries span


@njit(cache=True, nogil=True, error_model="numpy")
def guided_astar(blocked, to_goal, sx, sy, gx, gy, parent, g_cost, state, entry_f, entry_g, entry_cell, entry_next):
    """Search ``blocked`` (uint8, H x W) from (sx, sy) to (gx, gy) with ``to_goal`` (float64,
    H x W) as the heuristic; fills ``parent`` and returns (status, expanded) as :func:`._astar.astar`
    (``HEAP_FULL``: more open entries at once than the ``entry_*`` arrays hold).

    The caller owns the working memory and keeps it from one search to the next: ``parent`` and
    ``g_cost`` (float64) one per cell, ``state`` (uint8) one per cell and all zero, left all
    zero again; the open entries' f, g, cell and next-in-bucket, arrays of one length."""
    w = blocked.shape[1]
    start = sy * w + sx
    g_cost[start] = 0.0
    state[start] = 1
    parent[start] = -1
    entries = (entry_f, entry_g, entry_cell, entry_next)
    found = _search(blocked, to_goal, start, gy * w + gx, parent, g_cost, state, entries, w)
    state[:] = 0
    return found


@njit(cache=True, nogil=True, error_model="numpy")
def _search(blocked, to_goal, start, goal, parent, g_cost, state, entries, w):
    entry_f, entry_g, entry_cell, entry_next = entries
    f0 = to_goal[start // w, start % w]
    if not np.isfinite(f0):  # the start cannot reach the goal even with nothing closed
        return NOT_FOUND, 0
    ring = np.full(_RING, -1, np.int64)  # each bucket's last entry; -1 empty
    entry_f[0], entry_g[0], entry_cell[0], entry_next[0] = f0, 0.0, start, -1
    ring[0] = 0
    used, free, live = 1, -1, 1  # entries ever taken, the chain of freed ones, entries open
    bucket = 0  # the bucket being taken from, counted from f0 (not wrapped)
    beat = np.inf  # what a route must come under to be shorter than the goal's, once reached
    expanded = 0
    while live > 0:
        e = ring[bucket % _RING]
        if e < 0:
            bucket += 1
            if f0 + bucket / _PER_UNIT >= beat:  # nothing left could beat the goal's cost
                break
            continue
        ring[bucket % _RING] = entry_next[e]
        entry_next[e] = free
        free = e
        live -= 1
        node, g = entry_cell[e], entry_g[e]
        if entry_f[e] >= beat or state[node] == 2 or g != g_cost[node]:
            continue  # cannot beat the goal, or done, or superseded by a cheaper entry
        state[node] = 2
        expanded += 1
        if node == goal:
            beat = g - 0.25 / (2.0 * g + 1.0)  # see the module's docstring: ties are not searched
            continue
        x = node % w
        y = node // w
        for k in range(8):
            nx = x + _DX[k]
            ny = y + _DY[k]
            if not can_step(blocked, x, y, nx, ny, k >= 4):
                continue
            nb = ny * w + nx
            ng = g + (SQRT2 if k >= 4 else 1.0)
            if state[nb] != 0 and ng >= g_cost[nb]:
                continue
            nf = ng + to_goal[ny, nx]
            if nf >= beat:  # also where the field never reached (inf)
                continue
            if free >= 0:
                e = free
                free = entry_next[e]
            elif used < entry_f.shape[0]:
                e = used
                used += 1
            else:
                return HEAP_FULL, expanded
            g_cost[nb] = ng
            state[nb] = 1  # open again if it was done: reached more cheaply
            parent[nb] = node
            # Into the bucket of its f; below the one being taken from (rounding): into that one.
            # Past the ring's reach it shares a slot with a nearer bucket: taken earlier, which
            # is always safe (never later than its own bucket, so the end test holds).
            b = max(int((nf - f0) * _PER_UNIT), bucket)
            entry_f[e], entry_g[e], entry_cell[e] = nf, ng, nb
            entry_next[e] = ring[b % _RING]
            ring[b % _RING] = e
            live += 1
    return (FOUND if beat < np.inf else NOT_FOUND), expanded

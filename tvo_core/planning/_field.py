"""Distance fields: Dijkstra from one cell to every cell it reaches, compiled by numba.

The same graph as the planner: 8-connected, cost 1 straight and sqrt(2) diagonal, no corner
cutting (a diagonal step needs both orthogonal neighbours free). One search answers the
distance to every place at once, which is what a site's impact needs: 20 places cost 20
searches, not 190. A search may stop once every cell in ``targets`` is settled.

The eight steps are written out one by one, on purpose: folded into a loop over offsets, or
into an inlined helper, the kernel ran several times slower (docs/performance.md, "Speed tricks").

The open list is a bucket queue (Dial's algorithm with buckets as wide as the cheapest step, so
no cell in a bucket can improve another in it: exact, and O(1) per step instead of a heap's
log n); ``dist`` comes back as float64 with ``inf`` where the source does not reach.
"""

from __future__ import annotations

import numpy as np

from ..jit_cache import njit
from ._astar import _DX, _DY, SQRT2
from ._field_state import DONE, STOP, WALL, WANT


@njit(cache=True, nogil=True, error_model="numpy")
def _grown(bucket, size):
    bigger = np.empty(bucket.size * 2, np.int32)
    bigger[:size] = bucket[:size]
    return bigger


@njit(cache=True, nogil=True, error_model="numpy")
def distance_field(blocked, sx, sy, targets):
    """Distances from (sx, sy) over free cells of ``blocked`` (uint8, H x W); stops early once
    every cell (x, y) in ``targets`` ((N, 2) int64) is settled (none given: search everything)."""
    h, w = blocked.shape
    pw = w + 2  # padded with a blocked border, so a step never needs a bounds check
    state = np.full((h + 2) * pw, WALL, np.uint8)
    for y in range(h):
        row = (y + 1) * pw + 1
        for x in range(w):
            state[row + x] = WALL if blocked[y, x] else 0
    dist = np.full(state.size, np.inf)
    left = 0
    for t in range(targets.shape[0]):
        m = (targets[t, 1] + 1) * pw + targets[t, 0] + 1
        if not state[m] & WANT:
            state[m] |= WANT
            left += 1
    settle(state, dist, pw, (sy + 1) * pw + sx + 1, left)
    return dist.reshape(h + 2, pw)[1 : h + 1, 1 : w + 1]


@njit(cache=True, nogil=True, error_model="numpy")
def settle(state, dist, pw, start, left):
    """The search itself, on a padded grid ``pw`` cells wide: ``state`` (flat uint8, WALL bits,
    WANT on the ``left`` cells to stop after; DONE bits are set as it goes) and ``dist`` (flat
    float64, all ``inf``) are the caller's, so a worker can keep them from one field to the next
    instead of allocating 15 MB a field on the building. Fills ``dist`` from ``start``."""
    early = left > 0
    n_cells = state.size
    # Buckets of width 1 (the cheapest step): bucket k holds the cells at distance [k, k + 1).
    # A step costs 1 or sqrt(2), so it lands one or two buckets on; three rotate. A bucket is a
    # ring round the source, far smaller than the map; one that may fill is doubled first.
    cap = max(1024, n_cells // 8)
    b0, b1, b2 = np.empty(cap, np.int32), np.empty(cap, np.int32), np.empty(cap, np.int32)
    n0, n1, n2 = 1, 0, 0
    dist[start] = 0.0
    b0[0] = start
    k = 0
    while n0 + n1 + n2 > 0:
        next_k = float(k + 2)  # below this a new distance belongs to bucket k + 1
        for i in range(n0):
            node = b0[i]
            here = state[node]
            if here & DONE:
                continue
            state[node] = here | DONE
            if here & WANT:
                left -= 1
                if early and left == 0:
                    return
            if here & STOP:
                continue
            if n1 + 8 > b1.size:
                b1 = _grown(b1, n1)
            if n2 + 8 > b2.size:
                b2 = _grown(b2, n2)
            d = dist[node]
            east, west, south, north = state[node + 1], state[node - 1], state[node + pw], state[node - pw]
            nd = d + 1.0
            if not (east & WALL):
                m = node + 1
                if nd < dist[m]:
                    dist[m] = nd
                    if nd < next_k:
                        b1[n1] = m
                        n1 += 1
                    else:
                        b2[n2] = m
                        n2 += 1
            if not (west & WALL):
                m = node - 1
                if nd < dist[m]:
                    dist[m] = nd
                    if nd < next_k:
                        b1[n1] = m
                        n1 += 1
                    else:
                        b2[n2] = m
                        n2 += 1
            if not (south & WALL):
                m = node + pw
                if nd < dist[m]:
                    dist[m] = nd
                    if nd < next_k:
                        b1[n1] = m
                        n1 += 1
                    else:
                        b2[n2] = m
                        n2 += 1
            if not (north & WALL):
                m = node - pw
                if nd < dist[m]:
                    dist[m] = nd
                    if nd < next_k:
                        b1[n1] = m
                        n1 += 1
                    else:
                        b2[n2] = m
                        n2 += 1
            # A diagonal step needs both cells beside it free: no squeezing past corners.
            nd = d + SQRT2
            if not ((east | south | state[node + pw + 1]) & WALL):
                m = node + pw + 1
                if nd < dist[m]:
                    dist[m] = nd
                    if nd < next_k:
                        b1[n1] = m
                        n1 += 1
                    else:
                        b2[n2] = m
                        n2 += 1
            if not ((west | south | state[node + pw - 1]) & WALL):
                m = node + pw - 1
                if nd < dist[m]:
                    dist[m] = nd
                    if nd < next_k:
                        b1[n1] = m
                        n1 += 1
                    else:
                        b2[n2] = m
                        n2 += 1
            if not ((east | north | state[node - pw + 1]) & WALL):
                m = node - pw + 1
                if nd < dist[m]:
                    dist[m] = nd
                    if nd < next_k:
                        b1[n1] = m
                        n1 += 1
                    else:
                        b2[n2] = m
                        n2 += 1
            if not ((west | north | state[node - pw - 1]) & WALL):
                m = node - pw - 1
                if nd < dist[m]:
                    dist[m] = nd
                    if nd < next_k:
                        b1[n1] = m
                        n1 += 1
                    else:
                        b2[n2] = m
                        n2 += 1
        b0, b1, b2 = b1, b2, b0
        n0, n1, n2 = n1, n2, 0
        k += 1


@njit(cache=True, nogil=True, error_model="numpy")
def descend(dist, blocked, tx, ty):
    """A shortest route from the field's source to (tx, ty), as flat cell ids (y * W + x) from
    the target back: each step goes to a neighbour exactly one step's cost nearer."""
    h, w = dist.shape
    out = np.empty(h * w if h * w < 1 << 22 else 1 << 22, np.int64)
    n = 0
    x, y = tx, ty
    d = dist[y, x]
    out[n] = y * w + x
    n += 1
    while d > 0.0:
        moved = False
        for j in range(8):  # the planner's moves, in its order: straight first
            nx, ny = x + _DX[j], y + _DY[j]
            if nx < 0 or ny < 0 or nx >= w or ny >= h or blocked[ny, nx]:
                continue
            if j >= 4:
                if blocked[y, nx] or blocked[ny, x]:
                    continue
                step = SQRT2
            else:
                step = 1.0
            if abs(dist[ny, nx] + step - d) < 1e-9:
                x, y, d = nx, ny, dist[ny, nx]
                moved = True
                break
        if not moved or n == out.size:
            return out[:0]  # not a field of this grid: no route to give
        out[n] = y * w + x
        n += 1
    return out[:n].copy()

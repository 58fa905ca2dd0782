"""Peers that benchmarks hold tvo to, written the way a careful engineer writes them the first time."""

from __future__ import annotations

import heapq
import math

import numpy as np
from numba import njit

SQ2 = math.sqrt(2.0)


@njit(cache=True)
def numba_astar(blocked, sx, sy, gx, gy):
    """A plain A* compiled by numba: g, closed and parent arrays over the whole grid and a binary
    heap (heapq) of (f, g, cell); octile heuristic, 8-connected, no corner cutting. Returns the
    path's length, or -1 when there is none."""
    h, w = blocked.shape
    g = np.full(h * w, np.inf)
    closed = np.zeros(h * w, np.bool_)
    parent = np.full(h * w, -1, np.int64)
    start, goal = sy * w + sx, gy * w + gx
    g[start] = 0.0
    heap = [(0.0, 0.0, start)]
    while len(heap) > 0:
        _, cost, node = heapq.heappop(heap)
        if closed[node]:
            continue
        closed[node] = True
        if node == goal:
            return cost
        x, y = node % w, node // w
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                if dx == 0 and dy == 0:
                    continue
                nx, ny = x + dx, y + dy
                if nx < 0 or ny < 0 or nx >= w or ny >= h or blocked[ny, nx]:
                    continue
                if dx != 0 and dy != 0 and (blocked[y, nx] or blocked[ny, x]):
                    continue
                ng = cost + (SQ2 if dx != 0 and dy != 0 else 1.0)
                nb = ny * w + nx
                if ng < g[nb]:
                    g[nb] = ng
                    parent[nb] = node
                    ex, ey = abs(nx - gx), abs(ny - gy)
                    heapq.heappush(heap, (ng + max(ex, ey) + (SQ2 - 1.0) * min(ex, ey), ng, nb))
    return -1.0


def far_pair(blocked: np.ndarray) -> tuple[tuple[int, int], tuple[int, int]]:
    """Two cells far apart (the extremes of x + y) in the largest 4-connected free region."""
    from scipy.ndimage import label

    regions, _ = label(~blocked)
    biggest = np.argmax(np.bincount(regions.ravel())[1:]) + 1
    ys, xs = np.nonzero(regions == biggest)
    first, last = np.argmin(xs + ys), np.argmax(xs + ys)
    return (int(xs[first]), int(ys[first])), (int(xs[last]), int(ys[last]))

"""The time-optimal search for slow zones, compiled by numba and runnable as plain Python.

The same A* as :mod:`._astar` (8-connected, no corner cutting, the same heap), with a step's
cost the time it takes: the robot crosses half of each of the two cells at that cell's speed, so
a step of length ``d`` from cell a to cell b costs ``d * (slow[a] + slow[b]) / 2`` seconds, where
``slow`` is seconds per cell (the cell size over the speed allowed there). The heuristic is the
octile distance at the top speed (``fastest``, the least ``slow``): never more than the time left,
so the first time the goal is taken from the open list its time is the least there is.
"""

from __future__ import annotations

from ..jit_cache import njit
from ._astar import _DX, _DY, FOUND, HEAP_FULL, NOT_FOUND, SQRT2, _octile, _pop, _push, begin, can_step


@njit(cache=True, nogil=True, error_model="numpy")
def timed_astar(blocked, slow, fastest, sx, sy, gx, gy, parent, hf, hg, hn):
    """Search ``blocked`` (uint8, H x W) from (sx, sy) to (gx, gy) for the least time, with
    ``slow`` (float64, H x W) the seconds per cell in each cell and ``fastest`` the least of them.

    Fills ``parent`` (int64, H*W); returns (status, expanded) as :func:`._astar.astar` does."""
    w = blocked.shape[1]
    cap = hf.shape[0]
    g_cost, state, start = begin(blocked, sx, sy, parent)
    goal = gy * w + gx
    size = _push(hf, hg, hn, 0, _octile(sx, sy, gx, gy) * fastest, 0.0, start)
    expanded = 0
    while size > 0:
        node, size = _pop(hf, hg, hn, size)
        if state[node] == 2:
            continue
        state[node] = 2
        expanded += 1
        if node == goal:
            return FOUND, expanded
        x = node % w
        y = node // w
        base = g_cost[node]
        here = slow[y, x]
        for k in range(8):
            nx = x + _DX[k]
            ny = y + _DY[k]
            if not can_step(blocked, x, y, nx, ny, k >= 4):
                continue
            step = SQRT2 if k >= 4 else 1.0
            nb = ny * w + nx
            seen = state[nb]
            if seen == 2:
                continue
            ng = base + step * 0.5 * (here + slow[ny, nx])
            if seen == 0 or ng < g_cost[nb]:
                if size == cap:
                    return HEAP_FULL, expanded
                g_cost[nb] = ng
                state[nb] = 1
                parent[nb] = node
                size = _push(hf, hg, hn, size, ng + _octile(nx, ny, gx, gy) * fastest, ng, nb)
    return NOT_FOUND, expanded

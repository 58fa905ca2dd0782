"""A* guided by an exact distance field to the goal, compiled by numba and runnable as plain Python.

The heuristic is the distance to the goal on a grid with *fewer* obstacles (the map with nothing
closed): never more than the distance left with closures added, and consistent, so the search is
exact. Where the closures leave the old route, the search follows it almost without a detour
from the field; only where they cut it does it spread, and only as far as the detour needs. The
forecast asks this for every set of closures that meets its route (:mod:`..forecast`). Cells the
field never reached (``inf``) cannot reach the goal and are never opened.
"""

from __future__ import annotations

import numpy as np

from ..jit_cache import njit
from ._astar import _DX, _DY, FOUND, HEAP_FULL, NOT_FOUND, SQRT2, _pop, _push, can_step


@njit(cache=True, nogil=True, error_model="numpy")
def guided_astar(blocked, to_goal, sx, sy, gx, gy, parent, g_cost, state, hf, hg, hn, stack):
    """Search ``blocked`` (uint8, H x W) from (sx, sy) to (gx, gy) with ``to_goal`` (float64,
    H x W) as the heuristic; fills ``parent`` and returns (status, expanded) as :func:`._astar.astar`.

    The caller owns the working memory and keeps it from one search to the next: ``parent`` and
    ``g_cost`` (float64) one per cell, ``state`` (uint8) one per cell and all zero, left all
    zero again; ``stack`` (int64) as long as the heap's arrays."""
    w = blocked.shape[1]
    cap = hf.shape[0]
    start = sy * w + sx
    goal = gy * w + gx
    g_cost[start] = 0.0
    state[start] = 1
    parent[start] = -1
    found = _search(blocked, to_goal, start, goal, parent, g_cost, state, hf, hg, hn, stack, cap, w)
    state[:] = 0
    return found


@njit(cache=True, nogil=True, error_model="numpy")
def _search(blocked, to_goal, start, goal, parent, g_cost, state, hf, hg, hn, stack, cap, w):
    rest = to_goal[start // w, start % w]
    if not np.isfinite(rest):  # the start cannot reach the goal even with nothing closed
        return NOT_FOUND, 0
    size = _push(hf, hg, hn, 0, rest, 0.0, start)
    # Successors whose f is no more than the node's are minimal too (the heuristic is
    # consistent): they are expanded next, off a stack, without the heap's cost. Where the
    # closures leave the old route alone, that is every step along it.
    top = 0
    expanded = 0
    while size > 0 or top > 0:
        if top > 0:
            top -= 1
            node = stack[top]
        else:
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
        f_node = base + to_goal[y, x]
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
            rest = to_goal[ny, nx]
            if not np.isfinite(rest):
                continue
            ng = base + step
            if seen == 0 or ng < g_cost[nb]:
                if size == cap or top == cap:
                    return HEAP_FULL, expanded
                g_cost[nb] = ng
                state[nb] = 1
                parent[nb] = node
                if ng + rest <= f_node:
                    stack[top] = nb
                    top += 1
                else:
                    size = _push(hf, hg, hn, size, ng + rest, ng, nb)
    return NOT_FOUND, expanded

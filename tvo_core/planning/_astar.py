"""The A* inner loop, compiled by numba (cached on disk) and runnable as plain Python.

Kept apart from :mod:`tvo_core.planning.planner` so the same source serves both: ``astar`` is the
compiled function and ``astar.py_func`` the interpreted one, which the tests compare. numba is
worth its weight here: the loop is pointer-chasing over a binary heap that numpy cannot
vectorise, and compiled it runs about a hundred times faster than CPython.

The open list is a binary heap held in three parallel arrays (f, g, node). Its capacity is fixed for a call: when it fills, ``astar`` returns ``HEAP_FULL``
and the caller retries with a larger heap; reallocating inside the loop halves its speed.
"""

from __future__ import annotations

import numpy as np

from ..jit_cache import njit

SQRT2 = 1.4142135623730951
FOUND, NOT_FOUND, HEAP_FULL = 1, 0, -1
_DX = np.array([1, -1, 0, 0, 1, 1, -1, -1], dtype=np.int64)
_DY = np.array([0, 0, 1, -1, 1, -1, 1, -1], dtype=np.int64)


@njit(cache=True, nogil=True, error_model="numpy")
def _octile(x, y, gx, gy):
    dx = abs(x - gx)
    dy = abs(y - gy)
    if dx < dy:
        return dy + (SQRT2 - 1.0) * dx
    return dx + (SQRT2 - 1.0) * dy


@njit(cache=True, nogil=True, error_model="numpy")
def _before(af, ag, an, bf, bg, bn):
    """Heap order: lower f first; on equal f the larger g (nearer the goal), then lower node id."""
    if af != bf:
        return af < bf
    if ag != bg:
        return ag > bg
    return an < bn


@njit(cache=True, nogil=True, error_model="numpy")
def _push(hf, hg, hn, size, f, g, n):
    """Add an entry; the caller guarantees room for it (see ``HEAP_FULL``)."""
    i = size
    while i > 0:
        p = (i - 1) >> 1
        if _before(hf[p], hg[p], hn[p], f, g, n):
            break
        hf[i] = hf[p]
        hg[i] = hg[p]
        hn[i] = hn[p]
        i = p
    hf[i] = f
    hg[i] = g
    hn[i] = n
    return size + 1


@njit(cache=True, nogil=True, error_model="numpy")
def _pop(hf, hg, hn, size):
    top = hn[0]
    size -= 1
    f = hf[size]
    g = hg[size]
    n = hn[size]
    i = 0
    while True:
        c = 2 * i + 1
        if c >= size:
            break
        r = c + 1
        if r < size and _before(hf[r], hg[r], hn[r], hf[c], hg[c], hn[c]):
            c = r
        if not _before(hf[c], hg[c], hn[c], f, g, n):
            break
        hf[i] = hf[c]
        hg[i] = hg[c]
        hn[i] = hn[c]
        i = c
    hf[i] = f
    hg[i] = g
    hn[i] = n
    return top, size


@njit(cache=True, nogil=True, error_model="numpy")
def can_step(blocked, x, y, nx, ny, diagonal):
    """Whether the robot may move from (x, y) to its neighbour (nx, ny): on the grid, into a free
    cell, and, for a diagonal, with both orthogonal neighbours free (no squeezing past a corner).
    Every search here moves by this rule."""
    h, w = blocked.shape
    if nx < 0 or ny < 0 or nx >= w or ny >= h or blocked[ny, nx]:
        return False
    return not diagonal or not (blocked[y, nx] or blocked[ny, x])


@njit(cache=True, nogil=True, error_model="numpy")
def begin(blocked, sx, sy, parent):
    """A search's bookkeeping with only the start open: g (read only where ``state`` says it was
    written), state (0 unseen, 1 open, 2 closed; zeroed lazily by the OS) and the start's id."""
    h, w = blocked.shape
    g_cost = np.empty(h * w)
    state = np.zeros(h * w, np.uint8)
    start = sy * w + sx
    g_cost[start] = 0.0
    state[start] = 1
    parent[start] = -1
    return g_cost, state, start


@njit(cache=True, nogil=True, error_model="numpy")
def astar(blocked, sx, sy, gx, gy, parent, hf, hg, hn):
    """Search ``blocked`` (uint8, H x W) from (sx, sy) to (gx, gy), 8-connected, no corner cutting.

    Fills ``parent`` (int64, H*W) for the cells it reaches; ``hf``, ``hg`` (float64) and ``hn``
    (int64), all of one length, are the heap's scratch space.
    Returns (status, expanded) with status FOUND, NOT_FOUND or HEAP_FULL.
    """
    w = blocked.shape[1]
    cap = hf.shape[0]
    g_cost, state, start = begin(blocked, sx, sy, parent)
    goal = gy * w + gx
    size = _push(hf, hg, hn, 0, _octile(sx, sy, gx, gy), 0.0, start)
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
            ng = base + step
            if seen == 0 or ng < g_cost[nb]:
                if size == cap:
                    return HEAP_FULL, expanded
                g_cost[nb] = ng
                state[nb] = 1
                parent[nb] = node
                size = _push(hf, hg, hn, size, ng + _octile(nx, ny, gx, gy), ng, nb)
    return NOT_FOUND, expanded


@njit(cache=True, nogil=True, error_model="numpy")
def trace(parent, goal, w):
    """The cells from the start to ``goal`` as an (N, 2) array of [x, y]."""
    n = 0
    node = goal
    while node != -1:
        n += 1
        node = parent[node]
    out = np.empty((n, 2), np.int64)
    node = goal
    i = n - 1
    while node != -1:
        out[i, 0] = node % w
        out[i, 1] = node // w
        node = parent[node]
        i -= 1
    return out


#: The trace under a name of its own, for the kernels compiled ahead of time (:mod:`._compiled`).
astar_trace = trace

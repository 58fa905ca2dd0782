"""Jump point search with precomputed jump distances: optimal paths, few cells expanded.

On a grid where every step costs 1 or sqrt 2, most cells lie on straight or diagonal runs that
an optimal path crosses without choice; JPS (Harabor and Grastien) jumps along those runs and
puts only the cells where a path may have to turn on the open list. This is the variant for
grids without corner cutting (a diagonal step needs both orthogonal neighbours free), the model
of the Grid-Based Path Planning Competition and of our planner.

Scanning runs cell by cell makes JPS slow in large open rooms, so, as in JPS+, ``jump_tables``
first records for every cell and each of the four straight directions how far the next jump
point is (positive) or how many free cells lie before the wall (zero or negative). A straight
jump is then one lookup, and a diagonal jump one step per cell. The tables depend only on the
blocked grid: build them once per grid and reuse them for every search on it.

The tests hold this kernel to a brute-force Dijkstra and to the plain A* kernel. Compiled by
numba with ``cache=True``; ``.py_func`` runs the same code in CPython.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._astar import FOUND, HEAP_FULL, NOT_FOUND, SQRT2, _octile, _pop, _push

EAST, WEST, SOUTH, NORTH = 0, 1, 2, 3  # +x, -x, +y (down the image), -y


def pad(blocked: np.ndarray) -> np.ndarray:
    """The grid as uint8 with a blocked border one cell wide, so the kernels need no bounds
    checks: every coordinate inside them is shifted by (1, 1)."""
    h, w = blocked.shape
    grid = np.ones((h + 2, w + 2), np.uint8)
    grid[1:-1, 1:-1] = blocked
    return grid


def forced_masks(grid: np.ndarray) -> np.ndarray:
    """(4, H, W) bool: arriving at a free cell moving east / west / south / north, must a path
    be able to turn there (a neighbour beside it opens up that was walled beside the cell before)?"""
    free = grid == 0
    masks = np.zeros((4,) + grid.shape, bool)
    c = (slice(1, -1), slice(1, -1))
    up, down = free[:-2, 1:-1], free[2:, 1:-1]
    left, right = free[1:-1, :-2], free[1:-1, 2:]
    masks[EAST][c] = (up & ~free[:-2, :-2]) | (down & ~free[2:, :-2])
    masks[WEST][c] = (up & ~free[:-2, 2:]) | (down & ~free[2:, 2:])
    masks[SOUTH][c] = (left & ~free[:-2, :-2]) | (right & ~free[:-2, 2:])
    masks[NORTH][c] = (left & ~free[2:, :-2]) | (right & ~free[2:, 2:])
    masks &= free
    return masks


@njit(cache=True, nogil=True, error_model="numpy")
def _scan(grid, forced, table):
    h, w = grid.shape
    for y in range(1, h - 1):
        for x in range(w - 3, 0, -1):  # east: look at x + 1
            if not grid[y, x + 1]:
                ahead = table[EAST, y, x + 1]
                table[EAST, y, x] = 1 if forced[EAST, y, x + 1] else (ahead + 1 if ahead > 0 else ahead - 1)
        for x in range(2, w - 1):  # west: look at x - 1
            if not grid[y, x - 1]:
                ahead = table[WEST, y, x - 1]
                table[WEST, y, x] = 1 if forced[WEST, y, x - 1] else (ahead + 1 if ahead > 0 else ahead - 1)
    for y in range(h - 3, 0, -1):  # south: look at y + 1
        for x in range(1, w - 1):
            if not grid[y + 1, x]:
                ahead = table[SOUTH, y + 1, x]
                table[SOUTH, y, x] = 1 if forced[SOUTH, y + 1, x] else (ahead + 1 if ahead > 0 else ahead - 1)
    for y in range(2, h - 1):  # north: look at y - 1
        for x in range(1, w - 1):
            if not grid[y - 1, x]:
                ahead = table[NORTH, y - 1, x]
                table[NORTH, y, x] = 1 if forced[NORTH, y - 1, x] else (ahead + 1 if ahead > 0 else ahead - 1)


def jump_tables(grid: np.ndarray, *, compiled: bool = True) -> np.ndarray:
    """(4, H, W) int32 over a padded grid: for each direction, the distance to the next jump
    point if positive, else minus the number of free cells before a wall."""
    table = np.zeros((4,) + grid.shape, np.int32)  # int16 wrapped past 32,767 cells: a false "no path"
    (_scan if compiled else _scan.py_func)(grid, forced_masks(grid), table)
    return table


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _free(grid, x, y):
    return grid[y, x] == 0


@njit(cache=True, nogil=True, error_model="numpy")
def _direction(dx, dy):
    if dx > 0:
        return EAST
    if dx < 0:
        return WEST
    if dy > 0:
        return SOUTH
    return NORTH


@njit(cache=True, nogil=True, error_model="numpy")
def _jump_straight(table, x, y, dx, dy, gx, gy):
    """The jump point (or the goal) straight ahead of (x, y): (x, y, steps), or (-1, -1, 0)."""
    d = table[_direction(dx, dy), y, x]
    reach = d if d > 0 else -d  # cells we may move before the jump point or the wall
    # The goal on this run, before the jump point or the wall, ends the jump there.
    if dx != 0 and gy == y:
        k = (gx - x) * dx
        if 0 < k <= reach:
            return gx, gy, k
    if dy != 0 and gx == x:
        k = (gy - y) * dy
        if 0 < k <= reach:
            return gx, gy, k
    if d > 0:
        return x + dx * d, y + dy * d, d
    return -1, -1, 0


@njit(cache=True, nogil=True, error_model="numpy")
def _jump_diagonal(blocked, table, x, y, dx, dy, gx, gy):
    """Step diagonally; stop where a straight run from the cell finds a jump point or the goal."""
    steps = 0
    while True:
        if not (_free(blocked, x + dx, y) and _free(blocked, x, y + dy)):
            return -1, -1, 0
        x += dx
        y += dy
        steps += 1
        if not _free(blocked, x, y):
            return -1, -1, 0
        if x == gx and y == gy:
            return x, y, steps
        jx, _, _ = _jump_straight(table, x, y, dx, 0, gx, gy)
        if jx >= 0:
            return x, y, steps
        jx, _, _ = _jump_straight(table, x, y, 0, dy, gx, gy)
        if jx >= 0:
            return x, y, steps


@njit(cache=True, nogil=True, error_model="numpy")
def jps(blocked, table, sx, sy, gx, gy, parent, hf, hg, hn):
    """Like :func:`tvo_core.planning._astar.astar`, on a padded grid; ``parent`` links jump points.

    ``state`` (0 unseen, 1 open, 2 closed) is zeroed lazily by the OS, so a search costs what
    it touches, not the size of the map; ``g_cost`` is only read where ``state`` is set."""
    h, w = blocked.shape
    n_cells = h * w
    cap = hf.shape[0]
    g_cost = np.empty(n_cells)
    state = np.zeros(n_cells, np.uint8)
    dirs_x = np.empty(8, np.int64)
    dirs_y = np.empty(8, np.int64)
    start = sy * w + sx
    goal = gy * w + gx
    g_cost[start] = 0.0
    state[start] = 1
    parent[start] = -1
    size = _push(hf, hg, hn, 0, _octile(sx, sy, gx, gy), 0.0, start)
    # Successors whose f equals that of the node being expanded are minimal too: with a
    # consistent heuristic they may be expanded next in any order, so they skip the heap.
    stack = np.empty(cap, np.int64)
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
        f_node = g_cost[node] + _octile(x, y, gx, gy)
        # Directions worth searching from here, given how we arrived.
        count = 0
        p = parent[node]
        if p < 0:
            for ddx in (-1, 0, 1):
                for ddy in (-1, 0, 1):
                    if ddx != 0 or ddy != 0:
                        dirs_x[count] = ddx
                        dirs_y[count] = ddy
                        count += 1
        else:
            px = p % w
            py = p // w
            dx = int(x > px) - int(x < px)
            dy = int(y > py) - int(y < py)
            if dx != 0 and dy != 0:
                dirs_x[0], dirs_y[0] = 0, dy
                dirs_x[1], dirs_y[1] = dx, 0
                dirs_x[2], dirs_y[2] = dx, dy
                count = 3
            elif dx != 0:
                dirs_x[0], dirs_y[0] = dx, 0
                dirs_x[1], dirs_y[1] = 0, 1
                dirs_x[2], dirs_y[2] = 0, -1
                dirs_x[3], dirs_y[3] = dx, 1
                dirs_x[4], dirs_y[4] = dx, -1
                count = 5
            else:
                dirs_x[0], dirs_y[0] = 0, dy
                dirs_x[1], dirs_y[1] = 1, 0
                dirs_x[2], dirs_y[2] = -1, 0
                dirs_x[3], dirs_y[3] = 1, dy
                dirs_x[4], dirs_y[4] = -1, dy
                count = 5
        base = g_cost[node]
        for k in range(count):
            ddx = dirs_x[k]
            ddy = dirs_y[k]
            if ddx != 0 and ddy != 0:
                jx, jy, steps = _jump_diagonal(blocked, table, x, y, ddx, ddy, gx, gy)
                step = SQRT2
            else:
                jx, jy, steps = _jump_straight(table, x, y, ddx, ddy, gx, gy)
                step = 1.0
            if jx < 0:
                continue
            nb = jy * w + jx
            seen = state[nb]
            if seen == 2:
                continue
            ng = base + steps * step
            if seen == 0 or ng < g_cost[nb]:
                if size == cap or top == cap:
                    return HEAP_FULL, expanded
                g_cost[nb] = ng
                state[nb] = 1
                parent[nb] = node
                f_new = ng + _octile(jx, jy, gx, gy)
                if f_new == f_node:
                    stack[top] = nb
                    top += 1
                else:
                    size = _push(hf, hg, hn, size, f_new, ng, nb)
    return NOT_FOUND, expanded


@njit(cache=True, nogil=True, error_model="numpy")
def trace(parent, goal, w):
    """Every cell from the start to ``goal``, filling in the runs between jump points."""
    n = 1
    node = goal
    while parent[node] != -1:
        p = parent[node]
        n += max(abs(node % w - p % w), abs(node // w - p // w))
        node = p
    out = np.empty((n, 2), np.int64)
    i = n - 1
    node = goal
    out[i, 0] = node % w
    out[i, 1] = node // w
    while parent[node] != -1:
        p = parent[node]
        x, y = node % w, node // w
        px, py = p % w, p // w
        sx = int(px > x) - int(px < x)
        sy = int(py > y) - int(py < y)
        while x != px or y != py:
            x += sx
            y += sy
            i -= 1
            out[i, 0] = x
            out[i, 1] = y
        node = p
    return out

"""Jump point search with precomputed jump distances: optimal paths, few cells expanded.

On a grid where every step costs 1 or sqrt 2, most cells lie on straight or diagonal runs that
an optimal path crosses without choice; JPS (Harabor and Grastien) jumps along those runs and
puts only the cells where a path may have to turn on the open list. This is the variant for
grids without corner cutting (a diagonal step needs both orthogonal neighbours free), the model
of the Grid-Based Path Planning Competition and of our planner.

Scanning runs cell by cell makes JPS slow in large open rooms, so, as in JPS+, the jump
distances are remembered: for every cell and each of the four straight directions, how far the
next jump point is, or how many free cells lie before the wall. Unlike JPS+ nothing is built
ahead: ``memo`` starts all zero (unknown, and free to allocate: the OS zeroes pages lazily) and
a straight jump that finds an unknown entry walks the run once and fills in every cell it
passed. A one-shot search pays only for the runs it uses; a Planner that keeps its memo gets
table speed from its second search on. The memo depends only on the blocked grid.

The per-search scratch (g, state, the open list) is reused between searches: a search records
the cells it opened and clears exactly those on its way out, so the next search starts clean
without touching the rest of the map.

The tests hold this kernel to a brute-force Dijkstra, to the plain A* kernel, and the memo to
an eagerly built table. Compiled by numba with ``cache=True``; ``.py_func`` runs the same code
in CPython.
"""

from __future__ import annotations

import numpy as np

from ..jit_cache import njit
from ._astar import FOUND, HEAP_FULL, NOT_FOUND, SQRT2, _octile, _pop, _push

EAST, WEST, SOUTH, NORTH = 0, 1, 2, 3  # +x, -x, +y (down the image), -y


#: Memo entries are int16: 0 unknown; d > 0 the next jump point is d cells ahead; -(k + 1) the
#: wall comes after k free cells. A run too long for int16 is left unknown near its start and
#: walked again when needed: slower on a corridor over 32,000 cells, never wrong.
MEMO_LIMIT = 32767


@njit(cache=True, nogil=True, error_model="numpy")
def _walk(grid, memo, x, y, dx, dy, direction):
    """Walk the run from (x, y) until a jump point, a wall or a known cell; remember every cell
    passed; return the entry for (x, y) as an int (it may be too long to keep)."""
    cx, cy = x, y
    n = 0
    while True:
        nx = cx + dx
        ny = cy + dy
        if grid[ny, nx]:
            value = -1  # (cx, cy) has no free cell ahead
            break
        n += 1
        cx, cy = nx, ny
        if dx != 0:
            forced = (grid[cy - 1, cx] == 0 and grid[cy - 1, cx - dx] != 0) or (
                grid[cy + 1, cx] == 0 and grid[cy + 1, cx - dx] != 0
            )
        else:
            forced = (grid[cy, cx - 1] == 0 and grid[cy - dy, cx - 1] != 0) or (
                grid[cy, cx + 1] == 0 and grid[cy - dy, cx + 1] != 0
            )
        if forced:
            value = 0  # (cx, cy) is the jump point: the cell before it is 1 away
            break
        known = memo[direction, cy, cx]
        if known != 0:
            value = int(known)
            break
    if value == -1:
        memo[direction, cy, cx] = -1
    # Step back to (x, y): each step is one cell further from the jump point or the wall.
    for _ in range(n):
        cx -= dx
        cy -= dy
        value = value + 1 if value >= 0 else value - 1
        if -MEMO_LIMIT <= value <= MEMO_LIMIT:
            memo[direction, cy, cx] = value
    return value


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


@njit(cache=True, nogil=True, inline="always", error_model="numpy")
def _jump_straight(grid, memo, x, y, dx, dy, gx, gy):
    """The jump point (or the goal) straight ahead of (x, y): (x, y, steps), or (-1, -1, 0)."""
    direction = _direction(dx, dy)
    d = int(memo[direction, y, x])
    if d == 0:
        d = _walk(grid, memo, x, y, dx, dy, direction)
    if d < 0:
        d += 1  # minus the free cells before the wall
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
def _jump_diagonal(blocked, memo, x, y, dx, dy, gx, gy):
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
        jx, _, _ = _jump_straight(blocked, memo, x, y, dx, 0, gx, gy)
        if jx >= 0:
            return x, y, steps
        jx, _, _ = _jump_straight(blocked, memo, x, y, 0, dy, gx, gy)
        if jx >= 0:
            return x, y, steps


@njit(cache=True, nogil=True, error_model="numpy")
def _clear(state, opened, count):
    for i in range(count):
        state[opened[i]] = 0


@njit(cache=True, nogil=True, error_model="numpy")
def jps(blocked, memo, sx, sy, gx, gy, parent, g_cost, state, opened, hf, hg, hn, stack):
    """Like :func:`tvo_core.planning._astar.astar`, on a padded grid; ``parent`` links jump points.

    Scratch, one entry per cell: ``g_cost`` (float64, read only where ``state`` is set),
    ``state`` (uint8: 0 unseen, 1 open, 2 closed; all zero on entry and on return) and
    ``opened`` (int32, the cells this search opened, so it can clear them); ``hf``, ``hg``,
    ``hn`` and ``stack`` are the open list, of one length. Returns (status, expanded)."""
    w = blocked.shape[1]
    cap = hf.shape[0]
    dirs_x = np.empty(8, np.int64)
    dirs_y = np.empty(8, np.int64)
    start = sy * w + sx
    goal = gy * w + gx
    g_cost[start] = 0.0
    state[start] = 1
    opened[0] = start
    n_opened = 1
    parent[start] = -1
    size = _push(hf, hg, hn, 0, _octile(sx, sy, gx, gy), 0.0, start)
    # Successors whose f equals that of the node being expanded are minimal too: with a
    # consistent heuristic they may be expanded next in any order, so they skip the heap.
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
            _clear(state, opened, n_opened)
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
                jx, jy, steps = _jump_diagonal(blocked, memo, x, y, ddx, ddy, gx, gy)
                step = SQRT2
            else:
                jx, jy, steps = _jump_straight(blocked, memo, x, y, ddx, ddy, gx, gy)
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
                    _clear(state, opened, n_opened)
                    return HEAP_FULL, expanded
                g_cost[nb] = ng
                if seen == 0:
                    opened[n_opened] = nb
                    n_opened += 1
                state[nb] = 1
                parent[nb] = node
                f_new = ng + _octile(jx, jy, gx, gy)
                if f_new == f_node:
                    stack[top] = nb
                    top += 1
                else:
                    size = _push(hf, hg, hn, size, f_new, ng, nb)
    _clear(state, opened, n_opened)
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

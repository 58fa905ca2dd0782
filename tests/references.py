"""Reference implementations, slow and plain, that the tests hold tvo to and the benchmarks race.

Each is the obvious way to compute the same answer: scipy's Dijkstra on the same 8-connected
graph, Algorithm 1 as a loop over cells, the paper's Algorithm 2 loops (with ``j`` reset per row),
and the schedule polled minute by minute.
"""

from __future__ import annotations

import math
from datetime import datetime, timedelta

import numpy as np

from tvo_core.maps.geometry import Rect
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.timeparse import parse_clock, parse_duration, zone
from tvo_core.schedules.windows import AlwaysWindow, BetweenWindow, CronWindow, OneOffWindow
from tvo_core.sensing.mapping import InverseModel

SQ2 = math.sqrt(2.0)
MOVES = [(1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0), (1, 1, SQ2), (1, -1, SQ2), (-1, 1, SQ2), (-1, -1, SQ2)]
TZ = zone("Asia/Tokyo")
T0 = datetime(2026, 12, 14, tzinfo=TZ)


def grid_edges(blocked: np.ndarray, moves):
    """For each move (dx, dy, cost): the arrays of legal steps (x, y) -> (nx, ny) and the cost,
    with the planner's rules (into free cells, diagonals only past two free neighbours)."""
    h, w = blocked.shape
    free = ~blocked
    for dx, dy, step in moves:
        ys, xs = np.nonzero(free)
        nx, ny = xs + dx, ys + dy
        ok = (nx >= 0) & (ny >= 0) & (nx < w) & (ny < h)
        xs, ys, nx, ny = xs[ok], ys[ok], nx[ok], ny[ok]
        ok = free[ny, nx]
        if dx and dy:
            ok &= free[ys, nx] & free[ny, xs]
        yield xs[ok], ys[ok], nx[ok], ny[ok], step


_GRAPHS: dict[bytes, object] = {}


def csr_graph(blocked: np.ndarray):
    """The grid graph as a scipy CSR matrix over cell indices (free cells only); built once per
    grid in a test run (the oracle and impact tests share the building's two)."""
    import hashlib

    key = hashlib.sha1(np.packbits(blocked).tobytes() + str(blocked.shape).encode()).digest()
    if key not in _GRAPHS:
        _GRAPHS[key] = _csr_graph(blocked)
    return _GRAPHS[key]


def _csr_graph(blocked: np.ndarray):
    from scipy.sparse import csr_matrix

    h, w = blocked.shape
    rows, cols, data = [], [], []
    for xs, ys, nx, ny, step in grid_edges(blocked, MOVES):
        rows.append(ys * w + xs)
        cols.append(ny * w + nx)
        data.append(np.full(len(xs), step))
    return csr_matrix((np.concatenate(data), (np.concatenate(rows), np.concatenate(cols))), shape=(h * w, h * w))


def scipy_solve(graph, blocked, start, goal) -> float:
    from scipy.sparse.csgraph import dijkstra

    w = blocked.shape[1]
    dist = dijkstra(graph, indices=start[1] * w + start[0])
    return float(dist[goal[1] * w + goal[0]])


def per_cell(grid, s, model: InverseModel, laser) -> np.ndarray:
    """Algorithm 1 literally: a Python loop over the cells in reach, with the inverse model read
    as ``tvo_core.sensing.mapping`` documents (eta behind the hit, free 2 sigma short of it)."""
    res, height = grid.resolution, grid.height
    out = np.zeros(grid.shape, np.float32)
    eta = model.thickness if model.thickness is not None else res / math.sqrt(2.0)
    reach = int(math.ceil(laser.max_range / res)) + 1
    px, py = int(s.x / res), int(height - s.y / res)
    for y in range(max(0, py - reach), min(grid.height, py + reach + 1)):
        for x in range(max(0, px - reach), min(grid.width, px + reach + 1)):
            cx, cy = (x + 0.5) * res, (height - y - 0.5) * res
            r = math.hypot(cx - s.x, cy - s.y)
            phi = (math.atan2(cy - s.y, cx - s.x) - s.theta + math.pi) % (2 * math.pi) - math.pi
            k = int(round((phi - s.angles[0]) / laser.increment))
            if not 0 <= k < len(s.angles):
                continue
            z = s.ranges[k]
            sigma = (laser.near_noise if z <= 1.0 else laser.far_noise * z) / 3.0
            if r > min(laser.max_range, z + eta) or abs(phi - s.angles[k]) > laser.increment / 2:
                continue  # line 7: the prior, no change
            if z < laser.max_range and z <= r < z + eta:
                sure = (res / (res + 2 * sigma)) ** model.weight_power
                out[y, x] += (model.l_occupied - model.l0) * sure
            elif r < z - model.free_margin * sigma:
                out[y, x] += model.l_free - model.l0
    return out


def random_closures(n: int, rng) -> list[Closure]:
    """``n`` closures of the four window kinds, spread over a 1279 x 1327 map and a week."""
    out = []
    for i in range(n):
        x, y = int(rng.integers(0, 1200)), int(rng.integers(0, 1250))
        rect = Rect(x, y, x + int(rng.integers(5, 60)), y + int(rng.integers(5, 60)))
        kind = i % 4
        if kind == 0:
            h = int(rng.integers(0, 23))
            window = BetweenWindow(parse_clock(f"{h:02d}:00"), parse_clock(f"{h + 1:02d}:30"))
        elif kind == 1:
            window = CronWindow(f"{int(rng.integers(0, 59))} */3 * * 1-5", parse_duration("45m"))
        elif kind == 2:
            start = T0 + timedelta(hours=int(rng.integers(0, 160)))
            window = OneOffWindow(start, start + timedelta(minutes=20))
        else:
            window = AlwaysWindow()
        out.append(Closure(f"c{i}", rect, windows=(window,)))
    return out


def paper_merge(base: np.ndarray, rects: list[Rect]) -> np.ndarray:
    """The paper's Algorithm 2 as loops, fixed: as printed it never resets ``j <- x1`` for each
    row, so it would fill only row ``y1``. Here ``j`` starts at ``x1`` on every row."""
    grid = base.copy()
    for r in rects:
        i = r.y1
        while i < r.y2:
            j = r.x1
            while j < r.x2:
                grid[i, j] = True
                j += 1
            i += 1
    return grid


def poll_active(closures: list[Closure], t0: datetime, minutes: int, tz) -> list[tuple[str, ...]]:
    """The active ids at every minute from ``t0``, asking each closure one at a time."""
    return [tuple(c.id for c in closures if c.active_at(t0 + timedelta(minutes=k), tz)) for k in range(minutes)]


def polygon_cells_brute(vertices, width: int, height: int) -> np.ndarray:
    """Covered cells, one centre at a time: on an edge (exact cross product), or inside by the
    crossing count of a ray to the right. No vectorising, no scanline: the rule as written."""
    out = np.zeros((height, width), bool)
    n = len(vertices)
    for j in range(height):
        for i in range(width):
            px, py = i + 0.5, j + 0.5
            inside = False
            for k in range(n):
                (ax, ay), (bx, by) = vertices[k], vertices[(k + 1) % n]
                cross = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
                if cross == 0 and min(ax, bx) <= px <= max(ax, bx) and min(ay, by) <= py <= max(ay, by):
                    inside = True
                    break
                if (ay > py) != (by > py):
                    # the ray to the right crosses this edge where x > px
                    if (
                        (px - ax) * (by - ay) < (py - ay) * (bx - ax)
                        if by > ay
                        else (px - ax) * (by - ay) > (py - ay) * (bx - ax)
                    ):
                        inside = not inside
            else:
                pass
            out[j, i] = inside
    return out


def jump_table_eager(padded: np.ndarray) -> np.ndarray:
    """JPS+'s table built cell by cell, in the planner's memo encoding: for each of east, west,
    south, north, d > 0 when the next cell where a path may turn (a side opens up that was
    walled beside the cell before) is d cells ahead, or -(k + 1) when the wall comes after k free
    cells. The lazily filled memo must agree with it wherever it has an entry."""
    h, w = padded.shape
    free = padded == 0
    table = np.zeros((4, h, w), np.int64)
    for direction, (dx, dy) in enumerate(((1, 0), (-1, 0), (0, 1), (0, -1))):
        for y in range(1, h - 1):
            for x in range(1, w - 1):
                if not free[y, x]:
                    continue
                k, cx, cy = 0, x, y
                while free[cy + dy, cx + dx]:
                    cx, cy, k = cx + dx, cy + dy, k + 1
                    sides = ((0, -1), (0, 1)) if dx else ((-1, 0), (1, 0))
                    if any(free[cy + sy, cx + sx] and not free[cy + sy - dy, cx + sx - dx] for sx, sy in sides):
                        table[direction, y, x] = k
                        break
                else:
                    table[direction, y, x] = -(k + 1)
    return table


def folded_json(payload) -> str:
    """The CLI's JSON layout the slow, obvious way: ``json.dumps(indent=2)``, then every list of
    plain values folded onto one line."""
    import json
    import re

    text = json.dumps(payload, indent=2)
    return re.sub(r"\[\s+([^\[\]{}]*?)\s+\]", lambda m: "[" + re.sub(r",\s+", ", ", m.group(1)) + "]", text)


def shut_in_brute(blocked: np.ndarray, places: dict, rects: list[Rect]) -> set[str]:
    """The places closed over by a rect, or cut off: in a part of their free region (4-connected,
    as the planner's moves without corner cutting) that is not the region's largest part once
    the rects are closed. Labels the whole map for every region, the obvious way."""
    from scipy.ndimage import label

    closed = blocked.copy()
    for r in rects:
        closed[r.slices()] = True
    before, _ = label(~blocked)
    after, _ = label(~closed)
    out = {n for n, (x, y) in places.items() if any(r.contains(x, y) for r in rects)}
    for name, (x, y) in places.items():
        part, region = after[y, x], before[y, x]
        if part and region:
            parts = after[(before == region) & (after > 0)]
            if part != np.argmax(np.bincount(parts)):
                out.add(name)
    return out


def escape_heapq(walls: np.ndarray, closed: np.ndarray, cell, goal, slack: float, sectors: int):
    """The escape as tvo searched it before the kernels: a heapq Dijkstra through the closures
    that stops at exits, the nearest exit per direction weighed by twice its way out plus the way
    on. Returns (way out length, exit) of the choice, or None."""
    import heapq

    from tvo_core.errors import NoPathError
    from tvo_core.planning.planner import Planner

    from .helpers import steps

    dist = {cell: 0.0}
    heap = [(0.0, cell)]
    exits = []
    nearest = math.inf
    while heap:
        d, (x, y) = heapq.heappop(heap)
        if d > dist[(x, y)] or d > nearest + slack:
            continue
        if not closed[y, x]:
            exits.append((d, (x, y)))
            nearest = min(nearest, d)
            continue
        for nx, ny, cost in steps(walls, x, y):
            if d + cost < dist.get((nx, ny), math.inf):
                dist[(nx, ny)] = d + cost
                heapq.heappush(heap, (d + cost, (nx, ny)))
    if not exits:
        return None
    exits.sort()
    by_direction = {}
    for d, (ex, ey) in exits:
        sector = int((math.atan2(ey - cell[1], ex - cell[0]) + math.pi) / (2 * math.pi) * sectors)
        by_direction.setdefault(sector % sectors, (d, (ex, ey)))
    planner = Planner(closed)
    best = None
    for d, exit_cell in sorted(by_direction.values()):
        try:
            onward = planner.plan(exit_cell, goal).length
        except NoPathError:
            continue
        cost = 2.0 * d + onward
        if best is None or cost < best[0]:
            best = (cost, d, exit_cell)
    return (best[1], best[2]) if best is not None else (exits[0][0], exits[0][1])

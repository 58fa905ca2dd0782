"""Line of sight on the grid, and string pulling a path through it (compiled by numba).

``visible`` walks every cell a segment passes through (Amanatides and Woo's traversal); where the
segment passes exactly through a corner, both cells beside the corner count too, so a segment
never slips between two blocked cells that touch at a corner. ``pull`` shortens a path of cells
to the waypoints a robot can drive between in straight lines, every line through free cells only.
"""

from __future__ import annotations

import math

import numpy as np

from ..jit_cache import njit

_EPS = 1e-12


@njit(cache=True, nogil=True)
def visible(blocked, x0, y0, x1, y1):
    """True when the segment from (x0, y0) to (x1, y1), in fractional pixels, crosses only free cells."""
    h, w = blocked.shape
    cx, cy = int(math.floor(x0)), int(math.floor(y0))
    ex, ey = int(math.floor(x1)), int(math.floor(y1))
    if not (0 <= cx < w and 0 <= cy < h and 0 <= ex < w and 0 <= ey < h):
        return False
    dx, dy = x1 - x0, y1 - y0
    step_x = 1 if dx > 0 else -1
    step_y = 1 if dy > 0 else -1
    t_max_x = ((cx + (1 if dx > 0 else 0)) - x0) / dx if abs(dx) > _EPS else math.inf
    t_max_y = ((cy + (1 if dy > 0 else 0)) - y0) / dy if abs(dy) > _EPS else math.inf
    t_dx = abs(1.0 / dx) if abs(dx) > _EPS else math.inf
    t_dy = abs(1.0 / dy) if abs(dy) > _EPS else math.inf
    while True:
        if blocked[cy, cx]:
            return False
        if cx == ex and cy == ey:
            return True
        if min(t_max_x, t_max_y) > 1.0:
            return True  # the end lies in this cell (rounding at a boundary)
        if abs(t_max_x - t_max_y) <= 1e-9:
            # Through a corner: the two cells beside it are touched too.
            nx, ny = cx + step_x, cy + step_y
            if not (0 <= nx < w and 0 <= ny < h):
                return False
            if blocked[cy, nx] or blocked[ny, cx]:
                return False
            cx, cy = nx, ny
            t_max_x += t_dx
            t_max_y += t_dy
        elif t_max_x < t_max_y:
            cx += step_x
            t_max_x += t_dx
        else:
            cy += step_y
            t_max_y += t_dy
        if not (0 <= cx < w and 0 <= cy < h):
            return False


@njit(cache=True, nogil=True)
def pull(blocked, xs, ys, x0, y0):
    """Indices into the path (``xs``, ``ys``: points in pixels) of the waypoints from (x0, y0):
    each the farthest point of the path still in sight of the one before, the last the path's end."""
    n = len(xs)
    out = np.empty(n, np.int64)
    k = 0
    px, py = x0, y0
    j = 0
    while j < n:
        best = j
        m = j
        while m < n and visible(blocked, px, py, xs[m], ys[m]):
            best = m
            m += 1
        out[k] = best
        k += 1
        if best == n - 1:
            break
        px, py = xs[best], ys[best]
        j = best + 1
    return out[:k]

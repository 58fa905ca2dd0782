"""A set of cells as one polygon on cell corners, which any cell-centre rule fills exactly.

Nav2's Vector Object server fills the cells whose centre a ray crossing puts inside a polygon
(``isPointInsidePolygon``, even-odd). A polygon drawn through cell centres, or across cells, is
filled by that rule differently from tvo's coverage rule. The outline of the covered cells
themselves, on their corners, has every edge half a cell from every centre, so the server fills
exactly the covered cells, whatever their shape: holes and separate parts included.

The outline is built from the cells' boundary edges (those between a covered and an uncovered
cell), joined into closed loops; the loops are chained into one vertex list by axis-aligned
bridges, each walked once out and once back, so every bridge crosses a ray an even number of
times and leaves the even-odd count as the loops alone make it. Axis-aligned bridges keep every
crossing on a corner line (no diagonal through a centre, where rounding could tip the count).
"""

from __future__ import annotations

import numpy as np

Vertex = tuple[int, int]


def _edges(mask: np.ndarray) -> dict[Vertex, list[Vertex]]:
    """Directed boundary edges, each covered cell's own clockwise square (in image
    coordinates) with the sides it shares with a covered neighbour cancelled; keyed by start."""
    h, w = mask.shape
    padded = np.zeros((h + 2, w + 2), bool)
    padded[1:-1, 1:-1] = mask
    inner = padded[1:-1, 1:-1]
    out: dict[Vertex, list[Vertex]] = {}

    def add(starts: np.ndarray, dx0: int, dy0: int, dx1: int, dy1: int) -> None:
        ys, xs = np.nonzero(starts)
        for x, y in zip(xs.tolist(), ys.tolist()):
            out.setdefault((x + dx0, y + dy0), []).append((x + dx1, y + dy1))

    add(inner & ~padded[:-2, 1:-1], 0, 0, 1, 0)  # top side, left to right
    add(inner & ~padded[1:-1, 2:], 1, 0, 1, 1)  # right side, downwards
    add(inner & ~padded[2:, 1:-1], 1, 1, 0, 1)  # bottom side, right to left
    add(inner & ~padded[1:-1, :-2], 0, 1, 0, 0)  # left side, upwards
    return out


def _loops(edges: dict[Vertex, list[Vertex]]) -> list[list[Vertex]]:
    """The edges joined into closed loops (at a corner two loops touch, either way round will do:
    the even-odd count depends on the edges only), with collinear vertices dropped."""
    loops = []
    for start in sorted(edges):
        while edges.get(start):
            loop = [start]
            here = edges[start].pop()
            while here != start:
                loop.append(here)
                here = edges[here].pop()
            loops.append(_simplified(loop))
    return loops


def _simplified(loop: list[Vertex]) -> list[Vertex]:
    n = len(loop)
    keep = []
    for i, (x, y) in enumerate(loop):
        px, py = loop[i - 1]
        nx, ny = loop[(i + 1) % n]
        if not ((px == x == nx) or (py == y == ny)):
            keep.append((x, y))
    return keep


def outline(mask: np.ndarray, offset: Vertex = (0, 0)) -> list[Vertex]:
    """One closed polygon (pixel corners, ``offset`` added) whose even-odd interior holds
    exactly the cell centres of ``mask``'s set cells; [] when none is set."""
    loops = _loops(_edges(np.asarray(mask, bool)))
    if not loops:
        return []
    points: list[Vertex] = []
    anchors: list[Vertex] = []
    for loop in loops:
        if anchors:  # out along an axis-aligned bridge from the last loop's first corner
            (ax, ay), (bx, by) = anchors[-1], loop[0]
            if ax != bx and ay != by:
                points.append((bx, ay))
        points.extend(loop)
        points.append(loop[0])
        anchors.append(loop[0])
    for (ax, ay), (bx, by) in zip(anchors[:0:-1], anchors[-2::-1]):  # and back along each bridge
        if ax != bx and ay != by:
            points.append((ax, by))
        points.append((bx, by))
    points.pop()  # the polygon closes back onto its first corner by itself
    dx, dy = offset
    return [(x + dx, y + dy) for x, y in points]

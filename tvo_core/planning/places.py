"""Named places along a path: which of them a route passes, in order (``S -> n5 -> n1 -> G``)."""

from __future__ import annotations

import numpy as np

#: A path passes a place when it comes within this many pixels of it (about a corridor's
#: half-width at 0.05 m per pixel).
NEAR_PX = 45.0


def places_passed(cells: np.ndarray, places: dict[str, tuple[int, int]], near: float = NEAR_PX) -> list[str]:
    """The places the path comes within ``near`` of, ordered by where it passes closest."""
    if len(cells) == 0 or not places:
        return []
    points = cells.astype(np.float64)
    hits = []
    for name, (x, y) in places.items():
        distance = np.hypot(points[:, 0] - x, points[:, 1] - y)
        index = int(np.argmin(distance))
        if distance[index] <= near:
            hits.append((index, name))
    return [name for _, name in sorted(hits)]

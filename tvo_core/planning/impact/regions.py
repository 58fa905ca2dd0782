"""Regions of the free space: what closing splits off, and whether lifting one closure alone
would join two cells again. Connected components, 4-connected: without corner cutting the
planner's 8-connected moves connect exactly what 4-connected ones do."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Part:
    """A part split off: the places in it, its size, one of its cells and one of the main part's."""

    places: tuple[str, ...]
    cells: int
    cell: int
    main_cell: int


@dataclass(frozen=True, eq=False)
class Regions:
    labels: np.ndarray
    parts: list[Part]


def sizes(flat: np.ndarray, wanted: list[int]) -> dict[int, int]:
    """How many cells carry each label in ``wanted``: a pass each for a few (a whole bincount
    of a big map's labels costs more than a few passes), one bincount for many."""
    if len(wanted) > 8:
        counts = np.bincount(flat)
        return {label: int(counts[label]) for label in wanted}
    return {label: int(np.count_nonzero(flat == label)) for label in wanted}


def labels_of(free: np.ndarray) -> tuple[np.ndarray, int]:
    from scipy.ndimage import label

    labels, count = label(free)  # the cross: 4-connected
    return labels, count


def lifting(
    grown: tuple[slice, slice, np.ndarray], base: np.ndarray, labels: np.ndarray, cover: np.ndarray
) -> Callable[[int, int], bool]:
    """Would lifting one closure alone (its ``grown`` cells, the others staying) connect two free
    cells (flat indices)? ``cover`` counts the active closures over each cell.

    Worked out beside the closure only: the cells it alone closes are freed, each piece of
    them joins the regions (of ``labels``, 4-connected, as the planner's moves without
    corner cutting are) that it touches, and nothing else changes."""
    from scipy.ndimage import label

    rows, cols, mask = grown
    h, w = base.shape
    r0, r1 = max(rows.start - 1, 0), min(rows.stop + 1, h)
    c0, c1 = max(cols.start - 1, 0), min(cols.stop + 1, w)
    freed = np.zeros((r1 - r0, c1 - c0), bool)
    inner = (slice(rows.start - r0, rows.stop - r0), slice(cols.start - c0, cols.stop - c0))
    freed[inner] = mask & ~base[rows, cols] & (cover[rows, cols] == 1)
    pieces, _ = label(freed)
    regions = labels[r0:r1, c0:c1]
    offset = int(labels.max(initial=0)) + 1  # node ids: regions as they are, pieces after them
    links = []
    for a, b in (
        (pieces[1:, :], regions[:-1, :]),
        (pieces[:-1, :], regions[1:, :]),
        (pieces[:, 1:], regions[:, :-1]),
        (pieces[:, :-1], regions[:, 1:]),
    ):
        touch = (a > 0) & (b > 0)
        links.append(np.stack([a[touch].astype(np.int64) + offset, b[touch].astype(np.int64)], axis=1))
    parent: dict[int, int] = {}

    def find(node: int) -> int:
        while parent.get(node, node) != node:
            node = parent[node]
        return node

    for piece, region in np.unique(np.concatenate(links), axis=0).tolist():
        parent[find(piece)] = find(region)

    def group(cell: int) -> int:
        y, x = divmod(cell, w)
        if labels[y, x]:
            return find(int(labels[y, x]))
        if r0 <= y < r1 and c0 <= x < c1 and pieces[y - r0, x - c0]:
            return find(int(pieces[y - r0, x - c0]) + offset)
        return 0

    return lambda i, j: group(i) != 0 and group(i) == group(j)

"""Closures merged onto a grid: the robot's map at an instant, built afresh every time.

The effective blocked grid at time t is the base map's blocked cells plus the cells of the
closures active at t. The base is never written to: lifting a closure cannot erase a wall under
it (the paper's removal step sets the cells back to free, which would), and lifting one of two
overlapping closures keeps the cells the other covers, because each grid is built afresh.
"""

from __future__ import annotations

from typing import Iterable

import numpy as np

from .closure import Closure


def effective_blocked(base: np.ndarray, closures: Iterable[Closure]) -> np.ndarray:
    """A new grid: ``base`` plus the cells every shape in ``closures`` covers (clipped to the map)."""
    grid = base.copy()
    h, w = grid.shape
    for closure in closures:
        block, mask = closure.shape.cells(w, h)
        if not block.is_empty():
            grid[block.slices()] |= mask
    return grid


def closure_mask(shape: tuple[int, int], closures: Iterable[Closure]) -> np.ndarray:
    """Just the closure cells (a Nav2 keepout mask)."""
    return effective_blocked(np.zeros(shape, dtype=bool), closures)

"""Straight lines a robot can drive: line of sight over a blocked grid, and paths pulled taut.

A planned path of cells zigzags in steps of one cell; a robot drives it as a few straight
segments between waypoints, each through free cells only (see :mod:`._sight`).
"""

from __future__ import annotations

from types import ModuleType

import numpy as np


def _kernels() -> ModuleType:
    """The compiled module, imported on first use: importing this one (the robot's simulation
    does) should not load numba before a console has drawn its first frame."""
    from . import _sight

    return _sight


def visible(blocked: np.ndarray, a: tuple[float, float], b: tuple[float, float], *, compiled: bool = True) -> bool:
    """Does the segment from ``a`` to ``b`` (fractional pixels) cross only cells free in ``blocked``?"""
    _sight = _kernels()
    fn = _sight.visible if compiled else _sight.visible.py_func
    return bool(fn(np.ascontiguousarray(blocked, dtype=np.bool_), float(a[0]), float(a[1]), float(b[0]), float(b[1])))


def waypoints(blocked: np.ndarray, cells: np.ndarray, start: tuple[float, float]) -> np.ndarray:
    """(K, 2) fractional pixels: from ``start`` along the cells' centres, pulled taut through
    free cells; the first waypoint is the first one after ``start``, the last the last cell's centre."""
    centres = cells.astype(np.float64) + 0.5
    grid = np.ascontiguousarray(blocked, dtype=np.bool_)
    index = _kernels().pull(grid, centres[:, 0].copy(), centres[:, 1].copy(), float(start[0]), float(start[1]))
    return np.asarray(centres[index])

"""A simulated laser range finder, like the paper's Hokuyo UHG-08LX, cast against a map.

About 0.36 degrees between beams, up to 8 m, and noise within 30 mm up to 1 m and within 3 % of
the distance beyond (modelled as a Gaussian with a third of that as its standard deviation,
clipped to the bound). Each beam walks the grid cell by cell (Amanatides and Woo's traversal,
compiled by numba), so the range is exact to the cell boundary rather than to a sampling step.
Occupied and unknown cells stop a beam: unknown space in a map is where no scan got through.
Seeded, so a scan is repeatable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..jit_cache import njit
from ..maps.grid import OccupancyGrid


@dataclass(frozen=True)
class LaserModel:
    """Beam geometry and noise. Angles in radians, distances in metres."""

    fov: float = math.radians(270.0)
    increment: float = math.radians(0.36)
    max_range: float = 8.0
    near_noise: float = 0.030  # bound on the error up to 1 m
    far_noise: float = 0.03  # bound on the error beyond 1 m, as a fraction of the distance

    @property
    def beams(self) -> int:
        return int(round(self.fov / self.increment)) + 1

    def angles(self) -> np.ndarray:
        """Beam angles relative to the heading, from -fov/2 to +fov/2."""
        return -self.fov / 2.0 + self.increment * np.arange(self.beams)


UHG_08LX = LaserModel()


@dataclass(frozen=True, eq=False)
class Scan:
    """One sweep: the pose it was taken from (map-frame metres, y up) and a range per beam."""

    x: float
    y: float
    theta: float
    angles: np.ndarray  # relative to theta
    ranges: np.ndarray  # metres; max_range where nothing was hit
    max_range: float

    def hits(self) -> np.ndarray:
        """(N, 2) map-frame metres of the points where beams hit something."""
        hit = self.ranges < self.max_range
        a = self.theta + self.angles[hit]
        r = self.ranges[hit]
        return np.column_stack([self.x + r * np.cos(a), self.y + r * np.sin(a)])


@njit(cache=True, nogil=True)
def _cast(
    opaque: np.ndarray,
    height: int,
    res: float,
    ox: float,
    oy: float,
    angles: np.ndarray,
    max_range: float,
    out: np.ndarray,
) -> None:
    """For each beam from (ox, oy) (map-frame metres) at the given absolute angles, the
    distance to the first opaque cell, walking cells in the order the ray crosses them."""
    h, w = opaque.shape
    for i in range(angles.shape[0]):
        dx = math.cos(angles[i])
        dy = -math.sin(angles[i])  # pixel rows grow downward
        px = ox / res
        py = height - oy / res
        cx = int(math.floor(px))
        cy = int(math.floor(py))
        step_x = 1 if dx > 0 else -1
        step_y = 1 if dy > 0 else -1
        t_dx = abs(1.0 / dx) if dx != 0 else 1e30
        t_dy = abs(1.0 / dy) if dy != 0 else 1e30
        if dx > 0:
            t_x = (cx + 1 - px) * t_dx
        elif dx < 0:
            t_x = (px - cx) * t_dx
        else:
            t_x = 1e30
        if dy > 0:
            t_y = (cy + 1 - py) * t_dy
        elif dy < 0:
            t_y = (py - cy) * t_dy
        else:
            t_y = 1e30
        limit = max_range / res
        distance = max_range
        t = 0.0
        while t <= limit:
            if cx < 0 or cy < 0 or cx >= w or cy >= h:
                break
            if opaque[cy, cx]:
                distance = t * res
                break
            if t_x < t_y:
                t = t_x
                t_x += t_dx
                cx += step_x
            else:
                t = t_y
                t_y += t_dy
                cy += step_y
        out[i] = min(distance, max_range)


def scan(
    grid: OccupancyGrid,
    x: float,
    y: float,
    theta: float,
    *,
    model: LaserModel = UHG_08LX,
    rng: np.random.Generator | None = None,
    opaque: np.ndarray | None = None,
) -> Scan:
    """Cast every beam from (x, y, theta), in map-frame metres with y up (see ``simulate``).

    ``rng`` adds the sensor's noise (None: exact ranges); ``opaque`` defaults to the map's
    occupied and unknown cells."""
    if opaque is None:
        opaque = (grid.data >= 100) | (grid.data < 0)
    angles = model.angles()
    ranges = np.empty(len(angles))
    _cast(
        np.ascontiguousarray(opaque, dtype=np.uint8),
        grid.height,
        grid.resolution,
        x,
        y,
        theta + angles,
        model.max_range,
        ranges,
    )
    if rng is not None:
        hit = ranges < model.max_range
        bound = np.where(ranges <= 1.0, model.near_noise, model.far_noise * ranges)
        noise = np.clip(rng.normal(0.0, bound / 3.0), -bound, bound)
        ranges = np.where(hit, np.clip(ranges + noise, 0.0, model.max_range), ranges)
    return Scan(x, y, theta, angles, ranges, model.max_range)


def hits_in_pixels(grid: OccupancyGrid, px: float, py: float, theta: float) -> np.ndarray:
    """(N, 2) fractional pixels where an exact scan from pixel (px, py) hits, for drawing."""
    hits = scan(grid, *grid.pixel_to_map(px, py), theta).hits()
    return np.column_stack(grid.map_to_pixel(hits[:, 0], hits[:, 1]))

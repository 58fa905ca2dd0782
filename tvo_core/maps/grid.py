"""The occupancy grid: ROS cell values plus resolution and origin, and the pixel/world transforms.

Cells hold the values a ROS ``nav_msgs/OccupancyGrid`` would: -1 unknown, 0 free, 100 occupied,
and 1..99 for ``scale``/``raw`` maps. The array is indexed ``data[y, x]`` with the paper's pixel
convention: x is the column, y the row, (0, 0) the top-left pixel of the image. ROS stores rows
bottom-up; we keep the image's orientation so pixel coordinates match what operators see.
"""

from __future__ import annotations

import functools
import hashlib
import math
from dataclasses import dataclass, field
from typing import TypeVar

import numpy as np

#: A coordinate: one float, or an array of them (the transforms work on both).
Coord = TypeVar("Coord", float, np.ndarray)

FREE = 0
OCCUPIED = 100
UNKNOWN = -1


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """An occupancy grid with its geometry. ``data`` is int8, shape (height, width), read-only."""

    data: np.ndarray
    resolution: float
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    source: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if self.data.ndim != 2 or self.data.dtype != np.int8:
            raise ValueError("grid data must be a 2-D int8 array")
        self.data.flags.writeable = False

    @functools.cached_property
    def fingerprint(self) -> bytes:
        """What this map is, for the memos keyed by it (a body, a walking site): a digest of its
        cells with its shape, resolution and origin. Worked out once: the cells are read-only."""
        digest = hashlib.sha256(repr((self.shape, self.resolution, self.origin)).encode())
        digest.update(self.data.tobytes())
        return digest.digest()

    @property
    def width(self) -> int:
        return int(self.data.shape[1])

    @property
    def height(self) -> int:
        return int(self.data.shape[0])

    @property
    def shape(self) -> tuple[int, int]:
        return self.data.shape

    def counts(self) -> dict[str, int]:
        """Free / occupied / unknown cell counts; 1..99 cells are counted as ``partial``."""
        values = np.bincount(self.data.view(np.uint8).ravel(), minlength=256)
        free = int(values[FREE])
        occupied = int(values[OCCUPIED])
        unknown = int(values[255])
        partial = int(values[1:OCCUPIED].sum())
        return {"free": free, "occupied": occupied, "unknown": unknown, "partial": partial}

    def blocked(self, *, allow_unknown: bool = False, lethal: int = OCCUPIED) -> np.ndarray:
        """Cells a robot may not enter: ``>= lethal`` and, unless allowed, unknown.

        Values 1..99 (scale and raw maps) are traversable, as in Nav2's static layer with its
        default ``lethal_cost_threshold`` of 100; pass a lower ``lethal`` to be stricter.
        """
        if not allow_unknown and 0 < lethal <= 128:
            # Read as uint8, unknown (-1..-128) is 128..255: one comparison covers both, in one pass.
            return self.data.view(np.uint8) >= lethal
        blocked = self.data >= lethal
        if not allow_unknown:
            blocked |= self.data < 0
        return blocked

    def contains(self, x: int, y: int) -> bool:
        return 0 <= x < self.width and 0 <= y < self.height

    # --- pixel <-> world (ROS: origin is the pose of the lower-left pixel's corner, y up) ---

    def pixel_to_map(self, px: Coord, py: Coord) -> tuple[Coord, Coord]:
        """Map-frame metres of fractional pixels: x to the right, y up, from the image's
        lower-left corner (the ROS map frame before its origin is applied). Arrays work too."""
        return px * self.resolution, (self.height - py) * self.resolution

    def map_to_pixel(self, mx: Coord, my: Coord) -> tuple[Coord, Coord]:
        """Fractional pixels of map-frame metres; the inverse of :meth:`pixel_to_map`."""
        return mx / self.resolution, self.height - my / self.resolution

    def pixel_to_world(self, px: float, py: float) -> tuple[float, float]:
        """World metres of a fractional pixel position (cell (i, j) covers [i, i+1) x [j, j+1))."""
        ox, oy, yaw = self.origin
        u, v = self.pixel_to_map(px, py)
        c, s = math.cos(yaw), math.sin(yaw)
        return ox + c * u - s * v, oy + s * u + c * v

    def world_to_pixel(self, wx: float, wy: float) -> tuple[float, float]:
        """Fractional pixel position of a world point; floor it to get the cell."""
        ox, oy, yaw = self.origin
        dx, dy = wx - ox, wy - oy
        c, s = math.cos(yaw), math.sin(yaw)
        return self.map_to_pixel(c * dx + s * dy, -s * dx + c * dy)

    def cell_centre_world(self, x: int, y: int) -> tuple[float, float]:
        return self.pixel_to_world(x + 0.5, y + 0.5)

    def with_data(self, data: np.ndarray) -> "OccupancyGrid":
        """The same geometry over other cell values (e.g. an exported or merged map)."""
        return OccupancyGrid(np.ascontiguousarray(data, dtype=np.int8), self.resolution, self.origin, self.source)

"""A schedule's state at an instant as ROS maps, so an unmodified ROS stack obeys it.

* keepout mask, for Nav2's keepout filter: closure cells occupied (lethal), every other cell
  unknown. ``KeepoutFilter::process`` skips unknown mask cells and writes every other value over
  the costmap (over ``NO_INFORMATION`` too), so an unknown background leaves the robot's costmap
  exactly as it was outside the closures; a free background would have made all unknown space
  free. Closures may be grown by a robot's radius (``grow_m``, the rule of tvo's planner), since
  filters run after inflation and otherwise keep only the robot's centre out.
* effective map: the base map with the active closures merged in, as a ``map_server`` map (what
  the paper proposes): the robot's planner sees them as walls, and its inflation layer inflates
  them as it inflates walls.
"""

from __future__ import annotations

import os
from datetime import datetime, tzinfo
from pathlib import Path
from typing import Sequence

import numpy as np

from ..maps.grid import OCCUPIED, UNKNOWN, OccupancyGrid
from ..maps.mapio import save_map
from ..planning.footprint import grown_mask
from ..schedules.closure import Closure
from ..schedules.timeline import active


def closure_cells(grid: OccupancyGrid, closures: Sequence[Closure], grow_m: float = 0.0) -> np.ndarray:
    """The cells ``closures`` close on ``grid``, grown by ``grow_m`` metres (0: as drawn); slow
    zones close none (they are the speed mask's, :mod:`.speed_mask`)."""
    return grown_mask(grid.shape, [c.shape for c in closures if c.is_keepout], grow_m / grid.resolution)


def keepout_mask(grid: OccupancyGrid, closures: Sequence[Closure], *, grow_m: float = 0.0) -> OccupancyGrid:
    """Closure cells occupied, every other cell unknown (the keepout filter leaves those alone)."""
    cells = closure_cells(grid, closures, grow_m)
    return grid.with_data(np.where(cells, OCCUPIED, UNKNOWN).astype(np.int8))


def effective_map(grid: OccupancyGrid, closures: Sequence[Closure]) -> OccupancyGrid:
    """The base map with the closure cells occupied; every other cell as the map has it."""
    data = grid.data.copy()
    data[closure_cells(grid, closures)] = OCCUPIED
    return grid.with_data(data)


def export_at(
    grid: OccupancyGrid,
    closures: Sequence[Closure],
    at: datetime,
    tz: tzinfo,
    prefix: str | os.PathLike[str],
    *,
    effective: bool = False,
    grow_m: float = 0.0,
) -> tuple[Path, Path, tuple[str, ...]]:
    """Write ``PREFIX.yaml`` / ``PREFIX.pgm`` for the closures active at ``at``."""
    now_active = tuple(c for c in active(closures, at, tz) if c.is_keepout)
    out = effective_map(grid, now_active) if effective else keepout_mask(grid, now_active, grow_m=grow_m)
    meta, image = save_map(out, prefix)
    return meta, image, tuple(c.id for c in now_active)

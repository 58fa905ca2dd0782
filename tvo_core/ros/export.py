"""Exporting a schedule's state at an instant as ROS maps, so an unmodified ROS stack obeys it.

* keepout mask: closure cells occupied, everything else free — for Nav2's keepout filter
  (``KeepoutFilter`` with a ``filter_mask_server``); the mask changes only with the schedule.
* effective map: the base map with the active closures merged in, as a ``map_server`` map —
  what the paper proposes: the robot's unmodified global planner simply sees obstacles.
"""

from __future__ import annotations

import os
from datetime import datetime, tzinfo
from pathlib import Path
from typing import Sequence

import numpy as np

from ..maps.grid import FREE, OCCUPIED, OccupancyGrid
from ..maps.mapio import save_map
from ..schedules.closure import Closure
from ..schedules.merge import closure_mask
from ..schedules.timeline import active


def keepout_mask(grid: OccupancyGrid, closures: Sequence[Closure]) -> OccupancyGrid:
    mask = closure_mask(grid.shape, closures)
    return grid.with_data(np.where(mask, OCCUPIED, FREE).astype(np.int8))


def effective_map(grid: OccupancyGrid, closures: Sequence[Closure]) -> OccupancyGrid:
    mask = closure_mask(grid.shape, closures)
    data = grid.data.copy()
    data[mask] = OCCUPIED
    return grid.with_data(data)


def export_at(
    grid: OccupancyGrid,
    closures: Sequence[Closure],
    at: datetime,
    tz: tzinfo,
    prefix: str | os.PathLike,
    *,
    effective: bool = False,
) -> tuple[Path, Path, tuple[str, ...]]:
    """Write ``PREFIX.yaml`` / ``PREFIX.pgm`` for the closures active at ``at``."""
    now_active = active(closures, at, tz)
    out = effective_map(grid, now_active) if effective else keepout_mask(grid, now_active)
    meta, image = save_map(out, prefix)
    return meta, image, tuple(c.id for c in now_active)

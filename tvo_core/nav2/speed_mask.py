"""A schedule's slow zones at an instant as Nav2's speed filter mask, so an unmodified Nav2 slows.

``SpeedFilter`` (``nav2_costmap_2d/plugins/costmap_filters/speed_filter.cpp``) reads the mask
cell under the robot's centre: 0 means no limit, -1 (unknown) is an error, and any other value
``v`` is the limit ``v * multiplier + base``, in percent of the maximum speed or in m/s by the
filter info's ``type`` (``SPEED_FILTER_PERCENT`` = 1, ``SPEED_FILTER_ABSOLUTE`` = 2). tvo writes
the values themselves (``mode: raw``: each pixel's value is the cell's, under both map rules)
with ``base`` 0 and a fixed ``multiplier`` per unit, so the mask's values are the limits:

* percent: multiplier 1, the value is the percentage (1-99);
* m/s: multiplier 0.01, the value is the limit in hundredths of a m/s (1-100: 0.01-1.00 m/s).

Zones grow as the keepout mask's closures do (``grow_m``: the robot's radius, since the filter
reads the centre); overlapping zones give the lowest limit. Keepout closures are not in it: the
keepout mask keeps the robot out of them.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from datetime import datetime, tzinfo
from pathlib import Path
from typing import Sequence

import numpy as np

from ..maps.grid import OccupancyGrid
from ..maps.mapio import save_map
from ..planning.footprint import grown_mask
from ..schedules.closure import Closure
from ..schedules.speed_limit import SpeedLimit, Unit
from ..schedules.timeline import active

SPEED_FILTER_PERCENT, SPEED_FILTER_ABSOLUTE = 1, 2
NO_LIMIT, UNKNOWN = 0, -1


@dataclass(frozen=True)
class SpeedEncoding:
    """The filter info a speed mask is read with: ``type``, ``base`` and ``multiplier``."""

    type: int
    base: float
    multiplier: float

    @property
    def percent(self) -> bool:
        return self.type == SPEED_FILTER_PERCENT

    def value_of(self, limit: SpeedLimit) -> int:
        """The mask value whose limit is ``limit`` (exact: limits have a whole step)."""
        return int(round((limit.value - self.base) / self.multiplier))

    def as_params(self) -> dict[str, float | int]:
        return {"type": self.type, "base": self.base, "multiplier": self.multiplier}


PERCENT = SpeedEncoding(SPEED_FILTER_PERCENT, 0.0, 1.0)
ABSOLUTE = SpeedEncoding(SPEED_FILTER_ABSOLUTE, 0.0, 0.01)


def encoding_for(unit: Unit) -> SpeedEncoding:
    return PERCENT if unit == "%" else ABSOLUTE


def schedule_unit(closures: Sequence[Closure]) -> Unit:
    """The unit a schedule's limits are in (``tvo check`` sees they share one); m/s when none."""
    return next((c.limit.unit for c in closures if c.limit is not None), "m/s")


def speed_mask(
    grid: OccupancyGrid, zones: Sequence[Closure], encoding: SpeedEncoding, *, grow_m: float = 0.0
) -> OccupancyGrid:
    """The mask for ``zones`` (closures without a limit are left out): each zone's value over its
    cells (grown by ``grow_m``), the lowest where they overlap, 0 (no limit) everywhere else."""
    values = np.zeros(grid.shape, np.int16)
    for zone in zones:
        if zone.limit is None:
            continue
        cells = grown_mask(grid.shape, [zone.shape], grow_m / grid.resolution)
        value = encoding.value_of(zone.limit)
        values[cells] = np.where(values[cells] == NO_LIMIT, value, np.minimum(values[cells], value))
    return grid.with_data(values.astype(np.int8))


def export_speed_at(
    grid: OccupancyGrid,
    closures: Sequence[Closure],
    at: datetime,
    tz: tzinfo,
    prefix: str | os.PathLike[str],
    *,
    grow_m: float = 0.0,
) -> tuple[Path, Path, tuple[str, ...], SpeedEncoding]:
    """Write ``PREFIX.yaml`` / ``PREFIX.pgm``, the speed mask of the slow zones active at ``at``."""
    zones = [c for c in active(closures, at, tz) if c.limit is not None]
    encoding = encoding_for(schedule_unit(closures))
    meta, image = save_map(speed_mask(grid, zones, encoding, grow_m=grow_m), prefix, raw=True)
    return meta, image, tuple(c.id for c in zones), encoding

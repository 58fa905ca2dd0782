"""Points as operators type them: pixels ``X,Y``, metres ``3.5m,-2m``, or a named place."""

from __future__ import annotations

import math
import re

from ..errors import PointError
from ..maps.grid import OccupancyGrid
from ..maps.polygon import MAX_COORDINATE

_PLAIN_NUMBER = re.compile(r"^[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?$")


def parse_point(
    text: str, grid: OccupancyGrid, places: dict[str, tuple[int, int]] | None = None, what: str = "point"
) -> tuple[int, int]:
    """Pixel cell of ``text``: ``X,Y`` (pixels), ``Xm,Ym`` (world metres) or a place name."""
    raw = text.strip()
    places = places or {}
    if raw in places and "," not in raw:  # a comma makes it a point: X,Y or Xm,Ym (tvo check warns)
        return places[raw]
    if "," not in raw:  # a name typed without the spaces round it in the file
        trimmed = {name.strip(): cell for name, cell in places.items()}
        if raw in trimmed:
            return trimmed[raw]
    parts = [p.strip() for p in raw.split(",")]
    if len(parts) != 2 or not all(parts):
        known = f"; known places: {', '.join(sorted(places))}" if places else ""
        raise PointError(f"{what} {text!r}: expected X,Y in pixels, Xm,Ym in metres or a place name{known}")
    metres = [p.lower().endswith("m") for p in parts]
    if any(metres) and not all(metres):
        raise PointError(f"{what} {text!r}: give both coordinates in pixels or both in metres (e.g. 3.5m,-2m)")
    numbers = [p[:-1] if m else p for p, m in zip(parts, metres)]
    if not all(_PLAIN_NUMBER.match(n) for n in numbers):  # not 1_0, not Arabic-Indic digits, not nan
        raise PointError(f"{what} {text!r}: coordinates must be plain numbers like 12, -3.5 or 1e2")
    values = [float(n) for n in numbers]
    if not all(math.isfinite(v) for v in values):
        raise PointError(f"{what} {text!r}: coordinates must be finite")
    if all(metres):
        px, py = grid.world_to_pixel(values[0], values[1])
        if not (abs(px) <= MAX_COORDINATE and abs(py) <= MAX_COORDINATE):  # inf and nan included
            raise PointError(
                f"{what} {text!r}: that point lies beyond any map ({grid.width} x {grid.height} pixels here)"
            )
        return int(math.floor(px)), int(math.floor(py))
    if not all(v.is_integer() for v in values):
        raise PointError(f"{what} {text!r}: pixel coordinates must be whole numbers (add 'm' for metres)")
    return int(values[0]), int(values[1])

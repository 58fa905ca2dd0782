"""Closures as parameters for Nav2's Vector Object server (``nav2_map_server``'s
``vector_object_server``), which rasterises polygons into an OccupancyGrid for a costmap filter.

Every active closure becomes one closed polygon in the map frame, in metres (a rect as its four
corners), through the map's origin and yaw, so a site may feed either this file or the raster
keepout mask to its Keepout Filter. Reading the file back (:func:`read_vector_objects`) gives
polygons in map pixels that cover the same cells as the schedule (the round trip is tested).
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any, Sequence

import yaml

from ..errors import ReadError
from ..maps.geometry import Rect
from ..maps.grid import OccupancyGrid
from ..maps.polygon import Polygon, Shape
from ..reading import MAX_SCHEDULE_BYTES, read_regular
from ..safe_write import atomic_write
from ..schedules.closure import Closure

NODE = "vector_object_server"
SNAP = 6  # decimals kept when reading back: undoes the round trip's floating-point dust


def _corners(shape: Shape) -> tuple[tuple[float, float], ...]:
    if isinstance(shape, Rect):
        return ((shape.x1, shape.y1), (shape.x2, shape.y1), (shape.x2, shape.y2), (shape.x1, shape.y2))
    return shape.vertices


def shape_name(closure_id: str, taken: set[str]) -> str:
    """A ROS parameter name for the closure: letters, digits and underscores, unique."""
    base = "closure_" + re.sub(r"[^A-Za-z0-9_]", "_", closure_id)
    name, n = base, 2
    while name in taken:
        name, n = f"{base}_{n}", n + 1
    taken.add(name)
    return name


def vector_objects(grid: OccupancyGrid, closures: Sequence[Closure], *, topic: str = "vo_map") -> dict[str, Any]:
    """The ``ros__parameters`` of a Vector Object server that draws ``closures`` on ``grid``'s frame."""
    taken: set[str] = set()
    shapes: dict[str, dict[str, Any]] = {}
    for closure in closures:
        points: list[float] = []
        for px, py in _corners(closure.shape):
            points.extend(float(v) for v in grid.pixel_to_world(px, py))
        shapes[shape_name(closure.id, taken)] = {
            "type": "polygon",
            "frame_id": "map",
            "closed": True,
            "value": 100,
            "points": points,
        }
    params: dict[str, Any] = {
        "map_topic": topic,
        "global_frame_id": "map",
        "resolution": float(grid.resolution),
        "default_value": 0,
        "overlay_type": 1,  # OVERLAY_MAX: overlapping closures stay closed
        "shapes": list(shapes),
        **shapes,
    }
    return {NODE: {"ros__parameters": params}}


def write_vector_objects(grid: OccupancyGrid, closures: Sequence[Closure], path: str | os.PathLike) -> Path:
    text = "# tvo: the active closures for nav2_map_server's vector_object_server\n"
    text += yaml.safe_dump(vector_objects(grid, closures), sort_keys=False, default_flow_style=None)
    out = Path(path)
    atomic_write(out, text.encode("utf-8"), check=False, backup=False)  # an export: replaced, as the mask is
    return out


def read_vector_objects(path: str | os.PathLike, grid: OccupancyGrid) -> list[Polygon]:
    """The polygons a Vector Object parameter file holds, back in ``grid``'s pixels."""
    data = yaml.safe_load(read_regular(Path(path), MAX_SCHEDULE_BYTES))
    try:
        params = data[NODE]["ros__parameters"]
        out = []
        for name in params["shapes"]:
            flat = params[name]["points"]
            pairs = zip(flat[0::2], flat[1::2])
            out.append(
                Polygon(tuple((round(x, SNAP), round(y, SNAP)) for x, y in (grid.world_to_pixel(*p) for p in pairs)))
            )
    except (KeyError, TypeError, IndexError) as exc:
        raise ReadError(Path(path), f"not a vector_object_server parameter file ({exc})") from None
    return out

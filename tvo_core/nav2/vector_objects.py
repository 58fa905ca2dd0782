"""Closures as parameters for Nav2's Vector Object server (``nav2_map_server``'s
``vector_object_server``, Lyrical and Rolling), which rasterises polygons into an OccupancyGrid
that a costmap filter reads in place of the raster keepout mask.

The server puts its grid's origin at the shapes' lower bounds, keeps points as float32 and fills
the cells whose centre a ray crossing puts inside (``vector_object_server.cpp``,
``vector_object_shapes.cpp``). So a closure is exported as the outline of the cells tvo closes
(:mod:`.outline`), on cell corners in the costmap's frame (the map's origin, without its yaw:
costmaps ignore it), which that rule fills exactly: the same cells as the raster mask, for rects,
polygons and closures grown by a robot's radius alike. Everything else in the server's grid is
unknown (``default_value: -1``), which the keepout filter skips, so the robot's costmap keeps
what it knew there. With nothing active, ``shapes`` is left out (an empty list has no type for
rclcpp's parameter parser and the server would not start).
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import yaml

from ..errors import ExportError, ReadError
from ..maps.grid import OCCUPIED, UNKNOWN, OccupancyGrid
from ..maps.polygon import Polygon
from ..planning.footprint import grown_window
from ..reading import MAX_SCHEDULE_BYTES, read_regular
from ..safe_write import atomic_write
from ..schedules.closure import Closure
from .outline import outline
from .params_yaml import ros_yaml

NODE = "vector_object_server"
SNAP = 6  # decimals kept when reading back: undoes the round trip's floating-point dust
#: Decimals written (micrometres): clean numbers, and far finer than the float32 the server keeps.
DECIMALS = 6
#: The server's overlay rules (``OverlayType``); tvo asks for the highest value where shapes meet.
OVERLAY_MAX = 1


def corner_to_world(grid: OccupancyGrid, px: float, py: float) -> tuple[float, float]:
    """World metres of a pixel corner as a Nav2 costmap places it: the origin's x and y, no yaw."""
    ox, oy, _ = grid.origin
    return ox + px * grid.resolution, oy + (grid.height - py) * grid.resolution


def world_to_corner(grid: OccupancyGrid, wx: float, wy: float) -> tuple[float, float]:
    ox, oy, _ = grid.origin
    return (wx - ox) / grid.resolution, grid.height - (wy - oy) / grid.resolution


def shape_name(closure_id: str, taken: set[str]) -> str:
    """A ROS parameter name for the closure: letters, digits and underscores, unique."""
    base = "closure_" + re.sub(r"[^A-Za-z0-9_]", "_", closure_id)
    name, n = base, 2
    while name in taken:
        name, n = f"{base}_{n}", n + 1
    taken.add(name)
    return name


def _points(grid: OccupancyGrid, closure: Closure, grow_m: float) -> list[float]:
    """The closure's outline as the server's flat ``points`` list; [] if it covers no cell."""
    rows, cols, mask = grown_window(grid.shape, closure.shape, grow_m / grid.resolution)
    corners = outline(mask, offset=(cols.start, rows.start))
    exact = [float(v) for px, py in corners for v in corner_to_world(grid, px, py)]
    flat = [round(v, DECIMALS) for v in exact]
    if flat:
        stored = np.asarray(flat, np.float32).astype(np.float64)
        worst = float(np.max(np.abs(stored - np.asarray(exact))))
        if worst > grid.resolution / 8:
            raise ExportError(
                f"closure {closure.id!r}: the Vector Object server keeps points as float32, which moves this "
                f"closure's corners by up to {worst:.3g} m at these coordinates (more than an eighth of a "
                f"{grid.resolution} m cell); use the raster keepout mask"
            )
    return flat


def vector_objects(
    grid: OccupancyGrid, closures: Sequence[Closure], *, topic: str = "vo_map", grow_m: float = 0.0
) -> dict[str, Any]:
    """The ``ros__parameters`` of a Vector Object server that closes ``closures`` (grown by
    ``grow_m`` metres, the rule of tvo's planner) on ``grid``'s cells, and nothing else."""
    taken: set[str] = set()
    shapes: dict[str, dict[str, Any]] = {}
    for closure in closures:
        points = _points(grid, closure, grow_m)
        if points:
            shapes[shape_name(closure.id, taken)] = {
                "type": "polygon",
                "frame_id": "map",
                "closed": True,
                "value": OCCUPIED,
                "points": points,
            }
    params: dict[str, Any] = {
        "map_topic": topic,
        "global_frame_id": "map",
        "resolution": float(grid.resolution),
        "default_value": UNKNOWN,
        "overlay_type": OVERLAY_MAX,
    }
    if shapes:
        params["shapes"] = list(shapes)
        params.update(shapes)
    return {NODE: {"ros__parameters": params}}


def vector_objects_text(grid: OccupancyGrid, closures: Sequence[Closure], *, grow_m: float = 0.0) -> str:
    """The parameter file's text (made before anything is written: it may refuse)."""
    text = "# tvo: the active closures for nav2_map_server's vector_object_server\n"
    return text + ros_yaml(vector_objects(grid, closures, grow_m=grow_m))


def write_vector_objects(
    grid: OccupancyGrid, closures: Sequence[Closure], path: str | os.PathLike[str], *, grow_m: float = 0.0
) -> Path:
    return write_text(vector_objects_text(grid, closures, grow_m=grow_m), path)


def write_text(text: str, path: str | os.PathLike[str]) -> Path:
    out = Path(path)
    atomic_write(out, text.encode("utf-8"), check=False, backup=False)  # an export: replaced, as the mask is
    return out


def read_vector_objects(path: str | os.PathLike[str], grid: OccupancyGrid) -> list[Polygon]:
    """The polygons a Vector Object parameter file holds, back in ``grid``'s pixel corners."""
    data = yaml.safe_load(read_regular(Path(path), MAX_SCHEDULE_BYTES))
    try:
        params = data[NODE]["ros__parameters"]
        out = []
        for name in params.get("shapes", []):
            flat = params[name]["points"]
            pairs = zip(flat[0::2], flat[1::2])
            out.append(
                Polygon(tuple((round(x, SNAP), round(y, SNAP)) for x, y in (world_to_corner(grid, *p) for p in pairs)))
            )
    except (KeyError, TypeError, IndexError, AttributeError) as exc:
        raise ReadError(Path(path), f"not a vector_object_server parameter file ({exc})") from None
    return out

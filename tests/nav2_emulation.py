"""Nav2's own code paths, emulated for the tests from its sources, statement by statement.

Read at ros-navigation/navigation2 (the commits below). Each function follows the C++ it names;
where tvo's code is table-driven and banded, these work on whole arrays, pixel by pixel in
effect, so a mistake in either shows as a difference. GraphicsMagick's grey conversion is
emulated from GraphicsMagick 1.3.40 (``magick/colorspace.c``, Q16) and checked against the real
library by ``tests/oracles/gm_grey.cpp`` where it can be built.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: The commits read. ``loadMapFromFile`` is the same text on jazzy (from 1.3.7, 803e7b810),
#: kilted, lyrical and main; humble's is the same text as jazzy's up to 1.3.6 (7e31b889d).
COMMITS = {
    "humble": "3c3db59d6969d8ecee8e68468693d006397f4a0c",
    "jazzy": "f4108e5b1c2bce804a1aa0c7be6673a8eb4a1501",
    "kilted": "71a1d84f49dc48e226c96619188ee12054824ff3",
    "lyrical": "aa3dab8da45be5f899342f2f9002189aa4874a90",
    "main": "a3a97043ee93d92fe8d70ec56d183933169beb1c",
}

OCC_GRID_UNKNOWN, OCC_GRID_FREE, OCC_GRID_OCCUPIED = -1, 0, 100
MAX_RGB = 65535  # GraphicsMagick Q16
NO_INFORMATION, LETHAL_OBSTACLE, FREE_SPACE = 255, 254, 0


@dataclass(frozen=True)
class Magick:
    """An image as GraphicsMagick holds it: 16-bit quanta, alpha (255 * 257 = opaque), matte."""

    red: np.ndarray
    green: np.ndarray
    blue: np.ndarray
    alpha: np.ndarray  # MaxRGB - opacity
    matte: bool
    is_grayscale: bool


def read_magick(path: Path) -> Magick:
    from PIL import Image

    from tvo_core.maps.mapio import expanded  # decoding (Pillow's part), not Nav2's rules

    with Image.open(path) as opened:
        image = expanded(opened)
        mode = image.mode
        a = np.asarray(image).astype(np.int64)
    if mode in ("I;16", "I;16B", "I;16L", "I"):
        q = np.clip(a, 0, 65535)
        return Magick(q, q, q, np.full(q.shape, MAX_RGB), False, True)
    if mode == "L":
        q = a * 257
        return Magick(q, q, q, np.full(q.shape, MAX_RGB), False, True)
    if mode == "LA":
        q = a[..., 0] * 257
        return Magick(q, q, q, a[..., 1] * 257, True, True)
    r, g, b = a[..., 0] * 257, a[..., 1] * 257, a[..., 2] * 257
    alpha = a[..., 3] * 257 if mode == "RGBA" else np.full(r.shape, MAX_RGB)
    return Magick(r, g, b, alpha, mode == "RGBA", False)


def gm_grayscale_char(img: Magick) -> np.ndarray:
    """``gray.type(GrayscaleType)`` then ``write(..., "I", CharPixel, ...)``: SetImageType ->
    TransformColorspace(GRAYColorspace) -> XYZTransformPackets with Rec. 601 float tables
    (skipped when the image is grey already), then ScaleQuantumToChar (quantum / 257)."""
    if img.is_grayscale:
        quantum = img.red
    else:
        x = np.float32(0.299) * img.red.astype(np.float32)
        y = np.float32(0.587) * img.green.astype(np.float32)
        z = np.float32(0.114) * img.blue.astype(np.float32)
        r = ((x + y) + z) + np.float32(0.0)  # float + float + float + primary_info (0)
        r = r.astype(np.float64)
        r = np.where(r < 0.0, 0.0, np.where(r > 65535.0, 65535.0, r + 0.5))
        quantum = np.floor(r).astype(np.int64)
    return (quantum // 257).astype(np.uint8)


def load_humble(img: Magick, mode: str, negate: bool, occupied_thresh: float, free_thresh: float) -> np.ndarray:
    """``loadMapFromFile`` at humble: the per-pixel loop (image rows, not yet flipped)."""
    channels = [img.red.astype(np.float64), img.green.astype(np.float64), img.blue.astype(np.float64)]
    if mode == "trinary" and img.matte:
        channels.append(img.alpha.astype(np.float64))  # MaxRGB - alphaQuantum() (opacity)
    total = np.zeros_like(channels[0])
    for c in channels:
        total = total + c
    shade = (total / len(channels)) / MAX_RGB  # ColorGray::scaleQuantumToDouble
    occ = shade if negate else 1.0 - shade
    out = np.empty(shade.shape, np.int8)
    if mode == "trinary":
        out[:] = OCC_GRID_UNKNOWN
        out[occ < free_thresh] = OCC_GRID_FREE
        out[occupied_thresh < occ] = OCC_GRID_OCCUPIED
    elif mode == "scale":
        with np.errstate(over="ignore"):
            value = np.rint((occ - free_thresh) / (occupied_thresh - free_thresh) * 100.0)
        out[:] = np.clip(value, -128, 127).astype(np.int8)
        out[occ < free_thresh] = OCC_GRID_FREE
        out[occupied_thresh < occ] = OCC_GRID_OCCUPIED
        out[img.alpha != MAX_RGB] = OCC_GRID_UNKNOWN  # alphaQuantum() != OpaqueOpacity
    else:  # raw
        percent = np.floor(shade * 255 + 0.5)  # std::round of a non-negative value
        out[:] = OCC_GRID_UNKNOWN
        keep = (percent >= OCC_GRID_FREE) & (percent <= OCC_GRID_OCCUPIED)
        out[keep] = percent[keep].astype(np.int8)
    return out


def load_current(img: Magick, mode: str, negate: bool, occupied_thresh: float, free_thresh: float) -> np.ndarray:
    """``loadMapFromFile`` from jazzy 1.3.7 on: Eigen over the grey image (not yet flipped)."""
    gray_matrix = gm_grayscale_char(img)
    if mode in ("trinary", "scale"):
        normalized = gray_matrix.astype(np.float32) / np.float32(255.0)
        if not negate:
            normalized = np.float32(1.0) - normalized
        occupied = normalized >= np.float32(occupied_thresh)  # Eigen: the scalar as the array's float
        free = normalized <= np.float32(free_thresh)
        result = np.full(gray_matrix.shape, OCC_GRID_UNKNOWN, np.int8)
        result[occupied] = OCC_GRID_OCCUPIED
        result[free] = OCC_GRID_FREE
        if mode == "scale":
            in_between = (normalized > np.float32(free_thresh)) & (normalized < np.float32(occupied_thresh))
            with np.errstate(divide="ignore", invalid="ignore"):  # equal thresholds: no cell is in between
                scaled = (
                    (normalized - np.float32(free_thresh)) / np.float32(occupied_thresh - free_thresh) * np.float32(100)
                )
            scaled = scaled.astype(np.float32).astype(np.float64)
            rounded = np.sign(scaled) * np.floor(np.abs(scaled) + 0.5)  # std::round
            result[in_between] = rounded[in_between].astype(np.int64).astype(np.int8)
        if img.matte:
            alpha_char = img.alpha // 257
            result[alpha_char < 255] = OCC_GRID_UNKNOWN
        return result
    result = gray_matrix.astype(np.int8)  # raw: uint8 to int8
    return np.where((result < OCC_GRID_FREE) | (result > OCC_GRID_OCCUPIED), np.int8(OCC_GRID_UNKNOWN), result)


def load_map_server(yaml_path: Path, rules: str, img: Magick | None = None) -> np.ndarray:
    """What map_server publishes for a map YAML, in image row order (tvo's ``data[y, x]``);
    ``img``: the image already read (:func:`read_magick`), to read a big one once for both rules."""
    import yaml

    doc = yaml.safe_load(yaml_path.read_text())
    mode = doc.get("mode", "trinary")
    args = (mode, bool(int(doc["negate"])), float(doc["occupied_thresh"]), float(doc["free_thresh"]))
    img = img if img is not None else read_magick(yaml_path.parent / doc["image"])
    return load_current(img, *args) if rules == "current" else load_humble(img, *args)


# --- the costmap and the keepout filter --------------------------------------------------------


def costmap_from_grid(data_rows_up: np.ndarray) -> np.ndarray:
    """``Costmap2D(const OccupancyGrid &)``: unknown to NO_INFORMATION, 0..100 to 0..254."""
    out = np.empty(data_rows_up.shape, np.int64)
    unknown = data_rows_up == OCC_GRID_UNKNOWN
    out[unknown] = NO_INFORMATION
    scaled = np.floor(data_rows_up.astype(np.float64) * (LETHAL_OBSTACLE - FREE_SPACE) / 100 + 0.5)
    out[~unknown] = scaled[~unknown].astype(np.int64)
    return out


@dataclass(frozen=True)
class Mask:
    """A filter mask as the costmap filter receives it (an OccupancyGrid, rows bottom-up)."""

    data: np.ndarray  # int8, [row from bottom, column]
    origin_x: float
    origin_y: float
    resolution: float


def world_to_mask(mask: Mask, wx: float, wy: float) -> tuple[int, int] | None:
    """``CostmapFilter::worldToMask``."""
    if wx < mask.origin_x or wy < mask.origin_y:
        return None
    mx = int((wx - mask.origin_x) / mask.resolution)
    my = int((wy - mask.origin_y) / mask.resolution)
    if mx >= mask.data.shape[1] or my >= mask.data.shape[0]:
        return None
    return mx, my


def mask_cost(value: int) -> int:
    """``CostmapFilter::getMaskCost``."""
    if value == OCC_GRID_UNKNOWN:
        return NO_INFORMATION
    return int(math.floor(value * (LETHAL_OBSTACLE - FREE_SPACE) / 100 + 0.5))


def keepout_process(master: np.ndarray, origin: tuple[float, float], resolution: float, mask: Mask) -> np.ndarray:
    """``KeepoutFilter::process`` over the whole master grid (mask and costmap in one frame, no
    lethal override): each cell's centre looked up in the mask; unknown mask cells skipped;
    otherwise written where higher than the old cost or where the old cost is NO_INFORMATION."""
    out = master.copy()
    height, width = master.shape
    for j in range(height):
        wy = origin[1] + (j + 0.5) * resolution  # Costmap2D::mapToWorld
        for i in range(width):
            wx = origin[0] + (i + 0.5) * resolution
            cell = world_to_mask(mask, wx, wy)
            if cell is None:
                continue
            data = mask_cost(int(mask.data[cell[1], cell[0]]))
            if data == NO_INFORMATION:
                continue
            old = out[j, i]
            if data > old or old == NO_INFORMATION:
                out[j, i] = data
    return out


# --- the Vector Object server (lyrical, main) --------------------------------------------------


def point_in_polygon(px: float, py: float, xs: list[float], ys: list[float]) -> bool:
    """``nav2_util::geometry_utils::isPointInsidePolygon``: ray crossings along +x."""
    res = False
    i = len(xs) - 1
    for j in range(len(xs)):
        if (py <= ys[i]) == (py > ys[j]):
            x_inter = xs[i] + (py - ys[i]) * (xs[j] - xs[i]) / (ys[j] - ys[i])
            if x_inter > px:
                res = not res
        i = j
    return res


def vector_object_map(params: dict) -> Mask:
    """``VectorObjectServer::processMap`` for polygons in the global frame: points stored as
    float32 (Point32), the map's origin at the shapes' lower bounds, cells whose centre a ray
    crossing puts inside set by the overlay rule; no shapes: a 1 x 1 map of the default value."""
    resolution = float(params.get("resolution", 0.05))
    default = int(params.get("default_value", OCC_GRID_UNKNOWN))
    overlay = int(params.get("overlay_type", 0))
    shapes = []
    for name in params.get("shapes", []):
        shape = params[name]
        assert shape["type"] == "polygon"
        flat = [float(np.float32(v)) for v in shape["points"]]
        assert len(flat) >= 6 and len(flat) % 2 == 0
        shapes.append(
            (flat[0::2], flat[1::2], int(shape.get("value", OCC_GRID_OCCUPIED)), bool(shape.get("closed", True)))
        )
    if not shapes:
        return Mask(np.full((1, 1), default, np.int8), 0.0, 0.0, resolution)
    min_x = min(min(xs) for xs, _, _, _ in shapes)
    min_y = min(min(ys) for _, ys, _, _ in shapes)
    max_x = max(max(xs) for xs, _, _, _ in shapes)
    max_y = max(max(ys) for _, ys, _, _ in shapes)
    size_x = int((max_x - min_x) / resolution) + 1
    size_y = int((max_y - min_y) / resolution) + 1
    data = np.full((size_y, size_x), default, np.int64)
    grid = Mask(data, min_x, min_y, resolution)
    for xs, ys, value, closed in shapes:
        assert closed, "tvo exports filled polygons only"
        lo = world_to_mask(grid, min(xs), min(ys))
        hi = world_to_mask(grid, max(xs), max(ys))
        assert lo is not None and hi is not None
        for my in range(lo[1], hi[1] + 1):
            for mx in range(lo[0], hi[0] + 1):
                wx = min_x + (mx + 0.5) * resolution  # nav2_util::mapToWorld
                wy = min_y + (my + 0.5) * resolution
                if point_in_polygon(wx, wy, xs, ys):
                    old = data[my, mx]
                    if overlay == 0:  # OVERLAY_SEQ
                        data[my, mx] = value
                    elif overlay == 1:  # OVERLAY_MAX
                        data[my, mx] = max(old, value)
                    else:  # OVERLAY_MIN
                        if (old == OCC_GRID_UNKNOWN or value < old) and value != OCC_GRID_UNKNOWN:
                            data[my, mx] = value
    return Mask(data.astype(np.int8), min_x, min_y, resolution)


# --- SpeedFilter::process (nav2_costmap_2d/plugins/costmap_filters/speed_filter.cpp) ----------
SPEED_FILTER_PERCENT, SPEED_FILTER_ABSOLUTE = 1, 2  # filter_values.hpp
SPEED_MASK_UNKNOWN, SPEED_MASK_NO_LIMIT, NO_SPEED_LIMIT = -1, 0, 0.0


class SpeedMaskUnknown(ValueError):
    """``process`` logs "Found unknown cell in filter_mask" and publishes nothing."""


def speed_filter_limit(mask_data: int, filter_type: int, base: float, multiplier: float) -> tuple[float, bool]:
    """The ``SpeedLimit`` message (``speed_limit``, ``percentage``) ``process`` publishes with the
    robot's centre on a mask cell of ``mask_data``, after ``filterInfoCallback`` read the info."""
    if filter_type == SPEED_FILTER_PERCENT:
        percentage = True
    elif filter_type == SPEED_FILTER_ABSOLUTE:
        percentage = False
    else:
        raise ValueError("SpeedFilter: Mode is not supported")
    if mask_data == SPEED_MASK_NO_LIMIT:
        return NO_SPEED_LIMIT, percentage
    if mask_data == SPEED_MASK_UNKNOWN:
        raise SpeedMaskUnknown(mask_data)
    limit = mask_data * multiplier + base
    if percentage and (limit < 0.0 or limit > 100.0):
        limit = NO_SPEED_LIMIT
    if not percentage and limit < 0.0:
        limit = NO_SPEED_LIMIT
    return limit, percentage

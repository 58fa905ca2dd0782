"""ROS ``map_server`` maps: the YAML, its image, and writing them back.

Reading follows Nav2's ``nav2_map_server/src/map_io.cpp`` so that tvo sees exactly the cells a
ROS robot sees, by the rules of the Nav2 release the site runs (:mod:`.nav2_rules`: ``current``
by default, ``humble`` when asked). Images are decoded by Pillow (PGM P2/P5, PNG grey, RGB, RGBA, ...); we
only check their size before any pixel is allocated. The cells decoded are kept in the user's
cache (:mod:`tvo_core.disk_cache`) under a hash of the image's bytes and of the fields that
read them, so the next process that loads the same map neither imports Pillow nor decodes.

A little over 400 lines: the YAML's fields, the image, the two releases' pixel rules and the
writer are one format, and each part checks what the next relies on.
"""

from __future__ import annotations

import io
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml

from .. import disk_cache
from ..errors import MapError, ReadError, brief
from ..reading import MAX_IMAGE_BYTES, MAX_MAP_YAML_BYTES, read_regular
from .grid import UNKNOWN, OccupancyGrid
from .nav2_rules import DEFAULT_RULES, RULES, Rules, current_table, grey_of_16bit, grey_of_rgb, humble_table

if TYPE_CHECKING:
    from PIL import Image

#: The most cells a map may have (8000 x 8000, 64 M cells, 64 MB as int8). Larger headers are
#: refused before decoding, which also defeats decompression bombs.
MAX_CELLS = 64_000_000
#: Metres per pixel outside these are no map (and 1e-320 m would overflow every transform).
MIN_RESOLUTION, MAX_RESOLUTION = 1e-4, 1e3

MODES = ("trinary", "scale", "raw")
_REQUIRED = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")


@dataclass(frozen=True)
class MapMeta:
    """The fields of a map YAML, validated, with the image path resolved."""

    yaml_path: Path
    image: Path
    resolution: float
    origin: tuple[float, float, float]
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str = "trinary"


def _as_number(value: object) -> float | None:
    """A number as Nav2's yaml-cpp reads one: ints, floats, and text that spells a number
    (``"0.05"``, or ``5e-2``, which YAML 1.1 leaves as text)."""
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str) and _NUMBER.match(value.strip()):
        return float(value.strip())
    return None


_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


def _number(path: Path, doc: dict[str, Any], key: str) -> float:
    value = _as_number(doc[key])
    if value is None:
        raise MapError(path, f"'{key}' must be a number, got {brief(doc[key])}")
    if not math.isfinite(value):
        raise MapError(path, f"'{key}' must be finite, got {brief(doc[key])}")
    return value


def _load_yaml(text: str) -> object:
    """pyyaml's safe load; a tab before a comment or at a line's end, which yaml-cpp (Nav2)
    accepts and pyyaml refuses, is read as a space."""
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        if "\t" not in text:
            raise
        return yaml.safe_load(re.sub(r"\t+(?=#|$)", " ", text, flags=re.M))


def read_map_yaml(yaml_path: str | os.PathLike[str]) -> MapMeta:
    """Parse and validate a map YAML; raises :class:`MapError` naming the file and the field."""
    path = Path(yaml_path)
    try:
        data = read_regular(path, MAX_MAP_YAML_BYTES)
    except ReadError as exc:
        if path.suffix.lower() in (".pgm", ".png", ".ppm") and path.is_file():
            raise MapError(path, "is an image; give the map's YAML (the file that names this image)") from None
        raise MapError(path, exc.reason) from None
    if data[:2] in (b"P2", b"P5", b"P6") or data[:8] == b"\x89PNG\r\n\x1a\n":
        raise MapError(path, "is an image; give the map's YAML (the file that names this image)")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise MapError(path, f"not UTF-8 text (byte {exc.start})") from None
    try:
        doc = _load_yaml(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}: " if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise MapError(path, f"{where}YAML does not parse: {problem}") from None
    if not isinstance(doc, dict):
        raise MapError(path, "not a map YAML (expected a mapping with image, resolution, origin, ...)")
    missing = [key for key in _REQUIRED if key not in doc]
    if missing:
        raise MapError(path, f"missing field(s): {', '.join(missing)}")

    image = doc["image"]
    if not isinstance(image, str) or not image.strip():
        raise MapError(path, f"'image' must be a file name, got {brief(image)}")
    image_path = Path(image.strip())
    if not image_path.is_absolute():
        image_path = path.parent / image_path

    resolution = _number(path, doc, "resolution")
    if not MIN_RESOLUTION <= resolution <= MAX_RESOLUTION:
        raise MapError(
            path, f"'resolution' must be between {MIN_RESOLUTION} and {MAX_RESOLUTION} m per pixel, got {resolution}"
        )

    origin = doc["origin"]
    if not isinstance(origin, (list, tuple)) or len(origin) != 3:
        raise MapError(path, f"'origin' must be [x, y, yaw], 3 numbers, got {brief(origin)}")
    numbers = [_as_number(v) for v in origin]
    if any(v is None or not math.isfinite(v) for v in numbers):
        raise MapError(path, f"'origin' must hold 3 finite numbers, got {brief(origin)}")
    origin = [float(v) for v in numbers if v is not None]

    negate = doc["negate"]
    if negate in (0, 1, True, False) and not isinstance(negate, float):
        negate = bool(negate)
    else:
        raise MapError(path, f"'negate' must be 0 or 1, got {brief(negate)}")

    occ = _number(path, doc, "occupied_thresh")
    free = _number(path, doc, "free_thresh")
    if not (0.0 <= free <= 1.0 and 0.0 <= occ <= 1.0):
        raise MapError(path, f"thresholds must lie in [0, 1], got free_thresh {free}, occupied_thresh {occ}")
    if not free < occ:
        raise MapError(path, f"thresholds out of order: free_thresh {free} must be below occupied_thresh {occ}")

    mode = doc.get("mode", "trinary")
    if mode not in MODES:
        raise MapError(path, f"'mode' must be one of {', '.join(MODES)}, got {brief(mode)}")

    return MapMeta(
        yaml_path=path,
        image=image_path,
        resolution=resolution,
        origin=(float(origin[0]), float(origin[1]), float(origin[2])),
        negate=negate,
        occupied_thresh=occ,
        free_thresh=free,
        mode=mode,
    )


#: A PGM header (magic, comments, width, height, maxval) longer than this is refused: Pillow reads
#: header comments a byte at a time, and no real map needs more.
MAX_PGM_HEADER = 64 << 10


def _check_pgm_header(path: Path, data: bytes) -> None:
    head = data[: MAX_PGM_HEADER + 1]
    if head[:2] not in (b"P2", b"P5"):
        return
    tokens, i = 0, 2
    while tokens < 3 and i < len(head):
        if head[i : i + 1] == b"#":
            end = head.find(b"\n", i)
            if end < 0:
                break
            i = end + 1
        elif head[i : i + 1].isspace():
            i += 1
        else:
            while i < len(head) and not head[i : i + 1].isspace() and head[i : i + 1] != b"#":
                i += 1
            tokens += 1
    if tokens < 3 and len(head) > MAX_PGM_HEADER:
        raise MapError(path, f"the PGM header runs past {MAX_PGM_HEADER:,} bytes (a comment that long is no map's)")


def _read_image(meta: MapMeta) -> bytes:
    path = meta.image
    try:
        return read_regular(path, MAX_IMAGE_BYTES)
    except ReadError as exc:
        if exc.reason == "file not found":
            raise MapError(meta.yaml_path, f"image not found: {path}") from None
        raise MapError(meta.yaml_path, f"image {path}: {exc.reason}") from None


def _open_image(meta: MapMeta, data: bytes) -> Image.Image:
    from PIL import Image, UnidentifiedImageError

    path = meta.image
    _check_pgm_header(path, data)
    try:
        image = Image.open(io.BytesIO(data))
    except Image.DecompressionBombError as exc:
        raise MapError(path, f"image claims too many pixels for a map; refused before decoding ({exc})") from None
    except UnidentifiedImageError:
        raise MapError(path, "not an image Pillow can read (wrong magic number or unknown format)") from None
    except (OSError, ValueError, SyntaxError) as exc:
        raise MapError(path, f"cannot read image: {exc}") from None
    width, height = image.size
    if width <= 0 or height <= 0:
        image.close()
        raise MapError(path, f"image has no pixels ({width} x {height})")
    if width * height > MAX_CELLS:
        image.close()
        raise MapError(
            path,
            f"image claims {width} x {height} pixels ({width * height:,} cells), "
            f"more than the {MAX_CELLS:,} tvo accepts; refused before decoding",
        )
    return image


#: Pixels converted per band: the decoded image and the int8 output are whole, only a band of
#: rows is copied at a time, so loading peaks near two bytes per cell for grey images.
BAND_PIXELS = 1 << 20


def _band_cells(
    pixels: np.ndarray, mode: str, meta: MapMeta, rules: Rules, tables: dict[Any, np.ndarray]
) -> np.ndarray:
    """Cell values for one band of rows of an image in Pillow's ``mode``, by ``rules``."""
    if rules == "current":
        return _band_current(pixels, mode, meta, tables)
    return _band_humble(pixels, mode, meta, tables)


def _band_current(pixels: np.ndarray, mode: str, meta: MapMeta, tables: dict[Any, np.ndarray]) -> np.ndarray:
    if "current" not in tables:
        tables["current"] = current_table(meta.mode, meta.negate, meta.occupied_thresh, meta.free_thresh)
    alpha = None
    if mode == "L":
        grey = pixels
    elif mode in ("I;16", "I;16B", "I;16L", "I"):
        grey = grey_of_16bit(pixels)
    elif mode == "LA":
        grey, alpha = pixels[..., 0], pixels[..., 1]
    else:
        grey = grey_of_rgb(pixels[..., :3])
        alpha = pixels[..., 3] if mode == "RGBA" else None
    cells = tables["current"][grey]
    if alpha is not None and meta.mode != "raw":
        cells[alpha < 255] = UNKNOWN
    return np.asarray(cells)


def _band_humble(pixels: np.ndarray, mode: str, meta: MapMeta, tables: dict[Any, np.ndarray]) -> np.ndarray:
    trinary = meta.mode == "trinary"

    def table(channels: int, maxval: int) -> np.ndarray:
        key = (channels, maxval)
        if key not in tables:
            tables[key] = humble_table(channels, maxval, meta.mode, meta.negate, meta.occupied_thresh, meta.free_thresh)
        return np.asarray(tables[key])

    if mode in ("L", "I;16", "I;16B", "I;16L", "I"):
        if mode == "L":
            return np.asarray(table(1, 255)[pixels])
        return np.asarray(table(1, 65535)[np.clip(pixels, 0, 65535).astype(np.uint16)])
    if mode == "LA":
        grey = pixels[..., 0].astype(np.uint16)
        alpha = pixels[..., 1]
        if trinary:
            # GraphicsMagick gives R = G = B = L; alpha joins the mean as a fourth channel.
            return np.asarray(table(4, 255)[grey * 3 + alpha])
        cells = table(1, 255)[pixels[..., 0]]
        if meta.mode == "scale":
            cells[alpha != 255] = UNKNOWN
        return np.asarray(cells)
    rgb_sum = pixels[..., :3].sum(axis=2, dtype=np.uint16)
    if mode == "RGBA" and trinary:
        rgb_sum += pixels[..., 3]
        return np.asarray(table(4, 255)[rgb_sum])
    cells = table(3, 255)[rgb_sum]
    if mode == "RGBA" and meta.mode == "scale":
        cells[pixels[..., 3] != 255] = UNKNOWN
    return np.asarray(cells)


def expanded(image: Image.Image) -> Image.Image:
    """The image with its palette expanded (to RGBA where it has a transparent entry, as
    GraphicsMagick gives it a matte channel) and bilevel made grey: one of the modes read below."""
    mode = image.mode
    if mode == "P":
        return image.convert("RGBA" if "transparency" in image.info else "RGB")
    if mode == "PA":
        return image.convert("RGBA")
    if mode == "1":
        return image.convert("L")
    return image


def _decode(image: Image.Image, meta: MapMeta, rules: Rules) -> np.ndarray:
    """Turn the image into int8 cells, a band of rows at a time."""
    image = expanded(image)
    mode = image.mode
    if mode not in ("L", "I;16", "I;16B", "I;16L", "I", "LA", "RGB", "RGBA"):
        raise MapError(meta.image, f"unsupported image mode {mode!r}")
    image.load()
    width, height = image.size
    out = np.empty((height, width), dtype=np.int8)
    rows = max(1, BAND_PIXELS // width)
    tables: dict[Any, np.ndarray] = {}
    for y0 in range(0, height, rows):
        y1 = min(height, y0 + rows)
        band = np.asarray(image.crop((0, y0, width, y1)))
        out[y0:y1] = _band_cells(band, mode, meta, rules, tables)
    return out


def load_map(yaml_path: str | os.PathLike[str], *, rules: Rules = DEFAULT_RULES) -> OccupancyGrid:
    """Load a ROS map (YAML + image) as an :class:`OccupancyGrid`, its cells read by the ``rules``
    of the Nav2 the site runs (:mod:`.nav2_rules`); raises :class:`MapError`."""
    meta = read_map_yaml(yaml_path)
    return load_map_meta(meta, rules=rules)


#: The cache's kind for decoded maps; the version changes whenever decoding does.
CELLS_KIND, CELLS_VERSION = "map-cells", b"cells-2"


def _cells_key(meta: MapMeta, data: bytes, rules: Rules) -> str:
    """What the cells depend on: the image's bytes, the fields and rules that read them, Pillow's version."""
    import PIL  # the package alone: its version, without the cost of PIL.Image

    how = repr((meta.mode, meta.negate, meta.occupied_thresh, meta.free_thresh, rules, PIL.__version__))
    return disk_cache.key(CELLS_VERSION, how.encode(), data)


def load_map_meta(meta: MapMeta, *, rules: Rules = DEFAULT_RULES) -> OccupancyGrid:
    if rules not in RULES:
        raise MapError(meta.yaml_path, f"unknown Nav2 map rules {rules!r} (expected {' or '.join(RULES)})")
    data = _read_image(meta)
    name = _cells_key(meta, data, rules)
    cells = disk_cache.load(CELLS_KIND, name)
    if cells is None or cells.dtype != np.int8:
        cells = _decode_bytes(meta, data, rules)
        disk_cache.store(CELLS_KIND, name, cells)
    return OccupancyGrid(cells, meta.resolution, meta.origin, str(meta.yaml_path))


def _decode_bytes(meta: MapMeta, data: bytes, rules: Rules) -> np.ndarray:
    image = _open_image(meta, data)
    try:
        cells = _decode(image, meta, rules)
    except MapError:
        raise
    except (OSError, ValueError, SyntaxError, EOFError) as exc:
        raise MapError(meta.image, f"image data is broken or truncated: {exc}") from None
    except MemoryError:
        raise MapError(meta.image, "not enough memory to decode the image") from None
    finally:
        image.close()
    return np.ascontiguousarray(cells)


# --- writing ---------------------------------------------------------------------------------

#: Pixel values ROS's map_saver writes, and the thresholds that read them back exactly.
PGM_FREE, PGM_OCCUPIED, PGM_UNKNOWN = 254, 0, 205
SAVE_OCCUPIED_THRESH, SAVE_FREE_THRESH = 0.65, 0.196


def grid_to_pgm_pixels(cells: np.ndarray) -> np.ndarray:
    """Trinary pixels as Nav2's map_saver writes them (<= 19 free, >= 65 occupied, else unknown)."""
    pixels = np.full(cells.shape, PGM_UNKNOWN, dtype=np.uint8)
    pixels[(cells >= 0) & (cells <= round(SAVE_FREE_THRESH * 100))] = PGM_FREE
    pixels[cells >= round(SAVE_OCCUPIED_THRESH * 100)] = PGM_OCCUPIED
    return pixels


def encode_pgm(grid: OccupancyGrid, *, raw: bool = False) -> bytes:
    """The PGM bytes of a trinary map (header and pixels), as map_saver writes them; ``raw``: each
    cell's value (0-100) as its pixel, for a filter mask read in ``mode: raw``."""
    from PIL import Image

    buffer = io.BytesIO()
    pixels = grid.data.astype(np.uint8) if raw else grid_to_pgm_pixels(grid.data)
    Image.fromarray(pixels, mode="L").save(buffer, format="PPM")
    return buffer.getvalue()


def map_yaml(grid: OccupancyGrid, image_name: str, *, raw: bool = False) -> str:
    """The ``map_server`` YAML of a trinary map whose image is ``image_name`` (``raw``: of a mask
    whose pixels are the cells' values, which ``map_io`` reads as they are in both its rules)."""
    ox, oy, yaw = grid.origin
    return (
        f"image: {image_name}\n"
        f"mode: {'raw' if raw else 'trinary'}\n"
        f"resolution: {grid.resolution!r}\n"
        f"origin: [{ox!r}, {oy!r}, {yaw!r}]\n"
        f"negate: 0\n"
        f"occupied_thresh: {SAVE_OCCUPIED_THRESH}\n"
        f"free_thresh: {SAVE_FREE_THRESH}\n"
    )


def encode_map(grid: OccupancyGrid, image_name: str, *, raw: bool = False) -> tuple[str, bytes]:
    """The ``map_server`` YAML (naming ``image_name``) and the PGM bytes of a trinary map (or a
    raw mask)."""
    return map_yaml(grid, image_name, raw=raw), encode_pgm(grid, raw=raw)


def save_map(grid: OccupancyGrid, prefix: str | os.PathLike[str], *, raw: bool = False) -> tuple[Path, Path]:
    """Write ``PREFIX.pgm`` and ``PREFIX.yaml`` (trinary, or ``raw``), loadable by map_server and by tvo.

    Each file is replaced atomically, the image first, so a reader never sees a torn file."""
    from ..safe_write import atomic_write

    prefix = Path(prefix)
    pgm = prefix.with_name(prefix.name + ".pgm")
    meta = prefix.with_name(prefix.name + ".yaml")
    text, data = encode_map(grid, pgm.name, raw=raw)
    atomic_write(pgm, data, check=False, backup=False)
    atomic_write(meta, text.encode("utf-8"), check=False, backup=False)
    return meta, pgm

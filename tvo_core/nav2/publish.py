"""Publishing a map pair that a reader can never catch half-written or mismatched.

A ROS ``map_server`` reader opens ``NAME.yaml``, then the image it names. So each state's image
is written first, under a name of its own (``NAME-<hash of the image file>.pgm``: its size and
header as well as its pixels, so a map of another shape is another name; never rewritten with
other content), and only then is ``NAME.yaml`` atomically replaced to point at it. A reader that
opened the old YAML still finds the old image: the last few are kept and older ones removed.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from pathlib import Path

from ..maps.grid import OccupancyGrid
from ..maps.mapio import encode_pgm, map_yaml
from ..safe_write import atomic_write

#: Images kept besides the current one, for readers that opened an older YAML.
KEEP = 3


@dataclass(frozen=True)
class Published:
    yaml: Path
    image: Path


def image_name(name: str, data: bytes) -> str:
    """The file name of an image whose bytes (size, header and pixels) are ``data``."""
    return f"{name}-{hashlib.sha256(data).hexdigest()[:16]}.pgm"


def published_name(grid: OccupancyGrid, name: str) -> str:
    """The image name :func:`publish` gives ``grid``: a folder naming another was published from
    other cells, or another map."""
    return image_name(name, encode_pgm(grid))


def publish(grid: OccupancyGrid, directory: str | os.PathLike, name: str, *, keep: int = KEEP) -> Published:
    """Write ``directory/NAME.yaml`` and a fresh image for ``grid``; returns both paths."""
    directory = Path(directory)
    data = encode_pgm(grid)
    image = directory / image_name(name, data)
    text = map_yaml(grid, image.name)
    if not image.exists():  # same name, same content: an existing image is already right
        atomic_write(image, data, check=False, backup=False)
    else:
        os.utime(image)  # the newest in use: pruning goes by modification time
    meta = directory / f"{name}.yaml"
    atomic_write(meta, text.encode("utf-8"), check=False, backup=False)
    _prune(directory, name, current=image, keep=keep)
    return Published(meta, image)


def _prune(directory: Path, name: str, *, current: Path, keep: int) -> None:
    images = sorted(
        (p for p in directory.glob(f"{name}-*.pgm") if p != current),
        key=lambda p: p.stat().st_mtime_ns,
        reverse=True,
    )
    for old in images[keep:]:
        old.unlink(missing_ok=True)

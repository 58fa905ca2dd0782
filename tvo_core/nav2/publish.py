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

#: Images kept besides the current one, for readers that opened an older YAML ...
KEEP = 3
#: ... and any image that stopped being current less than this long ago (by the files' own
#: times), however many there are: a reader that waits between the YAML and the image (a loaded
#: robot, a slow share) still finds it when the states change fast.
GRACE_S = 60.0


@dataclass(frozen=True)
class Published:
    yaml: Path
    image: Path


def image_name(name: str, data: bytes) -> str:
    """The file name of an image whose bytes (size, header and pixels) are ``data``."""
    return f"{name}-{hashlib.sha256(data).hexdigest()[:16]}.pgm"


def published_name(grid: OccupancyGrid, name: str, *, raw: bool = False) -> str:
    """The image name :func:`publish` gives ``grid``: a folder naming another was published from
    other cells, or another map."""
    return image_name(name, encode_pgm(grid, raw=raw))


def publish(
    grid: OccupancyGrid, directory: str | os.PathLike[str], name: str, *, keep: int = KEEP, raw: bool = False
) -> Published:
    """Write ``directory/NAME.yaml`` and a fresh image for ``grid`` (``raw``: a mask of values, as
    the speed mask is); returns both paths."""
    directory = Path(directory)
    data = encode_pgm(grid, raw=raw)
    image = directory / image_name(name, data)
    text = map_yaml(grid, image.name, raw=raw)
    if not image.exists():  # same name, same content: an existing image is already right
        atomic_write(image, data, check=False, backup=False)
    else:
        os.utime(image)  # the newest in use: pruning goes by modification time
    meta = directory / f"{name}.yaml"
    atomic_write(meta, text.encode("utf-8"), check=False, backup=False)
    _prune(directory, name, current=image, keep=keep)
    return Published(meta, image)


def _prune(directory: Path, name: str, *, current: Path, keep: int) -> None:
    """Remove images past the ``keep`` newest that stopped being current over ``GRACE_S`` ago:
    an image stopped being current when the next newer one became so (its modification time)."""

    def stamp(path: Path) -> int | None:
        try:
            return path.stat().st_mtime_ns
        except OSError:
            return None

    now = stamp(current)
    dated = [(t, p) for p in directory.glob(f"{name}-*.pgm") if p != current and (t := stamp(p)) is not None]
    dated.sort(key=lambda tp: tp[0], reverse=True)
    retired = [now, *(t for t, _ in dated)]  # image i was retired when image i - 1 became current
    for i, (_, old) in enumerate(dated):
        stopped = retired[i]
        if i >= keep and now is not None and stopped is not None and now - stopped > GRACE_S * 1e9:
            old.unlink(missing_ok=True)

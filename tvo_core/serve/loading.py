"""What ``tvo serve`` applies: the schedule file read and checked against its map, the map read
again only when its files changed (content, not name: size, time and inode of YAML and image)."""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from pathlib import Path

from ..errors import ReadError, TvoError
from ..maps.grid import OccupancyGrid
from ..maps.mapio import load_map, read_map_yaml
from ..maps.nav2_rules import DEFAULT_RULES, Rules, in_force
from ..reading import MAX_SCHEDULE_BYTES, read_regular
from ..schedules.checking import CalendarReader, check_text, declared_in
from ..schedules.feeds import read_source
from ..schedules.schedule import Schedule


def file_sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


@dataclass
class Loaded:
    """A schedule that passed, the map it was checked against, and what they were read from."""

    schedule: Schedule
    grid: OccupancyGrid
    sha256: str
    rules: Rules = DEFAULT_RULES
    map_stamp: tuple[int, ...] | None = None  # the map's YAML and image as they were when read
    resolved: str = ""  # the schedule's path, links followed, as it was when read (what /state names)
    calendars: tuple[tuple[str, str], ...] = ()  # (where, sha256) of each calendar its windows read


def stamp_of(path: Path) -> tuple[int, ...] | None:
    """Size, modification time and inode of ``path`` (None: it is not there)."""
    try:
        found = os.stat(path)
    except OSError:
        return None
    return found.st_ino, found.st_size, found.st_mtime_ns


def map_stamp(map_path: Path) -> tuple[int, ...] | None:
    """Size, modification time and inode of the map's YAML and of its image: a map rewritten in
    place or replaced by another file is read again, whatever its name. None: it does not read."""
    try:
        meta = read_map_yaml(map_path)
        files = [os.stat(map_path), os.stat(meta.image)]
    except (OSError, TvoError):
        return None
    return tuple(v for f in files for v in (f.st_size, f.st_mtime_ns, f.st_ino, f.st_dev))


def schedule_bytes(path: Path) -> tuple[bytes | None, str | None]:
    """The schedule file's bytes, read as every tvo reader reads: a regular file under its cap
    (a FIFO or a device swapped in for it must not hang the service); (None, why) if it cannot."""
    try:
        return read_regular(path, MAX_SCHEDULE_BYTES), None
    except ReadError as exc:
        return None, str(exc)


def load_site(
    path: Path,
    data: bytes,
    map_given: Path | None,
    nav2: Rules | None,
    previous: Loaded | None,
    calendars: CalendarReader = read_source,
) -> tuple[Loaded | None, str | None]:
    """The schedule's bytes ``data`` checked against its map (``map_given``, else the one it
    names, read by ``nav2``'s rules or its own), or (None, why) if they do not pass. The map of
    ``previous`` is taken again when it is the same file, unchanged, read by the same rules."""
    said = declared_in(path, data)
    map_path = map_given or said.map_path
    rules = in_force(nav2, said.nav2)
    if map_path is None:  # a file that does not parse names no map either: say what is wrong with it
        _, _, problems = check_text(path, data, parsed=said.parsed, calendars=calendars)
        errors = [str(p) for p in problems if p.severity == "error"]
        return None, "; ".join(errors) or f"{path}: the schedule names no map; pass --map"
    try:
        stamp = map_stamp(map_path)
        same = previous is not None and _same_map(previous, map_path, rules, stamp)
        grid = previous.grid if previous is not None and same else load_map(map_path, rules=rules)
    except TvoError as exc:
        return None, str(exc)
    schedule, _, problems = check_text(path, data, grid=grid, parsed=said.parsed, calendars=calendars)
    if schedule is None:
        errors = [str(p) for p in problems if p.severity == "error"]
        return None, "; ".join(errors) or f"{path}: not a valid schedule"
    resolved = str(path.resolve())
    return Loaded(
        schedule,
        grid,
        file_sha256(data),
        rules,
        stamp,
        resolved,
        tuple((f.location, f.sha256) for f in schedule.calendars()),
    ), None


def _same_map(previous: Loaded, map_path: Path, rules: Rules, stamp: tuple[int, ...] | None) -> bool:
    return (
        stamp is not None
        and previous.map_stamp == stamp
        and previous.grid.source == str(map_path)
        and previous.rules == rules
    )

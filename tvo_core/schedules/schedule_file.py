"""Schedule files: YAML that operators edit by hand and the console edits too.

Read with ruamel.yaml in round-trip mode, for two reasons pyyaml cannot serve: every problem is
reported with its line, and a save keeps the operator's comments, key order and layout, changing
only the closures that were edited. The checker collects every problem rather than stopping at
the first, so ``tvo check`` can list them all.
"""

from __future__ import annotations

import codecs
import io
import math
import os
import re
from dataclasses import dataclass, field, replace
from datetime import datetime, tzinfo
from pathlib import Path
from typing import Any

from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap, CommentedSeq
from ruamel.yaml.error import MarkedYAMLError
from ruamel.yaml.scalarstring import DoubleQuotedScalarString

from ..errors import Problem, ReadError, ScheduleError, TimeFormatError, TvoError, WindowError, brief
from ..maps.geometry import Rect
from ..maps.grid import OccupancyGrid
from ..maps.nav2_rules import RELEASES, RULES, Rules
from ..maps.polygon import MAX_VERTICES, Polygon, Shape, problem
from ..reading import MAX_SCHEDULE_BYTES, read_regular
from ..safe_write import Fingerprint, atomic_write, fingerprint_bytes
from .closure import Closure
from .timeparse import UTC, format_duration, localize, parse_between, parse_duration, parse_instant, zone
from .windows import (
    DAY_NAMES,
    DAY_PRESETS,
    AlwaysWindow,
    BetweenWindow,
    CronWindow,
    OneOffWindow,
    Window,
    check_cron,
    days_to_cron,
)

TOP_KEYS = {"version", "timezone", "map", "nav2", "closures", "places", "site", "notes"}
CLOSURE_KEYS = {"id", "label", "rect", "polygon", "windows", "enabled", "note"}
WINDOW_KINDS = ("cron", "between", "start", "always")
WINDOW_KEYS = {
    "cron": {"cron", "duration"},
    "between": {"between", "days"},
    "start": {"start", "duration", "end"},
    "always": {"always"},
}
ID_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
DEFAULT_ZONE = "UTC"


@dataclass(frozen=True)
class Schedule:
    """A validated schedule: closures, the zone its times are in, its map and named places."""

    timezone: str
    tz: tzinfo
    closures: tuple[Closure, ...] = ()
    path: Path | None = None
    map_path: Path | None = None
    places: dict[str, tuple[int, int]] = field(default_factory=dict)
    warnings: tuple[Problem, ...] = ()
    #: The Nav2 map rules the site runs (``nav2:``), or None: the default (:mod:`..maps.nav2_rules`).
    nav2: str | None = None

    def closure(self, closure_id: str) -> Closure:
        for closure in self.closures:
            if closure.id == closure_id:
                return closure
        raise KeyError(closure_id)

    def place_cells(self) -> dict[str, tuple[int, int]]:
        return dict(self.places)

    def with_closures(self, closures: tuple[Closure, ...]) -> "Schedule":
        return replace(self, closures=tuple(closures))

    def with_places(self, places: dict[str, tuple[int, int]]) -> "Schedule":
        return replace(self, places=dict(places))


def _yaml() -> YAML:
    yaml = YAML(typ="rt")
    yaml.preserve_quotes = True
    yaml.width = 100
    yaml.indent(mapping=2, sequence=4, offset=2)
    return yaml


def _line_of(node: Any, key: Any = None) -> int | None:
    """1-based line of a mapping key (or sequence item), or of the node itself."""
    lc = getattr(node, "lc", None)
    if lc is None:
        return None
    try:
        if key is not None:
            if isinstance(node, CommentedSeq):
                return lc.item(key)[0] + 1
            return lc.key(key)[0] + 1
        return lc.line + 1
    except (KeyError, IndexError, TypeError, AttributeError):
        return (lc.line + 1) if lc.line is not None else None


class _Checker:
    """Walks the parsed YAML, building the model and collecting every problem with its line."""

    def __init__(
        self, path: Path, map_size: tuple[int, int] | None, grid: OccupancyGrid | None, now: datetime | None
    ) -> None:
        self.path = path
        self.map_size = map_size
        self.grid = grid  # for vertices in metres
        self.now = now
        self.problems: list[Problem] = []

    def error(self, line: int | None, message: str) -> None:
        self.problems.append(Problem(str(self.path), line, message, "error"))

    def warn(self, line: int | None, message: str) -> None:
        self.problems.append(Problem(str(self.path), line, message, "warning"))

    # -- top level ----------------------------------------------------------------------------

    def schedule(self, doc: Any) -> Schedule | None:
        if not isinstance(doc, CommentedMap) or not ({"closures", "version"} & set(doc)):
            self.error(
                _line_of(doc) if doc is not None else None,
                "not a tvo schedule (expected a mapping with version, timezone and closures)",
            )
            return None
        for key in doc:
            if key not in TOP_KEYS:
                self.error(_line_of(doc, key), f"unknown key {key!r} (expected one of {', '.join(sorted(TOP_KEYS))})")
        version = doc.get("version")
        if "version" not in doc:
            self.warn(_line_of(doc), "no 'version'; assuming version: 1")
        elif version != 1 or isinstance(version, bool):
            self.error(_line_of(doc, "version"), f"version {version!r} is not supported (this tvo reads version: 1)")

        tz_name = doc.get("timezone", DEFAULT_ZONE)
        tz: tzinfo = UTC
        if "timezone" not in doc:
            self.warn(_line_of(doc), f"no 'timezone'; times are read as {DEFAULT_ZONE}")
        try:
            tz = zone(tz_name)
        except TimeFormatError as exc:
            self.error(_line_of(doc, "timezone"), str(exc))
            tz_name = DEFAULT_ZONE

        map_path = None
        if "map" in doc:
            value = doc["map"]
            if not isinstance(value, str) or not value.strip():
                self.error(_line_of(doc, "map"), f"map {value!r} must be a path to a map YAML")
            else:
                map_path = Path(value.strip())
                if not map_path.is_absolute():
                    map_path = self.path.parent / map_path

        nav2 = doc.get("nav2")
        if "nav2" in doc and nav2 not in RULES:
            self.error(
                _line_of(doc, "nav2"),
                f"nav2 {brief(nav2)} is not a set of Nav2 map rules (expected {' or '.join(RULES)}: "
                + "; ".join(f"{r} for {RELEASES[r]}" for r in RULES)
                + ")",
            )
            nav2 = None

        places = self.places(doc)
        closures = self.closures(doc, tz)
        return Schedule(str(tz_name), tz, tuple(closures), self.path, map_path, places, nav2=nav2)

    def places(self, doc: CommentedMap) -> dict[str, tuple[int, int]]:
        out: dict[str, tuple[int, int]] = {}
        raw = doc.get("places")
        if raw is None:
            return out
        if not isinstance(raw, CommentedMap):
            self.error(_line_of(doc, "places"), "places must map names to [x, y] pixels")
            return out
        for name, value in raw.items():
            line = _line_of(raw, name)
            if not _is_int_list(value, 2):
                self.error(line, f"place {name!r} must be [x, y] in whole pixels, got {brief(value)}")
                continue
            x, y = int(value[0]), int(value[1])
            if self.map_size and not (0 <= x < self.map_size[0] and 0 <= y < self.map_size[1]):
                self.error(
                    line,
                    f"place {name!r} ({x}, {y}) is outside the map ({self.map_size[0]} x {self.map_size[1]} pixels)",
                )
            out[str(name)] = (x, y)
        return out

    def closures(self, doc: CommentedMap, tz: tzinfo) -> list[Closure]:
        raw = doc.get("closures")
        if raw is None:
            if "closures" not in doc:
                self.error(_line_of(doc), "missing 'closures' (a list, may be empty: closures: [])")
            return []
        if not isinstance(raw, CommentedSeq):
            self.error(_line_of(doc, "closures"), "closures must be a list of closures")
            return []
        seen: dict[str, int | None] = {}
        out = []
        for index, item in enumerate(raw):
            line = _line_of(raw, index)
            ident = item.get("id") if isinstance(item, CommentedMap) else None
            duplicate = False
            if isinstance(ident, str):
                duplicate = ident in seen
                if duplicate:
                    self.error(_line_of(item, "id"), f"duplicate id {ident!r} (first used on line {seen[ident]})")
                else:
                    seen[ident] = _line_of(item, "id")
            closure = self.closure(item, line, tz)
            if closure is not None and not duplicate:
                out.append(closure)
        return out

    def closure(self, item: Any, line: int | None, tz: tzinfo) -> Closure | None:
        if not isinstance(item, CommentedMap):
            self.error(line, "a closure must be a mapping with id, rect (or polygon) and windows")
            return None
        ok = True
        for key in item:
            if key not in CLOSURE_KEYS:
                self.error(
                    _line_of(item, key),
                    f"unknown key {key!r} in a closure (expected {', '.join(sorted(CLOSURE_KEYS))})",
                )
                ok = False
        ident = item.get("id")
        if "id" not in item:
            self.error(line, "closure has no 'id'")
            ok = False
        elif not isinstance(ident, str) or not ID_PATTERN.match(ident):
            self.error(_line_of(item, "id"), f"id {brief(ident)} must be a name of letters, digits, '-', '_' or '.'")
            ok = False
        label = item.get("label", "")
        if not isinstance(label, str):
            self.error(_line_of(item, "label"), "label must be text")
            ok = False
        note = item.get("note", "")
        if not isinstance(note, str):
            self.error(_line_of(item, "note"), "note must be text")
            ok = False
        enabled = item.get("enabled", True)
        if not isinstance(enabled, bool):
            self.error(_line_of(item, "enabled"), f"enabled must be true or false, got {brief(enabled)}")
            ok = False
        shape = self.shape(item, line)
        windows = self.windows(item, tz)
        if shape is None or windows is None or not ok:
            return None
        closure = Closure(str(ident), shape, str(label), tuple(windows), enabled, str(note), line)
        if not windows:
            self.warn(line, f"closure {ident!r} has no windows, so it never applies")
        return closure

    def shape(self, item: CommentedMap, line: int | None) -> Shape | None:
        if "rect" in item and "polygon" in item:
            self.error(_line_of(item, "polygon"), "a closure has one shape: 'rect' or 'polygon', not both")
            return None
        if "polygon" in item:
            return self.polygon(item)
        if "rect" not in item:
            self.error(line, "closure has no shape: 'rect: [x1, y1, x2, y2]' or 'polygon: [[x, y], ...]' (map pixels)")
            return None
        return self.rect(item)

    def polygon(self, item: CommentedMap) -> Polygon | None:
        value, where = item["polygon"], _line_of(item, "polygon")
        usage = 'polygon must be a list of [x, y] vertices (pixels, or metres like "12.5m")'
        if not isinstance(value, list) or not all(isinstance(v, list) and len(v) == 2 for v in value):
            self.error(where, f"{usage}, got {brief(value)}")
            return None
        if len(value) > MAX_VERTICES:
            self.error(where, f"a polygon may have at most {MAX_VERTICES:,} vertices, got {len(value):,}")
            return None
        vertices = []
        for index, (vx, vy) in enumerate(value):
            at = _line_of(value, index) or where
            vertex = self.vertex(vx, vy, at, index + 1)
            if vertex is None:
                return None
            vertices.append(vertex)
        polygon = Polygon(tuple(vertices))
        why = problem(polygon)
        if why is not None:
            self.error(where, f"polygon: {why}")
            return None
        if self.map_size:
            width, height = self.map_size
            block, mask = polygon.cells(width, height)
            inside = int(mask.sum()) if not block.is_empty() else 0
            if inside == 0:
                self.error(where, f"{polygon} is outside the map ({width} x {height} pixels)")
                return None
            if inside < polygon.area:
                self.warn(
                    where, f"{polygon} lies partly outside the map: {polygon.area - inside} of its cells are cut off"
                )
        return polygon

    def vertex(self, vx: Any, vy: Any, line: int | None, number: int) -> tuple[float, float] | None:
        """One vertex: two pixel numbers, or two metre strings ("12.5m") read in the map's frame."""
        metres = [isinstance(v, str) and v.strip().lower().endswith("m") for v in (vx, vy)]
        if all(metres):
            try:
                wx, wy = (float(v.strip()[:-1]) for v in (vx, vy))
            except ValueError:
                wx = wy = math.nan
            if not (math.isfinite(wx) and math.isfinite(wy)):
                self.error(line, f'vertex {number} [{brief(vx)}, {brief(vy)}]: metres must be numbers like "12.5m"')
                return None
            if self.grid is None:
                self.error(line, f"vertex {number} is in metres, which needs the map: add 'map:' or give --map")
                return None
            return self.grid.world_to_pixel(wx, wy)
        numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (vx, vy))
        if not numbers or not all(math.isfinite(v) for v in (vx, vy)):
            self.error(
                line, f'vertex {number} [{brief(vx)}, {brief(vy)}] must be two pixel numbers or two metres ("3m")'
            )
            return None
        return float(vx), float(vy)

    def rect(self, item: CommentedMap) -> Rect | None:
        value = item["rect"]
        where = _line_of(item, "rect")
        if not _is_int_list(value, 4):
            self.error(where, f"rect must be [x1, y1, x2, y2], four whole pixel numbers, got {brief(value)}")
            return None
        rect = Rect(*(int(v) for v in value))
        if rect.x2 < rect.x1 or rect.y2 < rect.y1:
            self.error(where, f"rect {rect} is inverted: x2 must be greater than x1 and y2 than y1")
            return None
        if rect.is_empty():
            self.error(where, f"rect {rect} is empty (it covers no cell; x2 and y2 are exclusive)")
            return None
        if self.map_size and not rect.inside(*self.map_size):
            self.error(where, f"rect {rect} is outside the map ({self.map_size[0]} x {self.map_size[1]} pixels)")
            return None
        return rect

    def windows(self, item: CommentedMap, tz: tzinfo) -> list[Window] | None:
        raw = item.get("windows")
        if raw is None:
            return []
        if not isinstance(raw, CommentedSeq):
            self.error(_line_of(item, "windows"), "windows must be a list")
            return None
        out: list[Window] = []
        ok = True
        for index, entry in enumerate(raw):
            window = self.window(entry, _line_of(raw, index), tz)
            if window is None:
                ok = False
            else:
                out.append(window)
        return out if ok else None

    def window(self, entry: Any, line: int | None, tz: tzinfo) -> Window | None:
        if not isinstance(entry, CommentedMap):
            self.error(line, "a window must be a mapping: cron, between, start or always")
            return None
        kinds = [k for k in WINDOW_KINDS if k in entry]
        if len(kinds) != 1:
            found = ", ".join(kinds) or "none of them"
            self.error(line, f"a window needs exactly one of cron, between, start, always (found {found})")
            return None
        kind = kinds[0]
        for key in entry:
            if key not in WINDOW_KEYS[kind]:
                self.error(
                    _line_of(entry, key),
                    f"unknown key {key!r} in a {kind} window (expected {', '.join(sorted(WINDOW_KEYS[kind]))})",
                )
                return None
        try:
            if kind == "cron":
                if "duration" not in entry:
                    check_cron(entry["cron"])
                    self.error(_line_of(entry, "cron"), "a cron window needs a duration (e.g. duration: 2h)")
                    return None
                duration = self._duration(entry)
                return CronWindow(check_cron(entry["cron"], duration), duration)
            if kind == "between":
                start, end = parse_between(entry["between"])
                days = days_to_cron(entry.get("days"))
                return BetweenWindow(start, end, days)
            if kind == "always":
                if entry["always"] is not True:
                    self.error(_line_of(entry, "always"), "always must be true (remove the window to lift it)")
                    return None
                return AlwaysWindow()
            return self._one_off(entry, tz)
        except (TimeFormatError, WindowError) as exc:
            key = _offending_key(entry, exc)
            self.error(_line_of(entry, key) if key else line, str(exc))
            return None

    def _duration(self, entry: CommentedMap):
        try:
            return parse_duration(entry["duration"])
        except TimeFormatError as exc:
            raise TimeFormatError(str(exc)) from None

    def _one_off(self, entry: CommentedMap, tz: tzinfo) -> Window | None:
        start = parse_instant(entry["start"], tz)
        if ("duration" in entry) == ("end" in entry):
            self.error(_line_of(entry, "start"), "a one-off window needs either a duration or an end (not both)")
            return None
        if "duration" in entry:
            try:
                end = start.astimezone(UTC) + self._duration(entry)  # elapsed time, across DST too
            except OverflowError:
                self.error(_line_of(entry, "duration"), "the window would end after the year 9999")
                return None
        else:
            end = parse_instant(entry["end"], tz)
            if end <= start:
                self.error(_line_of(entry, "end"), f"end {entry['end']} is not after start {entry['start']}")
                return None
        if self.now is not None and end <= self.now:
            self.warn(
                _line_of(entry, "start"), f"one-off window ended in the past ({end.astimezone(tz):%Y-%m-%d %H:%M})"
            )
        return OneOffWindow(start.astimezone(UTC), end.astimezone(UTC))


def _offending_key(entry: CommentedMap, exc: Exception) -> str | None:
    text = str(exc)
    for key in ("duration", "days", "between", "cron", "start", "end"):
        if key in entry and text.startswith(("duration" if key == "duration" else key)):
            return key
    for key in ("cron", "between", "start"):
        if key in entry:
            return key
    return None


def _is_int_list(value: Any, n: int) -> bool:
    return (
        isinstance(value, (list, tuple))
        and len(value) == n
        and all(isinstance(v, int) and not isinstance(v, bool) for v in value)
    )


def _plain(value: Any) -> Any:
    if isinstance(value, CommentedSeq):
        return [_plain(v) for v in value]
    if isinstance(value, CommentedMap):
        return {k: _plain(v) for k, v in value.items()}
    return value


# --- reading -------------------------------------------------------------------------------


_handed_over: tuple[tuple[str, bytes], tuple[Any, list[Problem]]] | None = None


def _parse_text(path: Path, data: bytes, *, hand_over: bool = False) -> tuple[Any, list[Problem]]:
    """Parse once where a schedule is first asked for its map and then checked (``tvo check``,
    the console): ruamel is slow on big files. ``declared_map`` parses with ``hand_over``, which
    leaves the tree for the next parse of the same bytes; that parse takes it and clears it, so
    a tree that a document then edits is never handed to anyone else."""
    global _handed_over
    key = (str(path), data)
    if _handed_over is not None and _handed_over[0] == key:
        result = _handed_over[1]
        _handed_over = None
        return result
    result = _parse_uncached(path, data)
    _handed_over = (key, result) if hand_over else None
    return result


def _parse_uncached(path: Path, data: bytes) -> tuple[Any, list[Problem]]:
    try:
        text = data.decode("utf-8-sig")  # a byte-order mark is not part of the YAML
    except UnicodeDecodeError as exc:
        return None, [Problem(str(path), None, f"not UTF-8 text (byte {exc.start})")]
    if "\x00" in text:
        return None, [Problem(str(path), None, "not a text file (it contains NUL bytes)")]
    try:
        doc = _yaml().load(text)
    except MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        reason = exc.problem or exc.context or "YAML does not parse"
        return None, [Problem(str(path), line, f"YAML does not parse: {reason}")]
    except Exception as exc:  # noqa: BLE001 - ruamel raises IndexError etc. on some garbled input
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        return None, [Problem(str(path), None, f"YAML does not parse: {first}")]
    return doc, []


def check_text(
    path: Path,
    data: bytes,
    *,
    map_size: tuple[int, int] | None = None,
    grid: OccupancyGrid | None = None,
    now: datetime | None = None,
) -> tuple[Schedule | None, Any, list[Problem]]:
    """Parse and validate; returns (schedule or None, the YAML tree, problems)."""
    doc, problems = _parse_text(path, data)
    if problems:
        return None, None, problems
    checker = _Checker(path, map_size or ((grid.width, grid.height) if grid is not None else None), grid, now)
    try:
        schedule = checker.schedule(doc)
    except RecursionError:
        checker.error(None, "the YAML nests too deeply to be a schedule")
        schedule = None
    problems = sorted(checker.problems, key=lambda p: p.line or 0)
    if schedule is not None:
        schedule = replace(schedule, warnings=tuple(p for p in problems if p.severity == "warning"))
    if any(p.severity == "error" for p in problems):
        return None, doc, problems
    return schedule, doc, problems


def _read(path: Path) -> bytes:
    """The schedule's bytes: a regular file of at most MAX_SCHEDULE_BYTES, else ScheduleError."""
    try:
        return read_regular(path, MAX_SCHEDULE_BYTES)
    except ReadError as exc:
        raise ScheduleError([Problem(str(path), None, exc.reason)]) from None


def check_schedule(
    path: str | os.PathLike,
    *,
    map_size: tuple[int, int] | None = None,
    grid: OccupancyGrid | None = None,
    now: datetime | None = None,
) -> tuple[Schedule | None, list[Problem]]:
    """Validate a schedule file; every problem comes back, errors and warnings."""
    path = Path(path)
    try:
        data = _read(path)
    except ScheduleError as exc:
        return None, exc.problems
    schedule, _, problems = check_text(path, data, map_size=map_size, grid=grid, now=now)
    return schedule, problems


@dataclass(frozen=True)
class Declared:
    """What a schedule file says of its site before it is checked: its map and Nav2's rules."""

    map_path: Path | None = None
    nav2: Rules | None = None


def declared(path: str | os.PathLike) -> Declared:
    """The map and Nav2 rules a schedule file names, even if the rest of the file is invalid
    (the map is loaded by those rules before the closures can be checked against it)."""
    path = Path(path)
    try:
        doc, problems = _parse_text(path, read_regular(path, MAX_SCHEDULE_BYTES), hand_over=True)
    except ReadError:
        return Declared()
    if not isinstance(doc, CommentedMap) or problems:
        return Declared()
    value, rules = doc.get("map"), doc.get("nav2")
    found = None
    if isinstance(value, str) and value.strip():
        found = Path(value.strip())
        found = found if found.is_absolute() else path.parent / found
    return Declared(found, rules if rules in RULES else None)


def declared_map(path: str | os.PathLike) -> Path | None:
    """The map a schedule file names, even if the rest of the file is invalid."""
    return declared(path).map_path


def load_schedule(
    path: str | os.PathLike,
    *,
    map_size: tuple[int, int] | None = None,
    grid: OccupancyGrid | None = None,
    now: datetime | None = None,
) -> Schedule:
    """A valid schedule, or :class:`ScheduleError` listing every error."""
    schedule, problems = check_schedule(path, map_size=map_size, grid=grid, now=now)
    if schedule is None:
        raise ScheduleError([p for p in problems if p.severity == "error"])
    return schedule


# --- writing -------------------------------------------------------------------------------


def instant_text(at: datetime, tz: tzinfo) -> str:
    """How to write ``at`` so that it reads back as the same instant: the wall-clock time in the
    schedule's zone (to the minute, or the second if it has one), with the UTC offset added only
    where the wall-clock time alone would be another instant (the repeated hour of a fall-back day)."""
    local = at.astimezone(tz)
    spec = "seconds" if local.second or local.microsecond else "minutes"
    naive = local.replace(tzinfo=None, microsecond=0)
    if localize(naive, tz).astimezone(UTC) == at.astimezone(UTC).replace(microsecond=0):
        return naive.isoformat(timespec=spec)
    return local.replace(microsecond=0).isoformat(timespec=spec)


def window_to_yaml(window: Window, tz: tzinfo) -> CommentedMap:
    out = CommentedMap()
    if isinstance(window, CronWindow):
        out["cron"] = window.cron
        out["duration"] = format_duration(window.duration)
    elif isinstance(window, BetweenWindow):
        # Quoted, so YAML 1.1 readers never mistake it for a base-60 number.
        out["between"] = DoubleQuotedScalarString(f"{window.start:%H:%M}-{window.end:%H:%M}")
        if window.days != DAY_PRESETS["daily"]:  # every day is the default: written as nothing
            out["days"] = DAY_NAMES.get(window.days, window.days)
    elif isinstance(window, OneOffWindow):
        out["start"] = instant_text(window.start, tz)
        out["duration"] = format_duration(window.end - window.start)
    else:
        out["always"] = True
    return out


def shape_key(shape: Shape) -> str:
    return "rect" if isinstance(shape, Rect) else "polygon"


def shape_to_yaml(shape: Shape) -> CommentedSeq:
    """``[x1, y1, x2, y2]`` on one line, or a polygon's vertices, one ``[x, y]`` each."""
    if isinstance(shape, Rect):
        flat = CommentedSeq(shape.as_list())
        flat.fa.set_flow_style()
        return flat
    vertices = CommentedSeq()
    for pair in shape.as_list():
        vertex = CommentedSeq(pair)
        vertex.fa.set_flow_style()
        vertices.append(vertex)
    vertices.fa.set_flow_style()
    return vertices


def closure_to_yaml(closure: Closure, tz: tzinfo) -> CommentedMap:
    out = CommentedMap()
    out["id"] = closure.id
    if closure.label:
        out["label"] = closure.label
    out[shape_key(closure.shape)] = shape_to_yaml(closure.shape)
    windows = CommentedSeq(window_to_yaml(w, tz) for w in closure.windows)
    out["windows"] = windows
    if not closure.enabled:
        out["enabled"] = False
    if closure.note:
        out["note"] = closure.note
    return out


def _merge_windows(seq: CommentedSeq, old: tuple[Window, ...], new: tuple[Window, ...], fresh: CommentedSeq) -> None:
    """Make ``seq`` say ``new``, keeping the node (its spelling, its comments) of every window that
    did not change: a label edit must not rewrite ``start: 2026-11-01T01:30:00-05:00`` as ``01:30``."""
    for index, window in enumerate(new):
        if index < len(seq) and index < len(old) and old[index] == window:
            continue
        if index < len(seq):
            seq[index] = fresh[index]
        else:
            seq.append(fresh[index])
    del seq[len(new) :]


def _same(a: Any, b: Any) -> bool:
    return _plain(a) == _plain(b)


class ScheduleDocument:
    """A schedule file open for editing: the model, the YAML tree with its comments, and the
    fingerprint of what was read, so a save never silently overwrites someone else's edit."""

    def __init__(self, schedule: Schedule, tree: CommentedMap, path: Path | None, read_as: Fingerprint | None) -> None:
        self.schedule = schedule
        self.tree = tree
        self.path = path
        self.read_as = read_as
        self.bom = False  # the file began with a UTF-8 byte-order mark
        self.crlf = False  # its lines end with CR LF

    @classmethod
    def open(
        cls,
        path: str | os.PathLike,
        *,
        map_size: tuple[int, int] | None = None,
        grid: OccupancyGrid | None = None,
        now: datetime | None = None,
    ) -> "ScheduleDocument":
        path = Path(path)
        data = _read(path)
        schedule, tree, problems = check_text(path, data, map_size=map_size, grid=grid, now=now)
        if schedule is None:
            raise ScheduleError([p for p in problems if p.severity == "error"])
        doc = cls(schedule, tree, path, fingerprint_bytes(path, data))
        doc.bom = data.startswith(codecs.BOM_UTF8)
        doc.crlf = b"\r\n" in data
        return doc

    @classmethod
    def new(cls, timezone: str, *, map_path: str | None = None) -> "ScheduleDocument":
        tree = CommentedMap()
        tree["version"] = 1
        tree["timezone"] = timezone
        if map_path:
            tree["map"] = map_path
        tree["closures"] = CommentedSeq()
        return cls(Schedule(timezone, zone(timezone)), tree, None, None)

    # -- edits ---------------------------------------------------------------------------------

    def _items(self) -> CommentedSeq:
        seq = self.tree.get("closures")
        if not isinstance(seq, CommentedSeq):
            seq = CommentedSeq()
            self.tree["closures"] = seq
        return seq

    def put(self, closure: Closure) -> None:
        """Add ``closure`` or replace the one with its id, touching only the keys that changed."""
        fresh = closure_to_yaml(closure, self.schedule.tz)
        before = next((c for c in self.schedule.closures if c.id == closure.id), None)
        items = self._items()
        for node in items:
            if isinstance(node, CommentedMap) and node.get("id") == closure.id:
                for key in [k for k in node if k not in fresh]:
                    del node[key]
                for key, value in fresh.items():
                    if key == "windows" and before is not None and isinstance(node.get(key), CommentedSeq):
                        _merge_windows(node[key], before.windows, closure.windows, value)
                    elif (
                        key in ("rect", "polygon")
                        and key in node
                        and before is not None
                        and before.shape == closure.shape
                    ):
                        pass  # the same shape, as written (vertices in metres stay in metres)
                    elif key not in node or not _same(node[key], value):
                        node[key] = value
                break
        else:
            items.append(fresh)
        closures = [c for c in self.schedule.closures if c.id != closure.id]
        position = next((i for i, c in enumerate(self.schedule.closures) if c.id == closure.id), len(closures))
        closures.insert(position, closure)
        self.schedule = self.schedule.with_closures(tuple(closures))

    def remove(self, closure_id: str) -> None:
        items = self._items()
        for index, node in enumerate(items):
            if isinstance(node, CommentedMap) and node.get("id") == closure_id:
                del items[index]
                break
        self.schedule = self.schedule.with_closures(tuple(c for c in self.schedule.closures if c.id != closure_id))

    def set_place(self, name: str, cell: tuple[int, int]) -> None:
        """Add the named place, or move it, as ``places: {NAME: [x, y]}`` (other places, their
        comments and order untouched)."""
        places = self.tree.get("places")
        if not isinstance(places, CommentedMap):
            places = CommentedMap()
            self.tree["places"] = places
        value = CommentedSeq([int(cell[0]), int(cell[1])])
        value.fa.set_flow_style()
        places[name] = value
        self.schedule = self.schedule.with_places({**self.schedule.places, name: (int(cell[0]), int(cell[1]))})

    def rename_place(self, old: str, new: str) -> None:
        """Give the place ``old`` the name ``new`` (unused), where it stands in the list, its
        comments kept."""
        places = self.tree.get("places")
        if isinstance(places, CommentedMap) and old in places:
            position, value = list(places).index(old), places[old]
            comment = places.ca.items.pop(old, None)
            del places[old]
            places.insert(position, new, value)
            if comment is not None:
                places.ca.items[new] = comment
        self.schedule = self.schedule.with_places(
            {(new if n == old else n): c for n, c in self.schedule.places.items()}
        )

    def remove_place(self, name: str) -> None:
        places = self.tree.get("places")
        if isinstance(places, CommentedMap) and name in places:
            del places[name]
        self.schedule = self.schedule.with_places({n: c for n, c in self.schedule.places.items() if n != name})

    def set_closures(self, closures: tuple[Closure, ...]) -> None:
        """Make the file hold exactly ``closures`` (in this order), reusing nodes by id."""
        wanted = {c.id for c in closures}
        for closure in list(self.schedule.closures):
            if closure.id not in wanted:
                self.remove(closure.id)
        for closure in closures:
            self.put(closure)
        order = {c.id: i for i, c in enumerate(closures)}
        items = self._items()
        nodes = sorted(items, key=lambda n: order.get(str(n.get("id")), 0) if isinstance(n, CommentedMap) else 0)
        if [id(n) for n in nodes] != [id(n) for n in items]:
            items[:] = nodes
        self.schedule = self.schedule.with_closures(tuple(closures))

    # -- saving --------------------------------------------------------------------------------

    def dumps(self) -> bytes:
        """The file's bytes, with the line ends and byte-order mark it was read with."""
        buffer = io.StringIO()
        _yaml().dump(self.tree, buffer)
        text = buffer.getvalue()
        if self.crlf:
            text = text.replace("\r\n", "\n").replace("\n", "\r\n")
        return (codecs.BOM_UTF8 if self.bom else b"") + text.encode("utf-8")

    def save(self, path: str | os.PathLike | None = None, *, overwrite: bool = False) -> Path:
        """Write atomically; refuses (ConflictError) if the file changed since it was read, or if
        saving to a new path where a file already exists, unless ``overwrite``."""
        target = Path(path) if path is not None else self.path
        if target is None:
            raise TvoError("this schedule has no file yet; give a path to save it to")
        expected = self.read_as if target == self.path else None
        old_map = self.tree.get("map")
        if target != self.path and old_map is not None and self.schedule.map_path is not None:
            # Saved elsewhere, the file must still find its map.
            self.tree["map"] = os.path.relpath(self.schedule.map_path.resolve(), target.resolve().parent)
        try:
            self.read_as = atomic_write(
                target, self.dumps(), expected=expected, check=not overwrite, through_links=True
            )
        except BaseException:
            if old_map is not None:
                self.tree["map"] = old_map
            raise
        self.path = target
        return target

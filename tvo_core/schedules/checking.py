"""Checking a schedule file: every problem collected with its line (``tvo check`` lists them all
rather than stopping at the first), and a valid :class:`~.schedule.Schedule` when there is none.

Over 400 lines because the checker is one walk over the tree, a method per kind of node, each
reporting with its node's line; split up, each part would need the walk's state passed round."""

from __future__ import annotations

import difflib
import math
import os
from dataclasses import dataclass, field, replace
from datetime import datetime, timedelta, tzinfo
from pathlib import Path
from typing import Any, Callable

from ruamel.yaml.comments import CommentedMap, CommentedSeq

from ..errors import CalendarError, HorizonError, Problem, ReadError, ScheduleError, TimeFormatError, WindowError, brief
from ..maps.geometry import Rect
from ..maps.grid import OccupancyGrid
from ..maps.nav2_rules import RELEASES, RULES, Rules
from ..maps.polygon import MAX_COORDINATE, MAX_SPAN_CELLS, MAX_VERTICES, Polygon, Shape, problem
from ..reading import MAX_SCHEDULE_BYTES, read_regular
from .calendar_in import CalendarFeed, IcalWindow, matches, read_calendar
from .closure import Closure
from .crowd_checks import crowds
from .exception_checks import read_exceptions
from .feeds import locate, read_source
from .limits import MAX_CLOSURES, MAX_TOTAL_SPAN_CELLS, MAX_TOTAL_VERTICES, TOTAL_VERTICES
from .parsing import line_of, parse_text, read_schedule_bytes
from .schedule import DEFAULT_ZONE, ID_PATTERN, Schedule
from .speed_limit import LimitError, parse_limit
from .timeparse import UTC, parse_between, parse_duration, parse_instant, zone
from .windows import (
    AlwaysWindow,
    BetweenWindow,
    CronWindow,
    OneOffWindow,
    Window,
    check_cron,
    days_to_cron,
    next_occurrences,
)

TOP_KEYS = {"version", "timezone", "map", "nav2", "closures", "places", "crowds", "site", "notes"}
CLOSURE_KEYS = {"id", "label", "rect", "polygon", "windows", "enabled", "note", "limit"}
WINDOW_KINDS = ("cron", "between", "start", "always", "ical")
WINDOW_KEYS = {
    "cron": {"cron", "duration", "except"},
    "between": {"between", "days", "except"},
    "start": {"start", "duration", "end"},
    "always": {"always"},
    "ical": {"ical", "match", "except"},
}
#: Reads a calendar's bytes from where an ``ical:`` points (a path or a URL); raises
#: :class:`CalendarError` or :class:`ReadError` with why not. ``tvo serve`` passes its own,
#: which answers a URL with the feed's last good copy.
CalendarReader = Callable[[str], bytes]


class _Checker:
    """Walks the parsed YAML, building the model and collecting every problem with its line."""

    def __init__(
        self,
        path: Path,
        map_size: tuple[int, int] | None,
        grid: OccupancyGrid | None,
        now: datetime | None,
        calendars: CalendarReader = read_source,
    ) -> None:
        self.path = path
        self.calendars = calendars
        self.feeds: dict[str, CalendarFeed] = {}  # by location: a calendar two closures use is read once
        self.map_size = map_size
        self.grid = grid  # for vertices in metres
        self.now = now
        self.problems: list[Problem] = []
        self.vertices = 0  # of all polygons so far (an alias counted each time): MAX_TOTAL_VERTICES
        self.span_cells = 0  # in the bounding boxes of distinct ones: MAX_TOTAL_SPAN_CELLS
        self.polygons: set[Polygon] = set()  # an alias is rasterised once (Polygon.area remembers)

    def error(self, line: int | None, message: str) -> None:
        self.problems.append(Problem(str(self.path), line, message, "error"))

    def warn(self, line: int | None, message: str) -> None:
        self.problems.append(Problem(str(self.path), line, message, "warning"))

    # -- top level ----------------------------------------------------------------------------

    def schedule(self, doc: Any) -> Schedule | None:
        if not isinstance(doc, CommentedMap) or not ({"closures", "version"} & set(doc)):
            self.error(
                line_of(doc) if doc is not None else None,
                "not a tvo schedule (expected a mapping with version, timezone and closures)",
            )
            return None
        for key in doc:
            if key not in TOP_KEYS:
                self.error(
                    line_of(doc, key),
                    f"unknown key {brief(key)}{_did_you_mean(key, TOP_KEYS)} (expected one of {', '.join(sorted(TOP_KEYS))})",
                )
        version = doc.get("version")
        if "version" not in doc:
            self.warn(line_of(doc), "no 'version'; assuming version: 1")
        elif version != 1 or isinstance(version, bool):
            self.error(
                line_of(doc, "version"), f"version {brief(version)} is not supported (this tvo reads version: 1)"
            )

        tz_name = doc.get("timezone", DEFAULT_ZONE)
        tz: tzinfo = UTC
        if "timezone" not in doc:
            self.warn(line_of(doc), f"no 'timezone'; times are read as {DEFAULT_ZONE}")
        try:
            tz = zone(tz_name)
        except TimeFormatError as exc:
            self.error(line_of(doc, "timezone"), str(exc))
            tz_name = DEFAULT_ZONE

        map_path = None
        if "map" in doc:
            value = doc["map"]
            if not isinstance(value, str) or not value.strip():
                self.error(line_of(doc, "map"), f"map {brief(value)} must be a path to a map YAML")
            else:
                map_path = Path(value.strip())
                if not map_path.is_absolute():
                    map_path = self.path.parent / map_path

        nav2 = doc.get("nav2")
        if "nav2" in doc and nav2 not in RULES:
            self.error(
                line_of(doc, "nav2"),
                f"nav2 {brief(nav2)} is not a set of Nav2 map rules (expected {' or '.join(RULES)}: "
                + "; ".join(f"{r} for {RELEASES[r]}" for r in RULES)
                + ")",
            )
            nav2 = None

        places = self.places(doc)
        closures = self.closures(doc, tz)
        people = crowds(self, doc, tz, places)
        return Schedule(str(tz_name), tz, tuple(closures), self.path, map_path, places, nav2=nav2, crowds=tuple(people))

    def places(self, doc: CommentedMap) -> dict[str, tuple[int, int]]:
        out: dict[str, tuple[int, int]] = {}
        raw = doc.get("places")
        if raw is None:
            return out
        if not isinstance(raw, CommentedMap):
            self.error(line_of(doc, "places"), "places must map names to [x, y] pixels")
            return out
        for name, value in raw.items():
            line = line_of(raw, name)
            if not _is_int_list(value, 2):
                self.error(line, f"place {brief(name)} must be [x, y] in whole pixels, got {brief(value)}")
                continue
            x, y = int(value[0]), int(value[1])
            text = str(name)
            if text != text.strip():
                self.warn(
                    line,
                    f"place {brief(name)} has spaces at its ends, which a command line drops: name it {text.strip()!r}",
                )
            elif "," in text:
                self.warn(line, f"place {brief(name)} has a comma: --start {text} means the point X,Y, not this place")
            if self.map_size and not (0 <= x < self.map_size[0] and 0 <= y < self.map_size[1]):
                self.error(
                    line,
                    f"place {brief(name)} ({x}, {y}) is outside the map ({self.map_size[0]} x {self.map_size[1]} pixels)",
                )
            out[str(name)] = (x, y)
        return out

    def closures(self, doc: CommentedMap, tz: tzinfo) -> list[Closure]:
        raw = doc.get("closures")
        if raw is None:
            if "closures" not in doc:
                self.error(line_of(doc), "missing 'closures' (a list, may be empty: closures: [])")
            return []
        if not isinstance(raw, CommentedSeq):
            self.error(line_of(doc, "closures"), "closures must be a list of closures")
            return []
        if len(raw) > MAX_CLOSURES:
            self.error(
                line_of(doc, "closures"), f"a schedule may have at most {MAX_CLOSURES:,} closures, got {len(raw):,}"
            )
            return []
        seen: dict[str, int | None] = {}
        out = []
        for index, item in enumerate(raw):
            line = line_of(raw, index)
            ident = item.get("id") if isinstance(item, CommentedMap) else None
            duplicate = False
            if isinstance(ident, str):
                duplicate = ident in seen
                if duplicate:
                    self.error(line_of(item, "id"), f"duplicate id {brief(ident)} (first used on line {seen[ident]})")
                else:
                    seen[ident] = line_of(item, "id")
            closure = self.closure(item, line, tz)
            if closure is not None and not duplicate:
                out.append(closure)
        self._one_unit(out)
        return out

    def _one_unit(self, closures: list[Closure]) -> None:
        """Nav2's speed filter takes limits of one kind, m/s or percent: a schedule uses one."""
        first = next((c for c in closures if c.limit is not None), None)
        if first is None or first.limit is None:
            return
        for c in closures:
            if c.limit is not None and c.limit.unit != first.limit.unit:
                self.error(
                    c.line,
                    f"closure {brief(c.id)} limits speed in {c.limit.unit} but {brief(first.id)} (line {first.line}) "
                    f"in {first.limit.unit}: Nav2's speed filter takes one kind, so a schedule's limits are all in "
                    "m/s or all in percent",
                )

    def closure(self, item: Any, line: int | None, tz: tzinfo) -> Closure | None:
        if not isinstance(item, CommentedMap):
            self.error(line, "a closure must be a mapping with id, rect (or polygon) and windows")
            return None
        ok = True
        for key in item:
            if key not in CLOSURE_KEYS:
                self.error(
                    line_of(item, key),
                    f"unknown key {brief(key)} in a closure{_did_you_mean(key, CLOSURE_KEYS)} (expected {', '.join(sorted(CLOSURE_KEYS))})",
                )
                ok = False
        ident = item.get("id")
        if "id" not in item:
            self.error(line, "closure has no 'id'")
            ok = False
        elif not isinstance(ident, str) or not ID_PATTERN.match(ident):
            self.error(line_of(item, "id"), f"id {brief(ident)} must be a name of letters, digits, '-', '_' or '.'")
            ok = False
        label = item.get("label", "")
        if not isinstance(label, str):
            self.error(line_of(item, "label"), "label must be text")
            ok = False
        note = item.get("note", "")
        if not isinstance(note, str):
            self.error(line_of(item, "note"), "note must be text")
            ok = False
        enabled = item.get("enabled", True)
        if not isinstance(enabled, bool):
            self.error(line_of(item, "enabled"), f"enabled must be true or false, got {brief(enabled)}")
            ok = False
        limit = None
        if "limit" in item:
            try:
                limit = parse_limit(item["limit"])
            except LimitError as exc:
                self.error(line_of(item, "limit"), str(exc))
                ok = False
        shape = self.shape(item, line)
        windows = self.windows(item, tz)
        if shape is None or windows is None or not ok:
            return None
        closure = Closure(str(ident), shape, str(label), tuple(windows), enabled, str(note), line, limit)
        if not windows:
            self.warn(line, f"closure {brief(ident)} has no windows, so it never applies")
        return closure

    def shape(self, item: CommentedMap, line: int | None) -> Shape | None:
        if "rect" in item and "polygon" in item:
            self.error(line_of(item, "polygon"), "a closure has one shape: 'rect' or 'polygon', not both")
            return None
        if "polygon" in item:
            return self.polygon(item)
        if "rect" not in item:
            self.error(line, "closure has no shape: 'rect: [x1, y1, x2, y2]' or 'polygon: [[x, y], ...]' (map pixels)")
            return None
        return self.rect(item)

    def polygon(self, item: CommentedMap) -> Polygon | None:
        value, where = item["polygon"], line_of(item, "polygon")
        usage = 'polygon must be a list of [x, y] vertices (pixels, or metres like "12.5m")'
        if not isinstance(value, list) or not all(isinstance(v, list) and len(v) == 2 for v in value):
            self.error(where, f"{usage}, got {brief(value)}")
            return None
        if len(value) > MAX_VERTICES:
            self.error(where, f"a polygon may have at most {MAX_VERTICES:,} vertices, got {len(value):,}")
            return None
        self.vertices += len(value)
        if self.vertices > MAX_TOTAL_VERTICES:
            self.error(where, f"{TOTAL_VERTICES}: this polygon brings them to {self.vertices:,}")
            return None
        vertices = []
        for index, (vx, vy) in enumerate(value):
            at = line_of(value, index) or where
            vertex = self.vertex(vx, vy, at, index + 1)
            if vertex is None:
                return None
            vertices.append(vertex)
        polygon = Polygon(tuple(vertices))
        span = polygon.bounds.area if polygon not in self.polygons else 0
        self.polygons.add(polygon)
        self.span_cells += span if span <= MAX_SPAN_CELLS else 0  # problem() refuses a larger one
        if span and self.span_cells > MAX_TOTAL_SPAN_CELLS:
            self.error(
                where,
                f"a schedule's polygons may span at most {MAX_TOTAL_SPAN_CELLS:,} cells in all (their bounding "
                f"boxes): this one brings them to {self.span_cells:,}",
            )
            return None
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
            px, py = self.grid.world_to_pixel(wx, wy)
            if not (abs(px) <= MAX_COORDINATE and abs(py) <= MAX_COORDINATE):  # inf and nan included
                self.error(line, f"vertex {number} [{brief(vx)}, {brief(vy)}] lies beyond any map on this one")
                return None
            return px, py
        numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (vx, vy))
        if not numbers or not all(math.isfinite(v) for v in (vx, vy)):
            self.error(
                line, f'vertex {number} [{brief(vx)}, {brief(vy)}] must be two pixel numbers or two metres ("3m")'
            )
            return None
        return float(vx), float(vy)

    def rect(self, item: CommentedMap) -> Rect | None:
        value = item["rect"]
        where = line_of(item, "rect")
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
            self.error(line_of(item, "windows"), "windows must be a list")
            return None
        out: list[Window] = []
        ok = True
        for index, entry in enumerate(raw):
            window = self.window(entry, line_of(raw, index), tz)
            if window is None:
                ok = False
            else:
                out.append(window)
        return out if ok else None

    def window(self, entry: Any, line: int | None, tz: tzinfo) -> Window | None:
        if not isinstance(entry, CommentedMap):
            self.error(line, "a window must be a mapping: cron, between, start, always or ical")
            return None
        kinds = [k for k in WINDOW_KINDS if k in entry]
        if len(kinds) != 1:
            found = ", ".join(kinds) or "none of them"
            self.error(line, f"a window needs exactly one of cron, between, start, always, ical (found {found})")
            return None
        kind = kinds[0]
        for key in entry:
            if key not in WINDOW_KEYS[kind]:
                self.error(
                    line_of(entry, key),
                    f"unknown key {brief(key)} in a {kind} window{_did_you_mean(key, WINDOW_KEYS[kind])} (expected {', '.join(sorted(WINDOW_KEYS[kind]))})",
                )
                return None
        try:
            if kind == "cron":
                if "duration" not in entry:
                    check_cron(entry["cron"])
                    self.error(line_of(entry, "cron"), "a cron window needs a duration (e.g. duration: 2h)")
                    return None
                duration = self._duration(entry)
                cron = CronWindow(check_cron(entry["cron"], duration), duration)
                return self._excepting(entry, line, cron, tz)
            if kind == "between":
                start, end = parse_between(entry["between"])
                days = days_to_cron(entry.get("days"))
                return self._excepting(entry, line, BetweenWindow(start, end, days), tz)
            if kind == "ical":
                return self._calendar(entry, line, tz)
            if kind == "always":
                if entry["always"] is not True:
                    self.error(line_of(entry, "always"), "always must be true (remove the window to lift it)")
                    return None
                return AlwaysWindow()
            return self._one_off(entry, tz)
        except (TimeFormatError, WindowError) as exc:
            key = _offending_key(entry, exc)
            self.error(line_of(entry, key) if key else line, str(exc))
            return None

    def _calendar(self, entry: CommentedMap, line: int | None, tz: tzinfo) -> Window | None:
        """A window of a calendar's events (see :mod:`.calendar_in`), its file or feed read now."""
        source, match = entry["ical"], entry.get("match")
        if not isinstance(source, str) or not source.strip():
            self.error(
                line_of(entry, "ical"), f"ical {brief(source)} must be an .ics file beside the schedule or a URL"
            )
            return None
        if "match" in entry and (not isinstance(match, str) or not match.strip()):
            self.error(
                line_of(entry, "match"), f"match {brief(match)} must be words of the events' summary or a category"
            )
            return None
        source = source.strip()
        location = locate(source, self.path)
        feed = self.feeds.get(location)
        if feed is None:
            try:
                feed = read_calendar(source, self.calendars(location), location)
            except ReadError as exc:
                self.error(line_of(entry, "ical"), f"calendar {source}: {exc.reason}")
                return None
            except CalendarError as exc:
                self.error(line_of(entry, "ical"), str(exc))
                return None
            self.feeds[location] = feed
        window = IcalWindow(source, feed, match.strip() if isinstance(match, str) else None)
        if window.match is not None and not any(matches(e, window.match) for e in feed.calendar.walk("VEVENT")):
            self.warn(
                line_of(entry, "match"),
                f"match {window.match!r} is in the summary or categories of none of the {feed.events} events in {source}",
            )
        elif self.now is not None and not feed.events:
            self.warn(line_of(entry, "ical"), f"calendar {source} has no events, so the window never applies")
        return self._excepting(entry, line, window, tz)

    def _excepting(
        self, entry: CommentedMap, line: int | None, window: CronWindow | BetweenWindow | IcalWindow, tz: tzinfo
    ) -> Window | None:
        """The window with its ``except:`` days, if it has any (see :mod:`.exceptions`)."""
        if "except" not in entry:
            return window
        skip = read_exceptions(self, entry)
        if skip is None:
            return None
        excepted = replace(window, skip=skip)
        if self.now is not None and _never_in_a_year(window, excepted, self.now, tz):
            self.warn(
                line_of(entry, "except") or line,
                "except: skips every occurrence in the coming year, so the window never applies",
            )
        return excepted

    def _duration(self, entry: CommentedMap) -> timedelta:
        try:
            return parse_duration(entry["duration"])
        except TimeFormatError as exc:
            raise TimeFormatError(str(exc)) from None

    def _one_off(self, entry: CommentedMap, tz: tzinfo) -> Window | None:
        start = parse_instant(entry["start"], tz)
        if ("duration" in entry) == ("end" in entry):
            self.error(line_of(entry, "start"), "a one-off window needs either a duration or an end (not both)")
            return None
        if "duration" in entry:
            try:
                end = start.astimezone(UTC) + self._duration(entry)  # elapsed time, across DST too
            except OverflowError:
                self.error(line_of(entry, "duration"), "the window would end after the year 9999")
                return None
        else:
            end = parse_instant(entry["end"], tz)
            if end <= start:
                self.error(line_of(entry, "end"), f"end {entry['end']} is not after start {entry['start']}")
                return None
        if self.now is not None and end <= self.now:
            self.warn(
                line_of(entry, "start"), f"one-off window ended in the past ({end.astimezone(tz):%Y-%m-%d %H:%M})"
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


def _did_you_mean(key: Any, known: set[str]) -> str:
    """``: did you mean 'map'?`` for a near miss (``mapp``), else nothing."""
    if not isinstance(key, str) or len(key) > 40:
        return ""
    close = difflib.get_close_matches(key.lower(), sorted(known), n=1, cutoff=0.6)
    return f": did you mean {close[0]!r}?" if close else ""


def _never_in_a_year(window: Window, excepted: Window, now: datetime, tz: tzinfo) -> bool:
    """Whether ``window`` starts in the coming year but ``excepted`` (it with its ``except:``)
    never does: asked for the next occurrence only (a minutely cron's year is 525,600 starts,
    past what a question may walk); a question that would walk too far is no warning."""
    year = now + timedelta(days=366)
    try:
        kept = next_occurrences(excepted, now, tz, count=1)
        if kept and kept[0][0] < year:
            return False
        plain = next_occurrences(window, now, tz, count=1)
    except HorizonError:
        return False
    return bool(plain) and plain[0][0] < year


def _is_int_list(value: Any, n: int) -> bool:
    return (
        isinstance(value, (list, tuple))
        and len(value) == n
        and all(isinstance(v, int) and not isinstance(v, bool) for v in value)
    )


def check_text(
    path: Path,
    data: bytes,
    *,
    map_size: tuple[int, int] | None = None,
    grid: OccupancyGrid | None = None,
    now: datetime | None = None,
    comments: bool = False,
    parsed: Parsed | None = None,
    calendars: CalendarReader = read_source,
) -> tuple[Schedule | None, Any, list[Problem]]:
    """Parse and validate; returns (schedule or None, the YAML tree, problems). The tree keeps
    the file's comments only when asked (for a document that will be saved). ``parsed``: these
    bytes' tree already (from :func:`declared`), used if it is of the same bytes."""
    if parsed is not None and parsed.data == data and not comments:
        doc, problems = parsed.tree, list(parsed.problems)
    else:
        doc, problems = parse_text(path, data, comments=comments)
    if problems:
        return None, None, problems
    checker = _Checker(
        path, map_size or ((grid.width, grid.height) if grid is not None else None), grid, now, calendars
    )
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


def check_schedule(
    path: str | os.PathLike[str],
    *,
    map_size: tuple[int, int] | None = None,
    grid: OccupancyGrid | None = None,
    now: datetime | None = None,
    parsed: Parsed | None = None,
    calendars: CalendarReader = read_source,
) -> tuple[Schedule | None, list[Problem]]:
    """Validate a schedule file; every problem comes back, errors and warnings. ``parsed``: as
    :func:`check_text` (the file read again: what is checked is what is on disk now)."""
    path = Path(path)
    try:
        data = read_schedule_bytes(path)
    except ScheduleError as exc:
        return None, exc.problems
    schedule, _, problems = check_text(
        path, data, map_size=map_size, grid=grid, now=now, parsed=parsed, calendars=calendars
    )
    return schedule, problems


@dataclass(frozen=True, eq=False)
class Parsed:
    """A schedule's bytes and what they parse to: the map is read before the closures can be
    checked, and the check then takes this tree instead of parsing the same bytes again."""

    data: bytes
    tree: Any
    problems: tuple[Problem, ...]


@dataclass(frozen=True)
class Declared:
    """What a schedule file says of its site before it is checked: its map and Nav2's rules."""

    map_path: Path | None = None
    nav2: Rules | None = None
    is_schedule: bool = False  # a mapping with version or closures and no image: not a map's YAML
    is_map: bool = False  # a mapping with an image and a resolution: a map's YAML, not a schedule
    parsed: Parsed | None = field(default=None, compare=False, repr=False)  # for check_text


def declared(path: str | os.PathLike[str]) -> Declared:
    """The map and Nav2 rules a schedule file names, even if the rest of the file is invalid
    (the map is loaded by those rules before the closures can be checked against it)."""
    path = Path(path)
    try:
        data = read_regular(path, MAX_SCHEDULE_BYTES)
    except ReadError:
        return Declared()
    return declared_in(path, data)


def declared_in(path: Path, data: bytes) -> Declared:
    """:func:`declared` for the bytes ``data`` of the file at ``path`` (read once by the caller)."""
    doc, problems = parse_text(path, data)
    parsed = Parsed(data, doc, tuple(problems))
    if not isinstance(doc, CommentedMap) or problems:
        return Declared(parsed=parsed)
    value, rules = doc.get("map"), doc.get("nav2")
    found = None
    if isinstance(value, str) and value.strip():
        found = Path(value.strip())
        found = found if found.is_absolute() else path.parent / found
    is_schedule = "image" not in doc and bool({"version", "closures"} & set(doc))
    is_map = "image" in doc and "resolution" in doc
    return Declared(found, rules if rules in RULES else None, is_schedule, is_map, parsed)


def load_schedule(
    path: str | os.PathLike[str],
    *,
    map_size: tuple[int, int] | None = None,
    grid: OccupancyGrid | None = None,
    now: datetime | None = None,
    parsed: Parsed | None = None,
    calendars: CalendarReader = read_source,
) -> Schedule:
    """A valid schedule, or :class:`ScheduleError` listing every error."""
    schedule, problems = check_schedule(path, map_size=map_size, grid=grid, now=now, parsed=parsed, calendars=calendars)
    if schedule is None:
        raise ScheduleError([p for p in problems if p.severity == "error"])
    return schedule

"""Checking a schedule's ``crowds:``, with a line for every problem, as closures are checked.

crowds:
  - id: lunch-crowd
    label: Students to the cafeteria
    between: [n1, n2]          # two places, [x, y] pixels, or [x1, y1, x2, y2] areas
    rate: 30                   # people per minute, each way
    one_way: false             # true: only from the first end to the second
    speed: [1.34, 0.26]        # walking speed, m/s: mean and spread (standard deviation)
    radius: 0.23               # a person's body, m
    windows:
      - between: "11:30-13:30"
"""

from __future__ import annotations

import math
from datetime import tzinfo
from typing import Any, Protocol

from ruamel.yaml.comments import CommentedMap, CommentedSeq

from ..errors import brief
from .crowd import BODY_RADIUS_M, WALKING_SPEED_MPS, Crowd, End
from .parsing import line_of
from .schedule import ID_PATTERN
from .windows import Window

CROWD_KEYS = {"id", "label", "between", "rate", "one_way", "speed", "radius", "windows", "note"}
#: People per minute a flow may bring: a packed corridor 10 m wide passes about 1,000.
MAX_RATE_PER_MIN = 1000.0
MAX_CROWDS = 100


class _Checks(Protocol):
    map_size: tuple[int, int] | None

    def error(self, line: int | None, message: str) -> None: ...
    def warn(self, line: int | None, message: str) -> None: ...
    def windows(self, item: CommentedMap, tz: tzinfo) -> list[Window] | None: ...


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def crowds(checks: _Checks, doc: CommentedMap, tz: tzinfo, places: dict[str, tuple[int, int]]) -> list[Crowd]:
    raw = doc.get("crowds")
    if raw is None:
        return []
    if not isinstance(raw, CommentedSeq):
        checks.error(line_of(doc, "crowds"), "crowds must be a list of crowds")
        return []
    if len(raw) > MAX_CROWDS:
        checks.error(line_of(doc, "crowds"), f"a schedule may have at most {MAX_CROWDS} crowds, got {len(raw):,}")
        return []
    out: list[Crowd] = []
    seen: set[str] = set()
    for index, item in enumerate(raw):
        crowd = _crowd(checks, item, line_of(raw, index), tz, places)
        if crowd is None:
            continue
        if crowd.id in seen:
            checks.error(line_of(item, "id"), f"duplicate crowd id {brief(crowd.id)}")
            continue
        seen.add(crowd.id)
        out.append(crowd)
    return out


def _crowd(
    checks: _Checks, item: Any, line: int | None, tz: tzinfo, places: dict[str, tuple[int, int]]
) -> Crowd | None:
    if not isinstance(item, CommentedMap):
        checks.error(line, "a crowd must be a mapping with id, between, rate and windows")
        return None
    ok = True
    for key in item:
        if key not in CROWD_KEYS:
            checks.error(
                line_of(item, key), f"unknown key {brief(key)} in a crowd (expected {', '.join(sorted(CROWD_KEYS))})"
            )
            ok = False
    ident = item.get("id")
    if not isinstance(ident, str) or not ID_PATTERN.match(ident):
        checks.error(
            line_of(item, "id") or line, f"crowd id {brief(ident)} must be a name of letters, digits, '-', '_' or '.'"
        )
        ok = False
    label = item.get("label", "")
    if not isinstance(label, str):
        checks.error(line_of(item, "label"), "label must be text")
        ok = False
    ends = _ends(checks, item, line, places)
    rate = item.get("rate")
    if not _number(rate) or not 0 < rate <= MAX_RATE_PER_MIN:
        checks.error(
            line_of(item, "rate") or line,
            f"rate {brief(rate)} must be people per minute, more than 0 and at most {MAX_RATE_PER_MIN:,.0f}",
        )
        ok = False
    one_way = item.get("one_way", False)
    if not isinstance(one_way, bool):
        checks.error(line_of(item, "one_way"), f"one_way must be true or false, got {brief(one_way)}")
        ok = False
    speed = item.get("speed", list(WALKING_SPEED_MPS))
    if not (isinstance(speed, list) and len(speed) == 2 and all(_number(v) for v in speed)):
        checks.error(line_of(item, "speed"), f"speed must be [mean, spread] in m/s, got {brief(speed)}")
        ok = False
    elif not (0.1 <= speed[0] <= 3.0 and 0 <= speed[1] <= speed[0] / 2):
        checks.error(
            line_of(item, "speed"),
            f"speed [{speed[0]}, {speed[1]}]: a walking speed is 0.1 to 3 m/s, its spread at most half of it",
        )
        ok = False
    radius = item.get("radius", BODY_RADIUS_M)
    if not _number(radius) or not 0.1 <= radius <= 0.5:
        checks.error(line_of(item, "radius"), f"radius {brief(radius)} must be a person's, 0.1 to 0.5 m")
        ok = False
    windows = checks.windows(item, tz)
    if not ok or ends is None or windows is None:
        return None
    if not windows:
        checks.warn(line, f"crowd {brief(ident)} has no windows, so nobody ever walks there")
    names = tuple(str(v) if isinstance(v, str) else "" for v in item["between"])
    return Crowd(
        str(ident),
        ends,
        float(rate),
        tuple(windows),
        str(label),
        one_way,
        (float(speed[0]), float(speed[1])),
        float(radius),
        line,
        (names[0], names[1]),
    )


def _ends(
    checks: _Checks, item: CommentedMap, line: int | None, places: dict[str, tuple[int, int]]
) -> tuple[End, End] | None:
    value = item.get("between")
    where = line_of(item, "between") or line
    usage = "between must be two ends: place names, [x, y] pixels or [x1, y1, x2, y2] areas"
    if not isinstance(value, list) or len(value) != 2:
        checks.error(where, f"{usage}, got {brief(value)}")
        return None
    ends: list[End] = []
    for end in value:
        if isinstance(end, str):
            if end not in places:
                known = ", ".join(sorted(places)) or "none"
                checks.error(where, f"crowd end {brief(end)} is not a place (places: {known})")
                return None
            ends.append(places[end])
        elif (
            isinstance(end, list)
            and len(end) in (2, 4)
            and all(isinstance(v, int) and not isinstance(v, bool) for v in end)
        ):
            if len(end) == 4 and (end[2] <= end[0] or end[3] <= end[1]):
                checks.error(where, f"crowd area {brief(end)} is empty or inverted (x2 > x1 and y2 > y1)")
                return None
            size = checks.map_size
            if size and not all(0 <= x <= size[0] and 0 <= y <= size[1] for x, y in zip(end[0::2], end[1::2])):
                checks.error(where, f"crowd end {brief(end)} is outside the map ({size[0]} x {size[1]} pixels)")
                return None
            ends.append(tuple(int(v) for v in end))  # type: ignore[arg-type]
        else:
            checks.error(where, f"{usage}, got {brief(end)}")
            return None
    if ends[0] == ends[1]:
        checks.error(where, "a crowd's two ends must differ")
        return None
    return ends[0], ends[1]

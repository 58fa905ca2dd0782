"""The map's colours: one table, so the map, the legend and the timeline agree.

Colours are given in 24-bit; Rich reduces them for 256-colour terminals, and each pair that
must be told apart (free / unknown / occupied, active / later / disabled) stays distinct there.
"""

from __future__ import annotations

import numpy as np
from rich.color import Color
from rich.style import Style

# Codes of the downsampled map image (uint8): base classes first, then overlays.
FREE, WALL, UNKNOWN = 0, 1, 2
ACTIVE, ACTIVE_WALL, LATER, LATER_WALL, OFF, OFF_WALL = 3, 4, 5, 6, 7, 8
SELECTED, PATH, START, GOAL, ROBOT, CURSOR, BOX, SCAN, SWEPT, PERSON = 9, 10, 11, 12, 13, 14, 15, 16, 17, 18
SLOW, SLOW_WALL, SLOW_LATER, SLOW_LATER_WALL = 19, 20, 21, 22  # slow zones: driven through, no faster than the limit

HEX = {
    FREE: "#e4e4dc",
    WALL: "#1a1a1a",
    UNKNOWN: "#6f7b8f",  # blue-grey: apart from the greys of part-wall squares zoomed out
    ACTIVE: "#e0413c",
    ACTIVE_WALL: "#7a1f1c",
    LATER: "#f0a030",
    LATER_WALL: "#8a5a12",
    OFF: "#9d9dc4",
    OFF_WALL: "#505070",
    SELECTED: "#ffe14d",
    PATH: "#9b30ff",
    START: "#1fbf4f",
    GOAL: "#2f6fff",
    ROBOT: "#00d8ff",
    CURSOR: "#ff3fd2",
    BOX: "#ff7f00",
    SCAN: "#b8ff3c",
    SWEPT: "#c9a6ee",  # the ground the robot's body sweeps along the route
    PERSON: "#8b4513",  # a person walking (a crowd's window is open)
    SLOW: "#1f9e89",  # teal: apart from the closures' reds and oranges, and from the route's purple
    SLOW_WALL: "#0f4f45",
    SLOW_LATER: "#8fd8c8",
    SLOW_LATER_WALL: "#3f7a70",
}
#: Zoomed out, a square holding some wall, some unknown and some free cells is drawn in the mix of
#: their colours, in eighths: unknown by its share, wall by the square root of its share (a
#: one-pixel wall across a square of 16 is a mid grey, not a black square and not nothing), so
#: rooms, corridors and doors read at every zoom.
LEVELS = 8
MIX = 32  # codes MIX + wall * (LEVELS + 1) + unknown: wall and unknown in eighths, the rest free


def _blend(wall: int, unknown: int) -> str:
    free = LEVELS - wall - unknown
    channels = [
        round((free * int(HEX[FREE][i : i + 2], 16) + wall * int(HEX[WALL][i : i + 2], 16)
               + unknown * int(HEX[UNKNOWN][i : i + 2], 16)) / LEVELS)
        for i in (1, 3, 5)
    ]  # fmt: skip
    return "#" + "".join(f"{c:02x}" for c in channels)


#: (wall eighths, unknown eighths) -> the code that draws that mix; the pure ones are the classes.
MIXED = np.zeros((LEVELS + 1, LEVELS + 1), np.uint8)
for _wall in range(LEVELS + 1):
    for _unknown in range(LEVELS + 1 - _wall):
        _code = {(0, 0): FREE, (LEVELS, 0): WALL, (0, LEVELS): UNKNOWN}.get(
            (_wall, _unknown), MIX + _wall * (LEVELS + 1) + _unknown
        )
        MIXED[_wall, _unknown] = _code
        if _code >= MIX:
            HEX[_code] = _blend(_wall, _unknown)
#: Codes that are mostly wall (half or more): a closure over them is drawn as over a wall.
WALLISH = np.zeros(256, bool)
WALLISH[WALL] = True
WALLISH[[int(MIXED[w, u]) for w in range(LEVELS // 2, LEVELS + 1) for u in range(LEVELS + 1 - w)]] = True

COLORS = {code: Color.parse(value) for code, value in HEX.items()}

#: What each colour on the map means, for the help screen's legend (in the map's own colours).
LEGEND = [
    (FREE, "free space"),
    (WALL, "wall (occupied)"),
    (UNKNOWN, "unknown space"),
    (ACTIVE, "closure, closed now"),
    (LATER, "closure, closes later"),
    (OFF, "closure, disabled"),
    (SLOW, "slow zone, slowing now (driven through at its limit)"),
    (SLOW_LATER, "slow zone, slows later"),
    (ACTIVE_WALL, "a closure over a real wall (the wall stays)"),
    (SELECTED, "the selected closure's outline"),
    (BOX, "the box or polygon being drawn"),
    (PATH, "the route"),
    (SWEPT, "the ground the robot's body sweeps (zoomed in)"),
    (START, "start"),
    (GOAL, "goal"),
    (ROBOT, "the robot (an arrow shows its heading)"),
    (PERSON, "a person walking (a crowd of the schedule walks now)"),
    (SCAN, "what the laser sees (v)"),
    (CURSOR, "the cursor"),
]

#: A named place's label on the map: dark text on a pale tag, readable over any colour.
LABEL_STYLE = Style(color="#111111", bgcolor="#fff4b0", bold=True)

# A closure's state -> (fill code, code where it covers a wall)
STATE_CODES = {
    "active": (ACTIVE, ACTIVE_WALL),
    "later": (LATER, LATER_WALL),
    "off": (OFF, OFF_WALL),
    "slow": (SLOW, SLOW_WALL),
    "slow-later": (SLOW_LATER, SLOW_LATER_WALL),
}
#: A closure's state -> the colour its list mark and timeline lane are drawn in.
STATE_HEX = {state: HEX[fill] for state, (fill, _) in STATE_CODES.items()}

_styles: dict[tuple[int, int], Style] = {}


def half_block(top: int, bottom: int) -> Style:
    """The style of '▀' showing ``top`` above ``bottom``."""
    key = (top, bottom)
    style = _styles.get(key)
    if style is None:
        style = _styles[key] = Style(color=COLORS[top], bgcolor=COLORS[bottom])
    return style

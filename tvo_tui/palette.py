"""The map's colours: one table, so the map, the legend and the timeline agree.

Colours are given in 24-bit; Rich reduces them for 256-colour terminals, and each pair that
must be told apart (free / unknown / occupied, active / later / disabled) stays distinct there.
"""

from __future__ import annotations

from rich.color import Color
from rich.style import Style

# Codes of the downsampled map image (uint8): base classes first, then overlays.
FREE, WALL, UNKNOWN = 0, 1, 2
ACTIVE, ACTIVE_WALL, LATER, LATER_WALL, OFF, OFF_WALL = 3, 4, 5, 6, 7, 8
SELECTED, PATH, START, GOAL, ROBOT, CURSOR, BOX, SCAN, SWEPT = 9, 10, 11, 12, 13, 14, 15, 16, 17

HEX = {
    FREE: "#e4e4dc",
    WALL: "#1a1a1a",
    UNKNOWN: "#7c7c7c",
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
}
COLORS = {code: Color.parse(value) for code, value in HEX.items()}

#: What each colour on the map means, for the help screen's legend (in the map's own colours).
LEGEND = [
    (FREE, "free space"),
    (WALL, "wall (occupied)"),
    (UNKNOWN, "unknown space"),
    (ACTIVE, "closure, closed now"),
    (LATER, "closure, closes later"),
    (OFF, "closure, disabled"),
    (ACTIVE_WALL, "a closure over a real wall (the wall stays)"),
    (SELECTED, "the selected closure's outline"),
    (BOX, "the box or polygon being drawn"),
    (PATH, "the route"),
    (SWEPT, "the ground the robot's body sweeps (zoomed in)"),
    (START, "start"),
    (GOAL, "goal"),
    (ROBOT, "the robot (an arrow shows its heading)"),
    (SCAN, "what the laser sees (v)"),
    (CURSOR, "the cursor"),
]

#: A named place's label on the map: dark text on a pale tag, readable over any colour.
LABEL_STYLE = Style(color="#111111", bgcolor="#fff4b0", bold=True)

# A closure's state -> (fill code, code where it covers a wall)
STATE_CODES = {"active": (ACTIVE, ACTIVE_WALL), "later": (LATER, LATER_WALL), "off": (OFF, OFF_WALL)}

_styles: dict[tuple[int, int], Style] = {}


def half_block(top: int, bottom: int) -> Style:
    """The style of '▀' showing ``top`` above ``bottom``."""
    key = (top, bottom)
    style = _styles.get(key)
    if style is None:
        style = _styles[key] = Style(color=COLORS[top], bgcolor=COLORS[bottom])
    return style

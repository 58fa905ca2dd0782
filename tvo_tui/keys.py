"""The console's keys, in one place: the map's, the screen's, and how the help screen groups them.

Every binding has an id (the help screen groups by it) and a description (the footer and the
command palette show it).
"""

from __future__ import annotations

from textual.binding import Binding

STEP_BIG = 10


def _move(key: str, dx: int, dy: int, name: str) -> Binding:
    return Binding(key, f"move_cursor({dx},{dy})", name, show=False, id=f"move_cursor_{key.replace('+', '_')}")


#: Keys of the map view: pointing, zooming, drawing a box.
MAP: list[Binding] = [
    _move("up", 0, -1, "Cursor up"),
    _move("down", 0, 1, "Cursor down"),
    _move("left", -1, 0, "Cursor left"),
    _move("right", 1, 0, "Cursor right"),
    _move("k", 0, -1, "Cursor up"),
    _move("j", 0, 1, "Cursor down"),
    _move("h", -1, 0, "Cursor left"),
    _move("l", 1, 0, "Cursor right"),
    _move("shift+up", 0, -STEP_BIG, "Cursor up fast"),
    _move("shift+down", 0, STEP_BIG, "Cursor down fast"),
    _move("shift+left", -STEP_BIG, 0, "Cursor left fast"),
    _move("shift+right", STEP_BIG, 0, "Cursor right fast"),
    _move("K", 0, -STEP_BIG, "Cursor up fast"),
    _move("J", 0, STEP_BIG, "Cursor down fast"),
    _move("H", -STEP_BIG, 0, "Cursor left fast"),
    _move("L", STEP_BIG, 0, "Cursor right fast"),
    Binding("n", "new_box", "New", id="new_box"),
    Binding("o", "polygon", "Polygon", id="polygon"),
    Binding("enter", "confirm_box", "Confirm", id="confirm_box"),
    Binding("backspace", "drop_vertex", "Drop vertex", id="drop_vertex"),
    Binding("escape", "cancel_box", "Cancel", id="cancel_box"),
    Binding("z", "zoom(1)", "Zoom in", show=False, id="zoom_in"),
    Binding("Z", "zoom(-1)", "Zoom out", show=False, id="zoom_out"),
    Binding("f", "fit", "Fit map", show=False, id="fit"),
]

#: Keys of the console screen: editing closures, the route, the clock, saving.
CONSOLE: list[Binding] = [
    Binding("e", "edit", "Edit", id="edit"),
    Binding("r", "reshape", "Redraw", show=False, id="reshape"),
    Binding("m", "move_closure", "Move", show=False, id="move_closure"),
    Binding("w", "seal", "Seal gap", id="seal"),
    Binding("d", "delete", "Del", id="delete"),
    Binding("x", "toggle_enabled", "On/off", id="toggle_enabled"),
    Binding("u", "undo", "Undo", id="undo"),
    Binding("ctrl+z", "undo", "Undo", show=False, id="undo_z"),
    Binding("U", "redo", "Redo", show=False, id="redo"),
    Binding("ctrl+y", "redo", "Redo", show=False, id="redo_y"),
    Binding("ctrl+s", "save", "Save", id="save"),
    # Help and quit come before the route keys: on an 80-column terminal the footer is cut.
    Binding("question_mark", "help", "Help", key_display="?", id="help"),
    Binding("q", "quit", "Quit", id="quit"),
    Binding("s", "set_end('start')", "Start", id="set_start"),
    Binding("g", "set_end('goal')", "Goal", id="set_goal"),
    Binding("p", "place", "Place", show=False, id="place"),
    Binding("colon", "go_to", "Go to", show=False, key_display=":", id="go_to"),
    # One key, two words: the footer says what space will do now (see check_action).
    Binding("space", "run_pause", "Run", id="run_pause"),
    Binding("space", "pause", "Pause", id="pause"),
    Binding("a", "again", "Again", id="again"),
    Binding("left_square_bracket", "clock_step(-15)", "-15 min", show=False, key_display="[", id="clock_back"),
    Binding("right_square_bracket", "clock_step(15)", "+15 min", show=False, key_display="]", id="clock_forward"),
    Binding("t", "jump_time", "Time", id="jump_time"),
    Binding("A", "agenda", "Agenda", show=False, id="agenda"),
    Binding("C", "crowd_test", "Crowd test", show=False, id="crowd_test"),
    Binding("plus", "faster", "Faster", show=False, key_display="+", id="faster"),
    Binding("minus", "slower", "Slower", show=False, key_display="-", id="slower"),
    Binding("c", "next_closure", "Next closure", show=False, id="next_closure"),
    Binding("v", "toggle_scan", "Laser layer", show=False, id="toggle_scan"),
]

GROUPS = [
    ("Map", ["move_cursor", "zoom_in", "zoom_out", "fit", "next_closure", "toggle_scan"]),
    (
        "Closures",
        [
            "new_box",
            "polygon",
            "confirm_box",
            "drop_vertex",
            "cancel_box",
            "edit",
            "reshape",
            "move_closure",
            "seal",
            "delete",
            "toggle_enabled",
            "undo",
            "undo_z",
            "redo",
            "redo_y",
            "save",
        ],
    ),
    (
        "Route and time",
        [
            "set_start",
            "set_goal",
            "place",
            "go_to",
            "clock_back",
            "clock_forward",
            "jump_time",
            "agenda",
            "crowd_test",
            "run_pause",
            "again",
            "pause",
            "faster",
            "slower",
        ],
    ),
    ("Console", ["help", "command_palette", "quit", "quit_ctrl_q"]),
]

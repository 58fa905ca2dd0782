"""From the editing session to what each widget shows: rows, lanes, the map's overlay, the status.

Plain functions over plain data, no Textual (an import contract says so): the screen calls them
and sets the results on its widgets, and unit tests call them directly.
"""

from __future__ import annotations

from collections.abc import Sequence
from datetime import datetime, tzinfo

import numpy as np

from tvo_core.maps.grid import OccupancyGrid
from tvo_core.maps.polygon import Shape
from tvo_core.planning.impact import Effect
from tvo_core.robot.simulate import EventKind, Frame

from .editing import Change, EditSession
from .formatting import shape_text, when_text, windows_text
from .views import Lane, Overlay, Row, Status

LIST_ROWS = 40  # closures the list shows around the selection
MAX_LANES = 200  # the timeline has room for a few lanes; beyond this many nobody could read them
#: The robot's events worth a toast, and those said as a warning (typed: a kind the core never
#: emits is a type error here).
ROBOT_NEWS: tuple[EventKind, ...] = ("replan", "blocked", "escape", "arrived", "resume", "timeout", "stopped")
ROBOT_WARNINGS: tuple[EventKind, ...] = ("blocked", "timeout", "stopped")
Note = tuple[str, str, str]  # text, title, severity


def closure_rows(session: EditSession, now: datetime) -> tuple[tuple[Row, ...], tuple[int, int], str]:
    """The list's rows around the selection (words for thousands nobody sees would cost seconds),
    how many are hidden above and below, and its title."""
    closures = session.closures
    ledger = session.ledger(now)
    index = next((i for i, c in enumerate(closures) if c.id == session.selected), 0)
    first = max(0, min(index - LIST_ROWS // 2, len(closures) - LIST_ROWS))
    shown = closures[first : first + LIST_ROWS]
    rows = tuple(
        Row(c.id, c.title, session.state_of(c), when_text(c, now, session.tz, ledger), windows_text(c, session.tz))
        for c in shown
    )
    name = session.doc.path.name if session.doc.path else "new schedule"
    title = f"Closures · {name}{' (demo)' if session.demo else ''}"
    return rows, (first, len(closures) - first - len(shown)), title


def day_lanes(session: EditSession, start: datetime, end: datetime) -> tuple[Lane, ...]:
    """Each closure's windows over ``[start, end)`` as fractions of it, from the session's ledger."""
    span = (end - start).total_seconds()
    intervals = session.ledger().intervals  # the same day, worked out once per edit
    return tuple(
        Lane(
            c.id,
            tuple(
                ((max(a, start) - start).total_seconds() / span, (min(b, end) - start).total_seconds() / span)
                for a, b in intervals.get(c.id, ())
                if a < end
            ),
            session.state_of(c),
        )
        for c in session.closures[:MAX_LANES]
    )


def map_overlay(
    session: EditSession,
    path: np.ndarray | None,
    frame: Frame | None,
    scan: np.ndarray | None,
    body_radius: float,
    people: np.ndarray | None = None,
) -> Overlay:
    selected = session.selected_closure
    return Overlay(
        closures=tuple((c.shape, session.state_of(c)) for c in session.closures),
        selected=selected.shape if selected else None,
        path=path,
        start=session.start,
        goal=session.goal,
        robot=(frame.x, frame.y, frame.theta) if frame is not None else None,
        scan=scan,
        body_radius=body_radius,
        places=tuple((name, x, y) for name, (x, y) in session.places.items()),
        people=people,
    )


def scan_from(grid: OccupancyGrid, frame: Frame | None, start: tuple[int, int] | None) -> np.ndarray | None:
    """Where the laser's beams hit, seen from the robot (or from the start when idle)."""
    from tvo_core.sensing.laser import hits_in_pixels  # numba: loaded when the scan is first shown

    if frame is not None:
        return hits_in_pixels(grid, frame.x, frame.y, frame.theta)
    return hits_in_pixels(grid, start[0] + 0.5, start[1] + 0.5, 0.0) if start is not None else None


def mode_text(
    session: EditSession,
    drawn: Shape | None,
    frame: Frame | None,
    driving: bool,
    resolution: float,
    moving: bool = False,
    preparing: bool = False,
) -> str:
    """The status bar's mode: a shape being drawn or moved (with its size in metres), the robot
    under way, or nothing."""
    if drawn is not None:
        verb = "MOVE" if moving else f"REDRAW {session.reshaping}" if session.reshaping else "DRAW"
        return f"{verb} {shape_text(drawn, resolution)}"
    if preparing:
        return "ROBOT setting off: preparing the planner (and the crowd's walk; the first run only)…"
    if driving and frame is not None:
        if not session.clock.running:  # the clock stopped: so is the robot, whatever its last speed
            return f"ROBOT paused ({frame.status} at {frame.speed:.2f} m/s when the clock stopped)"
        among = f" among {len(frame.people)} people" if frame.people is not None else ""
        return f"ROBOT {frame.status} {frame.speed:.2f} m/s{among}"
    selected = session.selected_closure
    if selected is not None:
        return f"SELECTED {selected.id}: {shape_text(selected.shape, resolution)}"
    return ""


def status_line(
    session: EditSession, cell: tuple[int, int], world: tuple[float, float], mode: str, route: str, robot: str
) -> Status:
    clock = session.clock
    return Status(
        cell=cell,
        world=world,
        local=clock.now.astimezone(session.tz),
        clock_label=clock.label(),
        active=tuple(c.id for c in session.active_closures() if c.is_keepout),
        mode=mode,
        route=route,
        robot=robot,
        slowed=tuple(c.id for c in session.active_closures() if not c.is_keepout),
    )


def robot_news(frames: Sequence[Frame]) -> list[Note]:
    """The robot's events worth a toast: replans, escapes, waiting, arrival."""
    out = []
    for frame in frames:
        for event in frame.events:
            if event.kind in ROBOT_NEWS:
                warn = event.kind in ROBOT_WARNINGS
                out.append((event.detail, f"Robot: {event.kind}", "warning" if warn else "information"))
    return out


def change_news(change: Change, tz: tzinfo) -> list[Note]:
    """What a window opening or closing tells the operator."""
    at = f"{change.at.astimezone(tz):%H:%M}"
    return [(f"'{cid}' is closed from {at}", "Window opened", "information") for cid in change.opened] + [
        (f"'{cid}' is open again from {at}", "Window closed", "information") for cid in change.closed
    ]


def effect_words(effect: Effect) -> str:
    """What one effect of a closure is, as the impact panel says it."""
    places = effect.places
    if effect.kind == "inside":
        return f"{places[0]} is inside it"
    if effect.kind == "cut_off":
        return f"cuts off {', '.join(places)}"
    if effect.kind == "unreachable":
        return f"no route from {places[0]} to {places[1]}"
    return f"{places[0]} to {places[1]} {effect.percent or 0.0:+.1f} %"


def impact_summary(effects: Sequence[Effect], tz: tzinfo, *, spans: bool = True) -> list[tuple[str, str]]:
    """(style, line) per distinct effect, worst first, with when it first happens (``spans``)."""
    rank = {"inside": 0, "cut_off": 1, "unreachable": 2, "longer": 3}
    seen: dict[str, Effect] = {}
    for effect in sorted(effects, key=lambda e: (rank[e.kind], e.start)):
        seen.setdefault(effect_words(effect), effect)
    out = []
    for words, e in seen.items():
        style = "bold red" if e.kind in ("inside", "cut_off", "unreachable") else "yellow"
        when = f" {e.start.astimezone(tz):%H:%M}-{e.end.astimezone(tz):%H:%M}" if spans else ""
        out.append((style, words + when))
    return out

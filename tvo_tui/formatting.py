"""How the console says things: times relative to the clock, when a closure applies, the route.

Plain functions over plain data, so the words are unit-tested without a terminal.
"""

from __future__ import annotations

from datetime import datetime, timedelta, tzinfo

from tvo_core.maps.geometry import Rect
from tvo_core.maps.polygon import Shape
from tvo_core.planning.planner import Path
from tvo_core.planning.slow_zones import Pace
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.timeline import Ledger
from tvo_core.schedules.windows import AlwaysWindow


def plural(count: int, one: str, many: str) -> str:
    """``1 vertex``, ``3 vertices``."""
    return f"{count:,} {one if count == 1 else many}"


def clock_text(at: datetime, now: datetime, tz: tzinfo, *, past: bool = False) -> str:
    """``13:30``, ``13:30 tomorrow`` (``yesterday 13:30`` with ``past``) or ``Tue 15 Dec 13:30``,
    read from ``now``."""
    local, today = at.astimezone(tz), now.astimezone(tz)
    if local.date() == today.date():
        return f"{local:%H:%M}"
    if not past and local.date() == (today + timedelta(days=1)).date():
        return f"{local:%H:%M} tomorrow"
    if past and local.date() == (today - timedelta(days=1)).date():
        return f"yesterday {local:%H:%M}"
    return f"{local:%a %d %b %H:%M}"


def when_text(closure: Closure, now: datetime, tz: tzinfo, ledger: Ledger | None = None) -> str:
    """What the closure does next: ``closed until 13:30``, ``closes 11:30 tomorrow``. With a
    ``ledger`` covering ``now``, an interval that ends inside it is read from it; else (or when it
    runs past the ledger's end) the closure is asked, which walks its windows."""
    if not closure.enabled:
        return "disabled"
    if not closure.windows:
        return "no window: never applies"
    slow = closure.limit is not None  # a slow zone: "0.3 m/s until 13:30", "slows to 0.3 m/s 11:30"
    limit = closure.limit.text() if closure.limit is not None else ""
    if any(isinstance(w, AlwaysWindow) for w in closure.windows):
        # not until the end of the week the windows are walked over
        return f"{limit} until removed" if slow else "closed until removed"
    known = ledger.next_interval(closure.id, now) if ledger is not None else None
    interval = known or closure.next_interval(now, tz)
    if interval is None:
        return "no further windows"
    start, end = interval
    if start <= now:
        return f"{limit} until {clock_text(end, now, tz)}" if slow else f"closed until {clock_text(end, now, tz)}"
    return f"slows to {limit} {clock_text(start, now, tz)}" if slow else f"closes {clock_text(start, now, tz)}"


def shape_text(shape: Shape, resolution: float) -> str:
    """A shape as the operator reads it: in pixels, and its size and area in metres."""
    area = f"{shape.area * resolution * resolution:.2f} m²"
    if isinstance(shape, Rect):
        w, h = shape.width * resolution, shape.height * resolution
        return f"rect {shape} ({shape.width} x {shape.height} px, {w:.2f} x {h:.2f} m, {area})"
    b = shape.bounds
    return f"polygon of {plural(len(shape.vertices), 'vertex', 'vertices')} ({b.width * resolution:.2f} x {b.height * resolution:.2f} m, {area})"


def windows_text(closure: Closure, tz: tzinfo) -> str:
    return "; ".join(w.describe(tz) for w in closure.windows) or "no window"


def route_text(path: Path | None, error: str | None, baseline: float | None, pace: Pace, *, ends_set: bool) -> str:
    """The status bar's route: length in pixels and metres, the change against no closures, and
    its time when slow zones make it longer than the length at the top speed says."""
    if not ends_set:
        return "route: set start (s) and goal (g)"
    if error:
        return f"no route: {error}"
    if path is None:
        return "route: planning…"
    text = f"{path.length:.0f} px ({path.length * pace.cell_m:.1f} m)"
    if baseline:
        text += f", {(path.length / baseline - 1) * 100:+.1f} %"
    at_top = path.length * pace.cell_m / pace.top_speed
    if path.time_s is not None and path.time_s > at_top + 0.05:
        text += f", {duration_text(path.time_s)} through slow zones (+{path.time_s - at_top:.0f} s)"
    return text


def duration_text(seconds: float) -> str:
    """``2:29`` (minutes and seconds), ``1:02:05`` past an hour."""
    whole = round(seconds)
    hours, rest = divmod(whole, 3600)
    minutes, secs = divmod(rest, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes}:{secs:02d}"

"""The timeline strip: each closure's windows over the coming 24 hours, a marker at now, how
long the route is in each stretch of the day, and (for a site with places) when closures cut
a place off or shut one in."""

from __future__ import annotations

from collections.abc import Sequence

from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget

from .. import palette as P
from ..views import Lane

SPARK = "▁▂▃▄▅▆▇█"
LABEL = 12


class Timeline(Widget):
    """Set ``lanes``, ``now_frac``, ``start_hour``, ``forecast`` and ``cut_off``; it draws them
    (the route and the places shut in over the day are worked out by
    :class:`~tvo_tui.widgets.day_forecaster.DayForecaster`)."""

    lanes: reactive[tuple[Lane, ...]] = reactive(tuple, layout=True)
    now_frac: reactive[float] = reactive(0.0)
    start_hour: reactive[int] = reactive(0)
    forecast: reactive[tuple[tuple[float, float | None], ...]] = reactive(tuple)
    #: Stretches (fractions of the day) during which a place is cut off or inside a closure,
    #: with the places; None: the site has no places to look after.
    cut_off: reactive[tuple[tuple[float, float, str], ...] | None] = reactive(None, layout=True)

    _columns_for: tuple[object, int] | None = None
    _columns: dict[tuple[str, tuple[tuple[float, float], ...]], list[bool]]  # set with _columns_for

    def _lane_columns(self, lane: Lane, width: int) -> list[bool]:
        """A lane's columns, kept while the lanes and the width stay: a tick moves only the now line."""
        if self._columns_for != (self.lanes, width):
            self._columns_for, self._columns = (self.lanes, width), {}
        key = (lane.name, lane.spans)
        if key not in self._columns:
            self._columns[key] = _columns(lane.spans, width)
        return self._columns[key]

    def get_content_height(self, container, viewport, width: int) -> int:
        return 2 + max(1, len(self.lanes)) + (self.cut_off is not None)

    def _scale(self, width: int) -> Text:
        text = Text(" " * LABEL, style="dim")
        bar = [" "] * width
        for h in range(0, 24, 3):
            col = int(h / 24 * width)
            label = f"{(self.start_hour + h) % 24:02d}"
            for i, ch in enumerate(label):
                if col + i < width:
                    bar[col + i] = ch
        text.append("".join(bar), style="dim")
        return text

    def render(self) -> Text:
        width = max(8, self.size.width - LABEL)
        now_col = min(width - 1, int(self.now_frac * width))
        out = self._scale(width)
        out.append("\n")
        if not self.lanes:
            out.append(f"{'':<{LABEL}}" + "no closures", style="dim")
            out.append("\n")
        # The route and cut-off lanes always show; closures get the rows left (see _fitted).
        room = self.size.height - 2 - (self.cut_off is not None) if self.size.height else len(self.lanes)
        for lane in _fitted(self.lanes, max(1, room)):
            colour = P.STATE_HEX[lane.state]
            name = lane.name if len(lane.name) < LABEL else lane.name[: LABEL - 2] + "…"
            out.append(f"{name:<{LABEL}}", style="bold")
            on = self._lane_columns(lane, width)
            marker = ("┃" if on[now_col] else "│", f"bold {P.HEX[P.CURSOR]}")
            _append_runs(out, [("█", colour) if hit else ("·", "dim") for hit in on], now_col, marker)
            out.append("\n")
        if self.cut_off is not None:
            out.append(f"{'cut off':<{LABEL}}", style="bold")
            hits = _columns([(a, b) for a, b, _ in self.cut_off], width)
            _append_runs(out, [("✕", P.HEX[P.ACTIVE]) if hit else ("·", "dim") for hit in hits])
            out.append("\n")
        out.append(f"{'route':<{LABEL}}", style="bold")
        lengths = [v for _, v in self.forecast if v is not None]
        if self.forecast and not lengths:
            out.append("no route at any time of the day (the status bar says why)", style=P.HEX[P.ACTIVE])
            return out
        if not self.forecast:
            out.append("set a start (s) and a goal (g) to see the route over the day", style="dim")
            return out
        lo, hi = min(lengths), max(lengths)
        points = sorted(self.forecast)
        for col in range(width):
            frac = (col + 0.5) / width
            value = None
            for start, length in points:
                if start <= frac:
                    value = length
            if value is None:
                out.append("✕", style=P.HEX[P.ACTIVE])
            else:
                level = 0 if hi == lo else int((value - lo) / (hi - lo) * (len(SPARK) - 1))
                out.append(SPARK[level], style=P.HEX[P.PATH] if col != now_col else f"bold {P.HEX[P.CURSOR]}")
        return out


def _columns(spans: Sequence[tuple[float, float]], width: int) -> list[bool]:
    """Which of ``width`` columns show a span: each column shows the state at its middle."""
    middles = [(col + 0.5) / width for col in range(width)]
    return [any(a <= middle < b for a, b in spans) for middle in middles]


def _append_runs(
    out: Text, cells: list[tuple[str, str]], mark: int = -1, marker: tuple[str, str] | None = None
) -> None:
    """Append one character per cell, joined into runs of one style: a hundred lanes a tick
    stay cheap. Column ``mark`` shows ``marker`` instead (the now line)."""
    if marker is not None and 0 <= mark < len(cells):
        cells = cells[:mark] + [marker] + cells[mark + 1 :]
    run, style = "", None
    for ch, st in cells:
        if st != style and run:
            out.append(run, style=style)
            run = ""
        run += ch
        style = st
    if run:
        out.append(run, style=style)


def _fitted(lanes: tuple[Lane, ...], room: int) -> tuple[Lane, ...]:
    """The lanes that fit in ``room`` rows: all of them, or the active ones first, then those
    with a window in the day, in the file's order, and one last lane that stands for the rest
    ("+ 95 more"), closed wherever any of them is."""
    if len(lanes) <= room:
        return lanes
    rank = sorted(range(len(lanes)), key=lambda i: (lanes[i].state != "active", not lanes[i].spans))
    keep = sorted(rank[: room - 1])
    rest = [lanes[i] for i in rank[room - 1 :]]
    spans = tuple(span for lane in rest for span in lane.spans)
    state = "active" if any(lane.state == "active" for lane in rest) else "later"
    return tuple(lanes[i] for i in keep) + (Lane(f"+ {len(rest)} more", spans, state),)

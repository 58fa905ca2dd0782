"""The timeline strip: each closure's windows over the coming 24 hours, a marker at now, how
long the route is in each stretch of the day, and (for a site with places) when closures cut
a place off or shut one in."""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from dataclasses import dataclass
from datetime import datetime, tzinfo
from typing import TYPE_CHECKING

from rich.text import Text
from textual import work
from textual.message import Message
from textual.reactive import reactive
from textual.widget import Widget
from textual.worker import get_current_worker

from tvo_core.planning.footprint import BodyGrid
from tvo_core.planning.forecast import Forecaster, Stretch
from tvo_core.schedules.closure import Closure

if TYPE_CHECKING:
    from tvo_core.planning.impact import SiteImpact

from .. import palette as P
from ..views import Lane

SPARK = "▁▂▃▄▅▆▇█"
LABEL = 12


class Timeline(Widget):
    """Set ``lanes``, ``now_frac``, ``hours`` (labels) and ``forecast``; it draws them."""

    lanes: reactive[tuple[Lane, ...]] = reactive(tuple, layout=True)
    now_frac: reactive[float] = reactive(0.0)
    start_hour: reactive[int] = reactive(0)
    forecast: reactive[tuple[tuple[float, float | None], ...]] = reactive(tuple)
    #: Stretches (fractions of the day) during which a place is cut off or inside a closure,
    #: with the places; None: the site has no places to look after.
    cut_off: reactive[tuple[tuple[float, float, str], ...] | None] = reactive(None, layout=True)

    @dataclass
    class ForecastReady(Message):
        """The route over the day came back from the worker; ``key`` names the request."""

        key: Hashable
        start: datetime
        end: datetime
        stretches: list[Stretch]

    _forecast_key: Hashable = None
    _site_key: Hashable = None
    _forecaster: tuple[Hashable, Forecaster] | None = None
    _columns_for: tuple[object, int] | None = None
    _columns: dict[tuple[str, tuple[tuple[float, float], ...]], list[bool]]  # set with _columns_for
    _impact: tuple[Hashable, SiteImpact] | None = None

    @dataclass
    class SiteReady(Message):
        key: Hashable
        spans: tuple[tuple[float, float, str], ...]

    def request_site(
        self,
        key: Hashable,
        body: BodyGrid,
        places: dict[str, tuple[int, int]],
        closures: Sequence[Closure],
        start: datetime,
        end: datetime,
        tz: tzinfo,
    ) -> None:
        """Find, in a worker, the stretches of ``[start, end)`` when a place is cut off."""
        if len(places) < 2:
            self._site_key, self.cut_off = None, None
        elif (key, start) != self._site_key:
            self._site_key = (key, start)
            self._site((key, start), body, dict(places), tuple(closures), start, end, tz)

    @work(thread=True, exclusive=True, group="site")
    def _site(self, key, body, places, closures, start, end, tz) -> None:  # noqa: ANN001 - as request_site
        from tvo_core.errors import CapError
        from tvo_core.planning.impact import SiteImpact
        from tvo_core.schedules.timeline import timeline

        # Kept while the schedule, places and body stay: the day shown moves on the hour, and
        # the sets it meets again are answered from what this impact remembers.
        same = (key[0], body)
        if self._impact is None or self._impact[0] != same:
            try:
                impact = SiteImpact.for_body(body, places, closures)
            except CapError:  # too many places to weigh: the lanes show no shut-in spans (the panel says why)
                return
            self._impact = (same, impact)
        impact = self._impact[1]
        span = (end - start).total_seconds()
        spans = []
        worker = get_current_worker()
        for stretch in timeline(closures, start, end, tz):
            if worker.is_cancelled:
                return  # a newer request (an edit, another day) replaces this one
            shut = impact.shut_in(stretch.active)
            if shut:
                a = (stretch.start - start).total_seconds() / span
                b = (stretch.end - start).total_seconds() / span
                spans.append((a, b, ", ".join(shut)))
        self.post_message(self.SiteReady(key, tuple(spans)))

    def on_timeline_site_ready(self, message: SiteReady) -> None:
        message.stop()
        if message.key == self._site_key:
            self.cut_off = message.spans

    def request_forecast(
        self,
        key: Hashable,
        body: BodyGrid,
        closures: Sequence[Closure],
        ends: tuple[tuple[int, int], tuple[int, int]] | None,
        start: datetime,
        end: datetime,
        tz: tzinfo,
    ) -> None:
        """Plan the route for each stretch of ``[start, end)`` in a worker; ``key`` skips repeats."""
        if ends is None:
            self._forecast_key, self.forecast = None, ()
        elif (key, start) != self._forecast_key:
            self._forecast_key = (key, start)
            self._forecast((key, start), body, tuple(closures), ends, start, end, tz)

    @work(thread=True, exclusive=True, group="forecast")
    def _forecast(
        self,
        key: tuple[Hashable, datetime],
        body: BodyGrid,
        closures: tuple[Closure, ...],
        ends: tuple[tuple[int, int], tuple[int, int]],
        start: datetime,
        end: datetime,
        tz: tzinfo,
    ) -> None:
        same = (key[0], body)  # as for the site: kept while the route's ends and schedule stay
        if self._forecaster is None or self._forecaster[0] != same:
            self._forecaster = (same, Forecaster(body.base(), closures, *ends, grow=body.radius_cells))
        worker = get_current_worker()
        stretches = self._forecaster[1].over(start, end, tz, stop=lambda: worker.is_cancelled)
        if stretches is not None:
            self.post_message(self.ForecastReady(key, start, end, stretches))

    def on_timeline_forecast_ready(self, message: ForecastReady) -> None:
        message.stop()
        if message.key == self._forecast_key:
            span = (message.end - message.start).total_seconds()
            self.forecast = tuple(
                ((st.start - message.start).total_seconds() / span, st.length) for st in message.stretches
            )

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
            colour = {"active": P.HEX[P.ACTIVE], "later": P.HEX[P.LATER], "off": P.HEX[P.OFF]}[lane.state]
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

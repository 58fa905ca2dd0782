"""The timeline strip: each closure's windows over the coming 24 hours, a marker at now, how
long the route is in each stretch of the day, and (for a site with places) when closures cut
a place off or shut one in."""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from dataclasses import dataclass
from datetime import datetime, tzinfo

from rich.text import Text
from textual import work
from textual.message import Message
from textual.reactive import reactive
from textual.widget import Widget

from tvo_core.planning.footprint import BodyGrid
from tvo_core.planning.forecast import Stretch, forecast
from tvo_core.schedules.closure import Closure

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
        elif key != self._site_key:
            self._site_key = key
            self._site(key, body, dict(places), tuple(closures), start, end, tz)

    @work(thread=True, exclusive=True, group="site")
    def _site(self, key, body, places, closures, start, end, tz) -> None:  # noqa: ANN001 - as request_site
        from tvo_core.planning.impact import SiteImpact

        impact = SiteImpact(
            body.base(), places, closures, grow=body.radius_cells, min_area_cells=round(1 / body.grid.resolution**2)
        )
        span = (end - start).total_seconds()
        spans = []
        for stretch in impact.over(start, end, tz):
            f = stretch.findings
            shut = [p for c in f.cut_off for p in c.places] + [p for p, _ in f.inside]
            if shut:
                a = (stretch.start - start).total_seconds() / span
                b = (stretch.end - start).total_seconds() / span
                spans.append((a, b, ", ".join(dict.fromkeys(shut))))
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
        elif key != self._forecast_key:
            self._forecast_key = key
            self._forecast(key, body, tuple(closures), ends, start, end, tz)

    @work(thread=True, exclusive=True, group="forecast")
    def _forecast(
        self,
        key: Hashable,
        body: BodyGrid,
        closures: tuple[Closure, ...],
        ends: tuple[tuple[int, int], tuple[int, int]],
        start: datetime,
        end: datetime,
        tz: tzinfo,
    ) -> None:
        stretches = forecast(body.base(), closures, *ends, start, end, tz, grow=body.radius_cells)
        self.post_message(self.ForecastReady(key, start, end, stretches))

    def on_timeline_forecast_ready(self, message: ForecastReady) -> None:
        message.stop()
        if message.key == self._forecast_key:
            span = (message.end - message.start).total_seconds()
            self.forecast = tuple(
                ((st.start - message.start).total_seconds() / span, st.length) for st in message.stretches
            )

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
        for lane in self.lanes:
            colour = {"active": P.HEX[P.ACTIVE], "later": P.HEX[P.LATER], "off": P.HEX[P.OFF]}[lane.state]
            cells = ["·"] * width
            for col in range(width):
                middle = (col + 0.5) / width  # each column shows the state at its middle
                if any(a <= middle < b for a, b in lane.spans):
                    cells[col] = "█"
            name = lane.name if len(lane.name) < LABEL else lane.name[: LABEL - 2] + "…"
            out.append(f"{name:<{LABEL}}", style="bold")
            for col, ch in enumerate(cells):
                if col == now_col:
                    out.append("│" if ch == "·" else "┃", style=f"bold {P.HEX[P.CURSOR]}")
                else:
                    out.append(ch, style=colour if ch == "█" else "dim")
            out.append("\n")
        if self.cut_off is not None:
            out.append(f"{'cut off':<{LABEL}}", style="bold")
            for col in range(width):
                middle = (col + 0.5) / width
                hit = any(a <= middle < b for a, b, _ in self.cut_off)
                out.append("✕" if hit else "·", style=P.HEX[P.ACTIVE] if hit else "dim")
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

"""The route and the site over the day the timeline shows, worked out off the event loop.

A widget with nothing to draw (as :class:`~.route_planner.RoutePlanner`): ``request_forecast``
plans the route for every stretch of the day, ``request_site`` finds when closures shut a place
in; each answer comes up as a message (``ForecastReady``, ``SiteReady``) that the screen sets on
the :class:`~.timeline.Timeline`. Answers to superseded requests are dropped here. What each
search learns is kept while the schedule, the places and the body stay, so a day that moves on
the hour searches only the sets it has not met; the route's is kept for the last few schedules
the process has asked about (an undone edit, or another console on the same site, searches
nothing again).
"""

from __future__ import annotations

import threading
from collections.abc import Hashable, Sequence
from dataclasses import dataclass
from datetime import datetime, tzinfo
from typing import TYPE_CHECKING

from textual import work
from textual.message import Message
from textual.widget import Widget
from textual.worker import get_current_worker

from tvo_core.kept import Kept
from tvo_core.planning.footprint import BodyGrid
from tvo_core.planning.forecast import Forecaster, Stretch
from tvo_core.schedules.closure import Closure

if TYPE_CHECKING:
    from tvo_core.planning.impact import SiteImpact


class DayForecaster(Widget):
    """Call :meth:`request_forecast` and :meth:`request_site`; their answers come as messages."""

    DEFAULT_CSS = "DayForecaster { display: none; }"

    _forecast_key: Hashable = None
    _site_key: Hashable = None
    _impact: tuple[Hashable, SiteImpact] | None = None

    @dataclass
    class ForecastReady(Message):
        """The route over the day came back from the worker; ``key`` names the request."""

        key: Hashable
        start: datetime
        end: datetime
        stretches: list[Stretch]

    @dataclass
    class SiteReady(Message):
        """When places are shut in over the day (fractions of it, the places); None: no places."""

        key: Hashable
        spans: tuple[tuple[float, float, str], ...] | None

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
            self._site_key = None
            self.post_message(self.SiteReady(None, None))
        elif (key, start) != self._site_key:
            self._site_key = (key, start)
            self._site((key, start), body, dict(places), tuple(closures), start, end, tz)

    @work(thread=True, exclusive=True, group="site")
    def _site(self, key, body, places, closures, start, end, tz) -> None:  # noqa: ANN001 - as request_site
        from tvo_core.errors import CapError
        from tvo_core.planning.impact import SiteImpact
        from tvo_core.schedules.timeline import timeline

        # The site with nothing closed (each pair's route, the regions) is worked out once for
        # the body and places and shared with the impact panels (SiteImpact.bare). The impact
        # is kept while the schedule stays: the day shown moves on the hour, and the sets it
        # meets again are answered from what it remembers.
        same = (key[0], body)
        if self._impact is None or self._impact[0] != same:
            try:
                self._impact = (same, SiteImpact.bare(body, places).with_closures(closures))
            except CapError:  # too many places to weigh: the lanes show no shut-in spans (the panel says why)
                return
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

    def on_day_forecaster_site_ready(self, message: SiteReady) -> None:
        if message.key != self._site_key:
            message.stop()  # an answer to a request since replaced: the screen never hears of it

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
            self._forecast_key = None
            self.post_message(self.ForecastReady(None, start, end, []))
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
        worker = get_current_worker()
        forecaster, lock = _forecaster(body, closures, ends)
        with lock:  # a forecaster remembers as it searches: one search at a time
            stretches = forecaster.over(start, end, tz, stop=lambda: worker.is_cancelled)
        if stretches is not None:
            self.post_message(self.ForecastReady(key, start, end, stretches))

    def on_day_forecaster_forecast_ready(self, message: ForecastReady) -> None:
        if message.key != self._forecast_key:
            message.stop()

    @staticmethod
    def fractions(message: ForecastReady) -> tuple[tuple[float, float | None], ...]:
        """Each stretch of the answer as (where it starts in the day, 0 to 1; its length)."""
        span = (message.end - message.start).total_seconds()
        return tuple(((st.start - message.start).total_seconds() / span, st.length) for st in message.stretches)


#: Forecasters kept, for the route's ends and the closures as they were a few edits ago; each
#: with the lock its searches take (a forecaster remembers as it searches: one at a time).
_FORECASTERS: Kept[Hashable, tuple[Forecaster, threading.Lock]] = Kept(4)


def _forecaster(
    body: BodyGrid, closures: tuple[Closure, ...], ends: tuple[tuple[int, int], tuple[int, int]]
) -> tuple[Forecaster, threading.Lock]:
    """The forecaster for the route between ``ends`` under ``closures`` on ``body`` (the same
    inputs always get the same answers: they are the whole key), and the lock its searches take."""
    return _FORECASTERS.get(
        (body, closures, ends),
        lambda: (Forecaster(body.base(), closures, *ends, grow=body.radius_cells), threading.Lock()),
    )

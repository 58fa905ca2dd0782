"""The route between the start and the goal, planned off the event loop whenever its inputs change.

It plans for the robot's body (a :class:`~tvo_core.planning.footprint.BodyGrid`), as
``tvo plan --robot`` and ``tvo simulate`` do. A widget with nothing to draw: it keeps the latest answer (``path`` or ``error``) and the length
of the route with no closures (``baseline``) for each pair of ends, and posts ``Ready`` when a
new answer arrives. Answers to superseded requests are dropped.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from dataclasses import dataclass

from textual import work
from textual.message import Message
from textual.widget import Widget

from tvo_core.errors import NoPathError
from tvo_core.planning.footprint import BodyGrid
from tvo_core.planning.gaps import Gap, gaps_used
from tvo_core.planning.planner import Path, Point, explain_endpoint, plan
from tvo_core.planning.slow_zones import Pace
from tvo_core.planning.with_closures import keepouts, plan_with
from tvo_core.schedules.closure import Closure

from ..formatting import route_text


class RoutePlanner(Widget):
    """Call :meth:`request`; read ``path``, ``error`` and :meth:`baseline_for`."""

    DEFAULT_CSS = "RoutePlanner { display: none; }"

    @dataclass
    class Ready(Message):
        """A new answer is in ``path`` / ``error``."""

        key: Hashable
        path: Path | None
        error: str | None
        baseline: float | None
        gaps: list[Gap]

    def __init__(self, body: BodyGrid, top_speed: float, **kwargs: object) -> None:
        super().__init__(**kwargs)  # type: ignore[arg-type]
        self.body = body
        self.pace = Pace(top_speed, body.grid.resolution)  # active slow zones: the route of least time
        self.path: Path | None = None
        self.error: str | None = None
        self.gaps: list[Gap] = []  # gaps beside active closures that the route slips through
        self._baselines: dict[tuple[Point, Point], float | None] = {}
        self._key: Hashable = None

    def baseline_for(self, start: Point | None, goal: Point | None) -> float | None:
        return self._baselines.get((start, goal)) if start and goal else None

    def describe(self, start: Point | None, goal: Point | None) -> str:
        """The status bar's words for the route between these ends."""
        baseline = self.baseline_for(start, goal)
        ends_set = start is not None and goal is not None
        return route_text(self.path, self.error, baseline, self.pace, ends_set=ends_set)

    def request(self, key: Hashable, start: Point | None, goal: Point | None, active: Sequence[Closure]) -> None:
        """Plan from ``start`` to ``goal`` with ``active`` closed, unless ``key`` was asked already."""
        if start is None or goal is None:
            self._key, self.path, self.error, self.gaps = None, None, None, []
        elif key != self._key:
            self._key = key
            self._plan(key, start, goal, tuple(active))

    @work(thread=True, exclusive=True, group="plan")
    def _plan(self, key: Hashable, start: Point, goal: Point, active: tuple[Closure, ...]) -> None:
        base = self.body.base()  # inflated for the robot's body once, here in the worker
        gaps: list[Gap] = []
        try:
            for which, end in (("start", start), ("goal", goal)):  # in the CLI's words: occupied, unknown, too close
                explain_endpoint(self.body.grid, base, end, which, unknown_hint="")
            path, error = plan_with(base, active, start, goal, grow=self.body.radius_cells, pace=self.pace), None
            gaps = gaps_used(self.body.walls(), keepouts(active), path.cells, self.body.grid.resolution)
        except NoPathError as exc:  # the same words as 'tvo plan': which end, which closures
            path, error = None, str(exc)
        if (start, goal) not in self._baselines:
            if active:  # the route first; the length without closures to compare it with next
                self.post_message(self.Ready(key, path, error, None, gaps))
                try:
                    baseline: float | None = plan(base, start, goal).length
                except NoPathError:
                    baseline = None
            else:  # nothing closed: the route is the baseline
                baseline = path.length if path is not None else None
            self._baselines[(start, goal)] = baseline
        self.post_message(self.Ready(key, path, error, self._baselines[(start, goal)], gaps))

    def on_route_planner_ready(self, message: Ready) -> None:
        if message.key != self._key:
            message.stop()  # a superseded answer: nobody needs to hear it
            return
        self.path, self.error, self.gaps = message.path, message.error, message.gaps

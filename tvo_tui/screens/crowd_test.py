"""Does closing this passage make the trips among the crowd safer, and what does it cost?

``tvo crowd`` for one closure, from the console: trips with the closure and with the passage open
among the schedule's crowds, paired by seed (the same people in both), run in a worker, then a
chart of the two variants side by side: a bar a variant per measure, with the paired difference
and its 95 % interval, where a table of numbers would be harder to read at a glance.
"""

from __future__ import annotations

from collections.abc import Sequence
from datetime import datetime, tzinfo
from typing import Any

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Static

from tvo_core.maps.grid import OccupancyGrid
from tvo_core.robot.model import RobotModel
from tvo_core.schedules.closure import Closure
from tvo_core.schedules.crowd import Crowd

#: (what is measured, its key in the summary, its unit): the measures an operator weighs.
MEASURES = (
    ("trip time, mean", "trip_s_mean", "s"),
    ("stops for people, per trip", "stops", ""),
    ("brakes harder than normal, per trip", "hard_brakes", ""),
    ("people within 1.2 m, per trip", "people_within_1_2m", ""),
    ("contacts with people, all trips", "contacts", ""),
)
BAR = 40  # characters of the longer bar of a pair
CLOSED_STYLE, OPEN_STYLE = "bold #e0413c", "bold #2f6fff"  # the map's "closed now" and the goal's blue


def bars(closed: float, open_: float, width: int = BAR) -> tuple[int, int]:
    """The two bars' lengths, the longer ``width``, each at least one where it is above zero."""
    top = max(closed, open_, 0.0)

    def length(value: float) -> int:
        return max(1, round(width * value / top)) if value > 0 else 0

    return length(closed), length(open_)


def chart(result: dict[str, Any], closure: str, runs: int) -> Text:
    """The two variants of ``result`` (:func:`tvo_core.crowds.experiment.summary`) as bars."""
    closed, open_ = result["variants"]["with"], result["variants"]["without"]
    text = Text()
    text.append(f"{closure} closed", style=CLOSED_STYLE)
    text.append(" against ")
    text.append("open", style=OPEN_STYLE)
    pairs = "a pair of trips" if runs == 1 else f"{runs} pairs of trips"
    text.append(f", {pairs} among the crowd (the same people in both)\n\n")
    for label, key, unit in MEASURES:
        a, b = float(closed.get(key) or 0.0), float(open_.get(key) or 0.0)
        ca, cb = bars(a, b)
        text.append(f"{label}\n", style="bold")
        text.append("  closed " + "█" * ca, style=CLOSED_STYLE)
        text.append(f" {a:,.3g}{' ' + unit if unit else ''}\n")
        text.append("  open   " + "█" * cb, style=OPEN_STYLE)
        text.append(f" {b:,.3g}{' ' + unit if unit else ''}\n")
        diff = result["differences"].get("trip_s_mean" if key == "trip_s_mean" else key)
        if diff and diff.get("mean") is not None and runs > 1:  # one pair has no spread to speak of
            lo, hi = diff["ci95"]
            unit_text = f" {unit}" if unit else ""
            text.append(
                f"  closed minus open: {diff['mean']:+,.3g}{unit_text} (95 % interval {lo:+,.3g} to {hi:+,.3g})\n",
                style="dim",
            )
    gap_closed, gap_open = closed.get("min_gap_m"), open_.get("min_gap_m")
    text.append("\nsmallest gap to a person: ", style="bold")
    text.append(f"closed {gap_closed:.2f} m" if gap_closed is not None else "closed: nobody met", style=CLOSED_STYLE)
    text.append(", ")
    text.append(f"open {gap_open:.2f} m" if gap_open is not None else "open: nobody met", style=OPEN_STYLE)
    text.append(
        "\nA simulation's result: social force pedestrians, the robot's zones of tvo crowd (see README).", style="dim"
    )
    return text


class CrowdTestScreen(ModalScreen[None]):
    """Runs the comparison for ``closure`` in a worker and shows it as a chart when it is done."""

    BINDINGS = [
        Binding("escape", "dismiss", "Close", id="crowd_test_close"),
        Binding("q", "dismiss", "Close", show=False, id="crowd_test_close_quit"),
    ]

    def __init__(
        self,
        grid: OccupancyGrid,
        closure: Closure,
        crowds: Sequence[Crowd],
        tz: tzinfo,
        start: tuple[int, int],
        goal: tuple[int, int],
        robot: RobotModel,
        departures: Sequence[datetime],
        seeds: Sequence[int],
    ) -> None:
        super().__init__()
        self.grid, self.closure, self.crowds, self.tz = grid, closure, tuple(crowds), tz
        self.start, self.goal, self.robot = start, goal, robot
        self.departures, self.seeds = list(departures), list(seeds)
        self.result: dict[str, Any] | None = None
        self.error: str | None = None

    def compose(self) -> ComposeResult:
        first = self.departures[0].astimezone(self.tz)
        with VerticalScroll(id="crowd-test", classes="dialog"):
            yield Static(Text(f"Crowd test: {self.closure.title}", style="bold"), id="crowd-test-title")
            yield Static(
                Text(
                    f"{len(self.departures)} departures from {first:%a %d %b %H:%M} x {len(self.seeds)} draws of "
                    "the crowd: "
                    f"{len(self.departures) * len(self.seeds)} pairs of trips…"
                ),
                id="crowd-test-body",
            )
            yield Static(Text("escape closes (the test runs on in the background until done)", style="dim"))

    def on_mount(self) -> None:
        self.run_worker(self._run, thread=True, group="crowd-test", exit_on_error=False)

    def _run(self) -> None:
        from tvo_core.crowds.experiment import Setup, run_pairs, summary
        from tvo_core.errors import TvoError

        setup = Setup(self.grid, self.crowds, (self.closure,), self.tz, self.start, self.goal, self.robot)
        try:
            pairs = run_pairs(setup, self.departures, self.seeds, workers=1, progress=self._progress)
            result, error = summary(pairs), None
        except TvoError as exc:
            result, error = None, str(exc)
        self.app.call_from_thread(self._done, result, error, len(self.departures) * len(self.seeds))

    def _progress(self, done: int, total: int) -> None:
        self.app.call_from_thread(self._show, Text(f"{done} of {total} pairs of trips done…"))

    def _show(self, text: Text) -> None:
        if self.is_attached:
            self.query_one("#crowd-test-body", Static).update(text)

    def _done(self, result: dict[str, Any] | None, error: str | None, runs: int) -> None:
        self.result, self.error = result, error
        if result is not None:
            self._show(chart(result, self.closure.title, runs))
        else:
            self._show(Text(f"✕ {error}", style="bold red"))  # user text: never markup

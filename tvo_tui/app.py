"""The Textual app and its one factory, used by the command line and by the tests alike."""

from __future__ import annotations

import os
from datetime import datetime
from pathlib import Path

from textual.app import App
from textual.binding import Binding

from tvo_core.errors import TvoError
from tvo_core.maps.grid import OccupancyGrid
from tvo_core.maps.mapio import load_map
from tvo_core.maps.nav2_rules import Rules, in_force
from tvo_core.schedules.checking import declared
from tvo_core.schedules.document import ScheduleDocument

from .clock import SimClock
from .commands import ConsoleCommands
from .screens.console import ConsoleScreen


class TvoApp(App):
    """tvo: the transient virtual obstacles console."""

    CSS_PATH = "tvo.tcss"
    TITLE = "tvo"
    COMMANDS = App.COMMANDS | {ConsoleCommands}
    BINDINGS = [
        Binding("ctrl+p", "command_palette", "Commands", id="command_palette", show=False),
        # Every way out asks about unsaved changes, as q does (Textual's own ctrl+q would not).
        Binding("ctrl+q", "quit", "Quit", id="quit_ctrl_q", show=False, priority=True),
    ]

    async def action_quit(self) -> None:
        self.main_screen.action_quit()

    def __init__(
        self,
        grid: OccupancyGrid,
        doc: ScheduleDocument,
        clock: SimClock,
        *,
        demo: bool = False,
        robot: str = "turtlebot",
    ) -> None:
        super().__init__()
        self.grid = grid
        self.doc = doc
        self.clock = clock
        self.demo = demo
        self.robot = robot

    def get_default_screen(self) -> ConsoleScreen:
        name = self.doc.path.name if self.doc.path else "new schedule"
        self.sub_title = f"{name}{' (demo)' if self.demo else ''}"
        self._console = ConsoleScreen(self.grid, self.doc, self.clock, demo=self.demo, robot=self.robot)
        return self._console

    @property
    def main_screen(self) -> ConsoleScreen:
        """The console screen, whatever dialogs are open over it."""
        return self._console


def make_app(
    *,
    schedule: str | Path | None = None,
    map_path: str | Path | None = None,
    now: datetime,
    running: bool = False,
    demo: bool = False,
    robot: str = "turtlebot",
    new_schedule: str | Path | None = None,
    timezone_name: str = "UTC",
    nav2: Rules | None = None,
) -> TvoApp:
    """Open a schedule (and its map, or ``map_path``); raises TvoError subclasses on bad files.

    ``now`` is where the clock starts; ``running`` whether it ticks on its own. With a map and
    no schedule, closures go to a new schedule: ``new_schedule`` if given (created on save).
    The map is read by the Nav2 rules ``nav2`` (None: the schedule's own ``nav2:``, else current).
    """
    if schedule is not None:
        said = declared(schedule)
        chosen = Path(map_path) if map_path is not None else said.map_path
        if chosen is None:
            ScheduleDocument.open(schedule, now=now)  # a broken file reports its own problems first
            raise TvoError(f"{schedule}: the schedule names no map; open it with 'tvo MAP.yaml --schedule {schedule}'")
        grid = load_map(chosen, rules=in_force(nav2, said.nav2))
        # Opened once the map's size is known, so rects outside it are errors.
        doc = ScheduleDocument.open(schedule, grid=grid, now=now)
    else:
        if map_path is None:
            raise ValueError("make_app needs a schedule or a map")
        grid = load_map(map_path, rules=in_force(nav2))
        # Absolute, not resolved: a map reached through a symlink is named by the link, as the operator did.
        target = Path(os.path.abspath(new_schedule)) if new_schedule is not None else None
        whole = Path(os.path.abspath(map_path))
        relative = os.path.relpath(whole, target.parent) if target else str(whole)
        doc = ScheduleDocument.new(timezone_name, map_path=relative)
        doc.schedule = type(doc.schedule)(doc.schedule.timezone, doc.schedule.tz, (), target, whole)
        doc.path = target
    return TvoApp(grid, doc, SimClock(now, 1, running), demo=demo, robot=robot)

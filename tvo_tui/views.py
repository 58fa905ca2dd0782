"""What the widgets show, as plain data: the console's presenter builds these, the widgets draw them.

No Textual here (an import contract says so), so the words and numbers the operator sees are
unit-tested without a terminal.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, tzinfo

import numpy as np

from tvo_core.maps.polygon import Shape
from tvo_core.planning.footprint import BodyGrid
from tvo_core.schedules.closure import Closure


@dataclass(frozen=True)
class Row:
    id: str
    title: str
    state: str  # active, later, off
    when: str  # "closes 13:30", "opens 11:30 tomorrow", "disabled", "never"
    window: str  # "11:30-13:30 daily"


@dataclass(frozen=True)
class Lane:
    name: str
    spans: tuple[tuple[float, float], ...]  # fractions of the window [0, 1)
    state: str


@dataclass(frozen=True, eq=False)
class Overlay:
    """What to draw over the map. Closures come as (shape, state) with state active/later/off."""

    closures: tuple[tuple[Shape, str], ...] = ()
    selected: Shape | None = None
    path: np.ndarray | None = None
    start: tuple[int, int] | None = None
    goal: tuple[int, int] | None = None
    robot: tuple[float, float, float] | None = None  # pixels x, y and heading (rad, y up)
    scan: np.ndarray | None = None  # (N, 2) pixels where the laser's beams hit
    body_radius: float = 0.0  # pixels: the robot's radius, to draw the ground its body sweeps
    places: tuple[tuple[str, int, int], ...] = ()  # named places, labelled on the map
    people: np.ndarray | None = None  # (N, 2) pixels: people round the robot on a trip among a crowd


@dataclass(frozen=True)
class Status:
    """What the bar shows; it picks the words to fit its width."""

    cell: tuple[int, int] = (0, 0)
    world: tuple[float, float] = (0.0, 0.0)
    local: datetime | None = None  # the clock, in the schedule's zone
    clock_label: str = ""
    active: tuple[str, ...] = ()  # the closures closed now
    mode: str = ""  # "BOX 12 x 4 px", "ROBOT driving 0.70 m/s"
    route: str = ""
    robot: str = ""  # the robot planned for: its name and radius
    slowed: tuple[str, ...] = ()  # the slow zones slowing now


@dataclass(frozen=True)
class Site:
    """What the panel needs to know of the site: the robot's body on the map, the places, the
    closures already there, the schedule's zone and the span of time to look at."""

    body: BodyGrid
    places: dict[str, tuple[int, int]]
    closures: tuple[Closure, ...]
    tz: tzinfo
    start: datetime
    end: datetime

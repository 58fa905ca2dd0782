"""Messages that travel up from the workers to the console screen (widgets nest their own)."""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass, field

from textual.message import Message

from tvo_core.planning.forecast import Stretch
from tvo_core.planning.planner import Path
from tvo_core.robot.simulate import Frame


@dataclass
class PathReady(Message):
    """A planning worker finished; ``key`` says which request it answers."""

    key: Hashable
    path: Path | None
    baseline: float | None
    error: str | None = None


@dataclass
class ForecastReady(Message):
    """Route lengths over the span the timeline shows, one per stretch with one active set."""

    key: Hashable
    stretches: list[Stretch] = field(default_factory=list)


@dataclass
class RobotMoved(Message):
    """The robot worker drove up to the clock: the frames it stepped through, in order."""

    frames: list[Frame]


@dataclass
class RobotFailed(Message):
    """The robot could not set off (its start or goal is blocked, say)."""

    reason: str

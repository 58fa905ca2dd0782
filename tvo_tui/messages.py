"""Messages that travel up from workers and widgets to the console screen."""

from __future__ import annotations

from dataclasses import dataclass, field

from textual.message import Message

from tvo_core.planning.planner import Path


@dataclass
class PathReady(Message):
    """A planning worker finished; ``key`` says which request it answers."""

    key: tuple
    path: Path | None
    baseline: float | None
    active: tuple[str, ...]
    error: str | None = None


@dataclass
class ForecastReady(Message):
    """Route lengths over the coming day, one per stretch with a constant active set."""

    key: tuple
    points: list[tuple[float, float | None]] = field(default_factory=list)  # (hours from start, length)

"""The console's clock: simulated time that can run, pause, jump and change speed.

The core never reads the wall clock; this object is where the console's "now" comes from. Tests
inject one that starts at a fixed instant and stands still.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, timedelta

SPEEDS = (1, 10, 60, 600)


@dataclass
class SimClock:
    """Simulated time: ``now`` advances by real seconds times ``speed`` while ``running``."""

    now: datetime
    speed: int = 1
    running: bool = False

    def advance(self, real_seconds: float) -> None:
        if self.running and real_seconds > 0:
            self.now = self.now + timedelta(seconds=real_seconds * self.speed)

    def step(self, minutes: float) -> None:
        self.now = self.now + timedelta(minutes=minutes)

    def faster(self) -> None:
        self.speed = next((s for s in SPEEDS if s > self.speed), SPEEDS[-1])

    def slower(self) -> None:
        self.speed = next((s for s in reversed(SPEEDS) if s < self.speed), SPEEDS[0])

    def label(self) -> str:
        return f"{'running' if self.running else 'paused'} {self.speed}x"

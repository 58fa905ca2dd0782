"""The clocks a long-running command is given: the wall clock, or a simulated one for trials.

This is the command line's edge, the one module of ``tvo_core`` that reads the wall clock; the
service itself only ever asks the clock it is handed.
"""

from __future__ import annotations

import threading
import time
from datetime import datetime, timedelta, timezone

#: Never sleep longer than this in one go, so a clock that jumps (NTP, an operator, a suspended
#: laptop) is noticed within two seconds.
MAX_NAP_S = 2.0


class WallClock:
    """Real time, at real speed."""

    speed = 1.0

    def now(self) -> datetime:
        return datetime.now(timezone.utc)

    def wait(self, until: datetime | None, wake: threading.Event, timeout_s: float | None = None) -> None:
        delay = None if until is None else max(0.0, (until - self.now()).total_seconds())
        wake.wait(_shortest(delay, timeout_s, MAX_NAP_S))


class ScaledClock:
    """Simulated time from ``start``, running ``speed`` times as fast as real time: elapsed time,
    counted in UTC, so a night of a DST change has its repeated or missing hour like any other."""

    def __init__(self, start: datetime, speed: float = 1.0) -> None:
        self.start = start.astimezone(timezone.utc)  # aware + timedelta in a zone is wall-clock arithmetic
        self.speed = speed
        self._t0 = time.monotonic()

    def now(self) -> datetime:
        return self.start + timedelta(seconds=(time.monotonic() - self._t0) * self.speed)

    def wait(self, until: datetime | None, wake: threading.Event, timeout_s: float | None = None) -> None:
        delay = None if until is None else max(0.0, (until - self.now()).total_seconds() / self.speed)
        wake.wait(_shortest(delay, timeout_s, MAX_NAP_S))


def _shortest(*delays: float | None) -> float | None:
    known = [d for d in delays if d is not None]
    return min(known) if known else None
